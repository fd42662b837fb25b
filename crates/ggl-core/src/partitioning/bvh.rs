use crate::bounding_volume::Aabb;
use crate::math::Real;

/// A node of a [`Bvh`]: a box and either two children or a run of primitives.
#[derive(Clone, Copy, Debug)]
pub struct BvhNode {
    /// The box around everything below this node.
    pub aabb: Aabb,
    /// For an inner node, the index of its first child (the second follows it);
    /// for a leaf, the first entry of its run in [`Bvh::primitives`].
    pub start: u32,
    /// Number of primitives of a leaf; 0 for an inner node.
    pub count: u32,
}

impl BvhNode {
    /// Whether this node is a leaf.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A bounding volume hierarchy over primitives given by their boxes, built with the binned
/// surface-area heuristic. Node 0 is the root; children are stored next to each other.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// The nodes, root first.
    pub nodes: Vec<BvhNode>,
    /// Primitive indices, in leaf order: a leaf holds `primitives[start..start + count]`.
    pub primitives: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 4;

/// Below this depth nodes are split by the surface-area heuristic; from it on, at the median
/// by count, so that a mesh that would make SAH peel one primitive per level (sizes growing
/// geometrically, say) still gets a shallow tree.
const SAH_DEPTH: usize = 30;

/// The deepest a leaf can lie (the root is depth 0). From [`SAH_DEPTH`] on every split halves
/// the count, and fewer than 2^32 primitives (u32 indices) reach a leaf of at most
/// [`MAX_LEAF`] = 2^2 in at most 30 halvings.
pub const MAX_DEPTH: usize = SAH_DEPTH + 30;

/// Entries a depth-first traversal needs when it pops one node and pushes at most both its
/// children: one pending sibling per level of the path, plus the node itself. The queries of
/// [`crate::query::MeshSdf`] use stacks of this size and so never drop a node.
pub const TRAVERSAL_STACK: usize = MAX_DEPTH + 2;

impl Bvh {
    /// Build over the boxes of the primitives (index `i` is primitive `i`).
    pub fn build(boxes: &[Aabb]) -> Bvh {
        Self::build_with_sah_depth(boxes, SAH_DEPTH)
    }

    /// [`Bvh::build`] with median splits from depth `sah_depth` on.
    fn build_with_sah_depth(boxes: &[Aabb], sah_depth: usize) -> Bvh {
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * boxes.len().max(1)),
            primitives: (0..boxes.len() as u32).collect(),
        };
        let centroids: Vec<_> = boxes.iter().map(|b| b.center()).collect();
        bvh.nodes.push(BvhNode {
            aabb: Aabb::empty(),
            start: 0,
            count: boxes.len() as u32,
        });
        if boxes.is_empty() {
            return bvh;
        }
        // Iterative build: (node index, start, end, depth).
        let mut stack = vec![(0usize, 0usize, boxes.len(), 0usize)];
        while let Some((node, start, end, depth)) = stack.pop() {
            let prims = &mut bvh.primitives[start..end];
            let mut aabb = Aabb::empty();
            let mut cbox = Aabb::empty();
            for &p in prims.iter() {
                aabb.merge(&boxes[p as usize]);
                cbox.grow(&centroids[p as usize]);
            }
            bvh.nodes[node].aabb = aabb;
            let n = end - start;
            let split = if n <= MAX_LEAF {
                None
            } else if depth >= sah_depth {
                Some(median_split(prims, &centroids, &cbox))
            } else {
                sah_split(
                    prims,
                    boxes,
                    &centroids,
                    &cbox,
                    aabb.half_area() * n as Real,
                )
            };
            let Some(mid) = split else {
                bvh.nodes[node].start = start as u32;
                bvh.nodes[node].count = n as u32;
                continue;
            };
            let left = bvh.nodes.len();
            let blank = BvhNode {
                aabb: Aabb::empty(),
                start: 0,
                count: 0,
            };
            bvh.nodes.push(blank);
            bvh.nodes.push(blank);
            bvh.nodes[node].start = left as u32;
            bvh.nodes[node].count = 0;
            stack.push((left + 1, start + mid, end, depth + 1));
            stack.push((left, start, start + mid, depth + 1));
        }
        bvh
    }

    /// The depth of the deepest leaf (0 for a lone root); never more than [`MAX_DEPTH`].
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((n, d)) = stack.pop() {
            deepest = deepest.max(d);
            let node = &self.nodes[n];
            if !node.is_leaf() && node.start > 0 {
                stack.push((node.start as usize, d + 1));
                stack.push((node.start as usize + 1, d + 1));
            }
        }
        deepest
    }

    /// The root's box.
    pub fn aabb(&self) -> Aabb {
        self.nodes[0].aabb
    }
}

