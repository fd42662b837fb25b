//! One level of the screened Poisson system: an indicator function on the nodes of a regular
//! grid, `(L + S) x = D^T (h V)`, where `L` is the grid's 7-point Laplacian (`D^T D`, with `D`
//! the difference along each grid edge), `V` the samples' normals splatted onto the grid's
//! edges, and `S` the screening term pulling the function to zero at the samples
//! (Kazhdan and Hoppe 2013, "Screened Poisson surface reconstruction", eq. 4, in finite
//! differences instead of B-splines). Conjugate gradients solve it on the nodes of a mask,
//! the others held at given values.

use rayon::prelude::*;

use crate::math::{Point3, Real, Vector3};

/// A grid of `n^3` nodes with spacing `h` from `origin` (node `(i, j, k)` at index
/// `(k * n + j) * n + i`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lattice {
    pub n: usize,
    pub h: Real,
    pub origin: Point3,
}

impl Lattice {
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n + j) * self.n + i
    }

    /// The 8 nodes around `p` with their trilinear weights, on the lattice shifted by `shift`
    /// cells (for edge midpoints); `None` outside.
    pub fn corners(&self, p: &Point3, shift: [Real; 3]) -> Option<[(usize, Real); 8]> {
        let mut base = [0usize; 3];
        let mut frac = [0 as Real; 3];
        for a in 0..3 {
            let u = (p[a] - self.origin[a]) / self.h - shift[a];
            let cells = self.n as Real - 1.0 - if shift[a] > 0.0 { 1.0 } else { 0.0 };
            if !(u >= 0.0 && u <= cells) {
                return None;
            }
            let b = (u.floor() as usize).min(cells as usize - 1);
            base[a] = b;
            frac[a] = u - b as Real;
        }
        let mut out = [(0usize, 0 as Real); 8];
        for (c, slot) in out.iter_mut().enumerate() {
            let (di, dj, dk) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
            let w = |d: usize, f: Real| if d == 1 { f } else { 1.0 - f };
            *slot = (
                self.index(base[0] + di, base[1] + dj, base[2] + dk),
                w(di, frac[0]) * w(dj, frac[1]) * w(dk, frac[2]),
            );
        }
        Some(out)
    }

    /// The function `x` at `p`, trilinear.
    pub fn interpolate(&self, x: &[Real], p: &Point3) -> Option<Real> {
        self.corners(p, [0.0; 3])
            .map(|c| c.iter().map(|&(i, w)| w * x[i]).sum())
    }
}

/// The oriented samples with the area each stands for.
pub(crate) struct Samples<'a> {
    pub points: &'a [Point3],
    pub normals: &'a [Vector3],
    pub areas: &'a [Real],
}

/// The screened Poisson system of one level.
pub(crate) struct System {
    pub lattice: Lattice,
    pub rhs: Vec<Real>,
    /// Per sample: its 8 node weights and its screening weight `alpha * area / h`.
    screen: Vec<([(usize, Real); 8], Real)>,
}

impl System {
    /// Assemble the right-hand side and the screening term for `samples` on `lattice`.
    pub fn assemble(lattice: Lattice, samples: &Samples, alpha: Real) -> System {
        let n = lattice.n;
        let h = lattice.h;
        let mut rhs = vec![0 as Real; n * n * n];
        let stride = [1, n, n * n];
        for ((p, nrm), &a) in samples
            .points
            .iter()
            .zip(samples.normals)
            .zip(samples.areas)
        {
            // V = normal * area / h^3 on the edges of each axis (their midpoints are the node
            // lattice shifted by half a cell along that axis); D^T (h V) adds h V to an
            // edge's upper node and takes it from its lower one.
            for axis in 0..3 {
                let mut shift = [0.0; 3];
                shift[axis] = 0.5;
                if let Some(c) = lattice.corners(p, shift) {
                    for (lower, w) in c {
                        let y = w * nrm[axis] * a / (h * h);
                        rhs[lower + stride[axis]] += y;
                        rhs[lower] -= y;
                    }
                }
            }
        }
        let screen = samples
            .points
            .iter()
            .zip(samples.areas)
            .filter_map(|(p, &a)| lattice.corners(p, [0.0; 3]).map(|c| (c, alpha * a / h)))
            .collect();
        System {
            lattice,
            rhs,
            screen,
        }
    }

    /// Solve by conjugate gradients for the nodes of `active` (sorted), starting from `x` and
    /// holding the other nodes of `x` fixed, until the residual falls by `tolerance` or
    /// `max_iterations` pass. Returns the iterations made.
    ///
    /// The iteration's vectors hold the active nodes only ([`ActiveNodes`]): at the finest
    /// depth they are about a twelfth of the grid, and vectors over the whole grid cost more in fresh
    /// pages than the iterations that read them.
    pub fn solve(
        &self,
        x: &mut [Real],
        active: &[u32],
        tolerance: Real,
        max_iterations: usize,
    ) -> usize {
        let nodes = ActiveNodes::new(&self.lattice, active);
        let screen = nodes.screen_slots(&self.screen);
        let m = active.len();
        // r = b - (L + S) x on the active nodes, with the fixed nodes' values in x.
        let n = self.lattice.n;
        let nn = n * n;
        let lap: Vec<Real> = active
            .par_iter()
            .with_min_len(4096)
            .map(|&c| {
                let c = c as usize;
                let (i, j, k) = (c % n, (c / n) % n, c / nn);
                let v = x[c];
                let mut s = 0.0;
                if i > 0 {
                    s += v - x[c - 1];
                }
                if i + 1 < n {
                    s += v - x[c + 1];
                }
                if j > 0 {
                    s += v - x[c - n];
                }
                if j + 1 < n {
                    s += v - x[c + n];
                }
                if k > 0 {
                    s += v - x[c - nn];
                }
                if k + 1 < n {
                    s += v - x[c + nn];
                }
                s
            })
            .collect();
        let mut ax = lap;
        for ((corners, beta), slots) in self.screen.iter().zip(&screen) {
            let s: Real = corners.iter().map(|&(i, w)| w * x[i]).sum::<Real>() * beta;
            for (&(_, w), &a) in corners.iter().zip(slots) {
                if a != OUTSIDE {
                    ax[a as usize] += w * s;
                }
            }
        }
        let mut r: Vec<Real> = active
            .iter()
            .zip(&ax)
            .map(|(&c, &v)| self.rhs[c as usize] - v)
            .collect();
        drop(ax);
        let mut p = r.clone();
        let mut xa: Vec<Real> = active.iter().map(|&c| x[c as usize]).collect();
        // Partial sums over fixed chunks, added in order: the same sum on any thread count.
        let dot = |a: &[Real], b: &[Real]| -> f64 {
            let parts: Vec<f64> = a
                .par_chunks(8192)
                .zip(b.par_chunks(8192))
                .map(|(a, b)| a.iter().zip(b).map(|(&u, &v)| u as f64 * v as f64).sum())
                .collect();
            parts.iter().sum()
        };
        let mut rr = dot(&r, &r);
        let target = rr * (tolerance as f64).powi(2);
        let mut ap = vec![0 as Real; m];
        let mut iterations = 0;
        while iterations < max_iterations && rr > target && rr > 0.0 {
            // `p` is zero on the fixed nodes: the stencil and the screening read it as such.
            nodes.apply(&p, &self.screen, &screen, &mut ap);
            let pap = dot(&p, &ap);
            if pap <= 0.0 {
                break;
            }
            let alpha = (rr / pap) as Real;
            for a in 0..m {
                xa[a] += alpha * p[a];
                r[a] -= alpha * ap[a];
            }
            let rr_new = dot(&r, &r);
            let beta = (rr_new / rr) as Real;
            for a in 0..m {
                p[a] = r[a] + beta * p[a];
            }
            rr = rr_new;
            iterations += 1;
        }
        for (&c, v) in active.iter().zip(xa) {
            x[c as usize] = v;
        }
        iterations
    }
}

/// A neighbour slot that is not an active node: a fixed node (value 0 in the iteration's
/// vectors) or, in the stencil, off the grid.
const OUTSIDE: u32 = u32::MAX;
/// A stencil neighbour off the grid (no term at all).
const OFF_GRID: u32 = u32::MAX - 1;

/// The slot of grid node `c` among the sorted `active` nodes, or [`OUTSIDE`].
fn slot_of(active: &[u32], c: usize) -> u32 {
    match active.binary_search(&(c as u32)) {
        Ok(a) => a as u32,
        Err(_) => OUTSIDE,
    }
}

/// The active nodes of a solve as slots `0..m` (in grid order), each with the slots of its six
/// grid neighbours (-x, +x, -y, +y, -z, +z).
struct ActiveNodes<'a> {
    active: &'a [u32],
    neighbours: Vec<[u32; 6]>,
}

impl<'a> ActiveNodes<'a> {
    fn new(lattice: &Lattice, active: &'a [u32]) -> Self {
        let n = lattice.n;
        let nn = n * n;
        let slot = |c: usize| slot_of(active, c);
        let neighbours = active
            .par_iter()
            .with_min_len(4096)
            .map(|&c| {
                let c = c as usize;
                let (i, j, k) = (c % n, (c / n) % n, c / nn);
                let at = |inside: bool, d: isize| {
                    if inside {
                        slot((c as isize + d) as usize)
                    } else {
                        OFF_GRID
                    }
                };
                let (n, nn) = (n as isize, nn as isize);
                [
                    at(i > 0, -1),
                    at(i + 1 < n as usize, 1),
                    at(j > 0, -n),
                    at(j + 1 < n as usize, n),
                    at(k > 0, -nn),
                    at(k + 1 < n as usize, nn),
                ]
            })
            .collect();
        ActiveNodes { active, neighbours }
    }

    /// Each screening sample's corners as slots ([`OUTSIDE`] for fixed nodes).
    fn screen_slots(&self, screen: &[([(usize, Real); 8], Real)]) -> Vec<[u32; 8]> {
        screen
            .par_iter()
            .map(|(corners, _)| corners.map(|(c, _)| slot_of(self.active, c)))
            .collect()
    }

    /// `out = (L + S) p` on the active nodes, `p` over the active nodes (zero on the fixed).
    fn apply(
        &self,
        p: &[Real],
        screen: &[([(usize, Real); 8], Real)],
        slots: &[[u32; 8]],
        out: &mut [Real],
    ) {
        let value = |a: u32| if a == OUTSIDE { 0.0 } else { p[a as usize] };
        out.par_iter_mut()
            .with_min_len(4096)
            .zip(self.neighbours.par_iter())
            .zip(p.par_iter())
            .for_each(|((o, nbrs), &v)| {
                let mut s = 0.0;
                for &b in nbrs {
                    if b != OFF_GRID {
                        s += v - value(b);
                    }
                }
                *o = s;
            });
        for ((corners, beta), slots) in screen.iter().zip(slots) {
            let s: Real = corners
                .iter()
                .zip(slots)
                .map(|(&(_, w), &a)| w * value(a))
                .sum::<Real>()
                * beta;
            for (&(_, w), &a) in corners.iter().zip(slots) {
                if a != OUTSIDE {
                    out[a as usize] += w * s;
                }
            }
        }
    }
}