/// Partition `prims` in two halves by count along the longest axis of their centroids' box.
fn median_split(prims: &mut [u32], centroids: &[crate::math::Point3], cbox: &Aabb) -> usize {
    let ext = cbox.extents();
    let axis = (0..3).fold(0, |a, b| if ext[b] > ext[a] { b } else { a });
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
    });
    mid
}

/// Partition `prims` along the best binned-SAH plane; `None` when no split beats a leaf
/// (or the leaf would be too large, in which case a median split is forced).
fn sah_split(
    prims: &mut [u32],
    boxes: &[Aabb],
    centroids: &[crate::math::Point3],
    cbox: &Aabb,
    leaf_cost: Real,
) -> Option<usize> {
    let n = prims.len();
    let ext = cbox.extents();
    let mut best: Option<(Real, usize, usize)> = None; // (cost, axis, bin)
    for axis in 0..3 {
        if ext[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as Real / ext[axis];
        let bin_of = |p: u32| {
            (((centroids[p as usize][axis] - cbox.mins[axis]) * scale) as usize).min(BINS - 1)
        };
        let mut counts = [0usize; BINS];
        let mut bb = [Aabb::empty(); BINS];
        for &p in prims.iter() {
            let b = bin_of(p);
            counts[b] += 1;
            bb[b].merge(&boxes[p as usize]);
        }
        // Sweep from the right to get suffix areas, then from the left.
        let mut right_area = [0.0; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut cnt) = (Aabb::empty(), 0);
        for b in (1..BINS).rev() {
            acc.merge(&bb[b]);
            cnt += counts[b];
            right_area[b] = acc.half_area();
            right_count[b] = cnt;
        }
        let (mut acc, mut cnt) = (Aabb::empty(), 0);
        for b in 0..BINS - 1 {
            acc.merge(&bb[b]);
            cnt += counts[b];
            if cnt == 0 || right_count[b + 1] == 0 {
                continue;
            }
            let cost =
                acc.half_area() * cnt as Real + right_area[b + 1] * right_count[b + 1] as Real;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    match best {
        Some((cost, axis, bin)) if cost < leaf_cost || n > 4 * MAX_LEAF => {
            let scale = BINS as Real / ext[axis];
            let mut i = 0;
            let mut j = n;
            while i < j {
                let p = prims[i];
                let b = (((centroids[p as usize][axis] - cbox.mins[axis]) * scale) as usize)
                    .min(BINS - 1);
                if b <= bin {
                    i += 1;
                } else {
                    j -= 1;
                    prims.swap(i, j);
                }
            }
            Some(i)
        }
        Some(_) => None,
        None if n > 4 * MAX_LEAF => {
            // All centroids coincide: split the run in half so leaves stay small.
            Some(n / 2)
        }
        None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    #[test]
    fn median_splits_halve_the_count_per_level() {
        // The second half of MAX_DEPTH's bound: median splits reach leaves in log2(n / 4)
        // levels, whatever the boxes.
        let boxes: Vec<Aabb> = (0..10_000)
            .map(|i| {
                let x = 1.1f32.powi(i % 200) * 1e-3;
                let p = Point3::new(x, (i as f32 * 0.37).sin(), 0.0);
                Aabb::new(p, p + crate::math::Vector3::repeat(1e-3))
            })
            .collect();
        let bvh = Bvh::build_with_sah_depth(&boxes, 0);
        assert_eq!(
            bvh.depth(),
            (10_000f64 / MAX_LEAF as f64).log2().ceil() as usize
        );
        assert!(Bvh::build(&boxes).depth() <= MAX_DEPTH);
    }

    #[test]
    fn every_primitive_in_exactly_one_leaf() {
        let boxes: Vec<Aabb> = (0..1000)
            .map(|i| {
                let x = (i as f32 * 0.37).sin();
                let y = (i as f32 * 0.11).cos();
                let p = Point3::new(x, y, i as f32 * 1e-3);
                Aabb::new(p, p + crate::math::Vector3::repeat(0.01))
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let mut seen = vec![0; boxes.len()];
        for node in bvh.nodes.iter().filter(|n| n.is_leaf()) {
            for &p in &bvh.primitives[node.start as usize..(node.start + node.count) as usize] {
                seen[p as usize] += 1;
                let b = boxes[p as usize];
                assert!(node.aabb.squared_distance(&b.mins) == 0.0);
                assert!(node.aabb.squared_distance(&b.maxs) == 0.0);
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }
}
