use crate::math::{Point3, Real, Vector3};
use crate::render::Image;
use crate::shape::{PointCloud, TriMesh};

/// Something to draw.
#[derive(Clone, Copy, Debug)]
pub enum Drawable<'a> {
    /// A shaded triangle mesh.
    Mesh(&'a TriMesh, [u8; 3]),
    /// A point cloud drawn as small discs.
    Points(&'a PointCloud, [u8; 3]),
    /// A shaded triangle mesh with a colour per vertex (one per entry of `vertices`); each
    /// triangle takes the mean of its corners'.
    ColoredMesh(&'a TriMesh, &'a [[u8; 3]]),
}

impl Drawable<'_> {
    /// The unshaded colour of triangle `tri` of a mesh: the mesh's, or the mean of its
    /// corners' (a corner without a colour counts as grey).
    fn triangle_color(&self, tri: &[u32; 3]) -> [u8; 3] {
        match self {
            Drawable::Mesh(_, c) | Drawable::Points(_, c) => *c,
            Drawable::ColoredMesh(_, colors) => {
                let sum = tri.iter().fold([0u32; 3], |acc, &v| {
                    let c = colors.get(v as usize).copied().unwrap_or([128; 3]);
                    [0, 1, 2].map(|k| acc[k] + c[k] as u32)
                });
                sum.map(|s| (s / 3) as u8)
            }
        }
    }
}

/// An orthographic view: looking from `direction` (a unit vector from the target towards
/// the eye) at the sphere of `radius` around `target`, with `up` pointing up.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Centre of what is seen.
    pub target: Point3,
    /// Radius of the sphere that must fit in the image.
    pub radius: Real,
    /// From the target towards the eye.
    pub direction: Vector3,
    /// The world's up direction.
    pub up: Vector3,
}

impl View {
    /// A view from azimuth and elevation (degrees) around the y axis, y up.
    pub fn orbit(target: Point3, radius: Real, azimuth_deg: Real, elevation_deg: Real) -> Self {
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        View {
            target,
            radius,
            direction: Vector3::new(el.cos() * az.cos(), el.sin(), el.cos() * az.sin()),
            up: Vector3::y(),
        }
    }

    fn basis(&self) -> (Vector3, Vector3, Vector3) {
        let f = self.direction.normalize();
        let right = self
            .up
            .cross(&f)
            .try_normalize(1e-6)
            .unwrap_or_else(Vector3::x);
        let up = f.cross(&right);
        (right, up, f)
    }
}

/// Render `items` from `view` into a `size`×`size` image on a white background.
pub fn render_view(items: &[Drawable<'_>], view: &View, size: usize, splat_px: Real) -> Image {
    let background = [255, 255, 255];
    let mut img = Image::filled(size, size, background);
    let mut depth = vec![Real::NEG_INFINITY; size * size];
    let (right, up, fwd) = view.basis();
    let half = size as Real / 2.0;
    let px_per_unit = half / (view.radius * 1.05);
    // Screen position (x right, y down) and depth (larger = nearer the eye).
    let project = |p: &Point3| {
        let d = p - view.target;
        (
            half + d.dot(&right) * px_per_unit,
            half - d.dot(&up) * px_per_unit,
            d.dot(&fwd),
        )
    };
    let light = (fwd * 0.8 + up * 0.5 + right * 0.3).normalize();
    let shade = |color: [u8; 3], k: Real| color.map(|c| (c as Real * k).clamp(0.0, 255.0) as u8);
    for item in items {
        match item {
            Drawable::Mesh(mesh, _) | Drawable::ColoredMesh(mesh, _) => {
                let screen: Vec<(Real, Real, Real)> = mesh.vertices.iter().map(project).collect();
                for (t, tri) in mesh.triangles.iter().enumerate() {
                    let n = mesh.triangle_normal(t);
                    // Back faces (seen from inside, e.g. through a hole) are drawn darker.
                    let facing = n.dot(&fwd);
                    let k = 0.25 + 0.75 * n.dot(&light).abs();
                    let c = shade(
                        item.triangle_color(tri),
                        if facing >= 0.0 { k } else { k * 0.6 },
                    );
                    let [a, b, cc] = tri.map(|v| screen[v as usize]);
                    fill_triangle(&mut img, &mut depth, a, b, cc, c);
                }
            }
            Drawable::Points(cloud, color) => {
                let r = splat_px.max(0.5);
                let ri = r.ceil() as isize;
                for p in &cloud.points {
                    let (x, y, z) = project(p);
                    for dy in -ri..=ri {
                        for dx in -ri..=ri {
                            let d2 = (dx * dx + dy * dy) as Real;
                            if d2 > r * r {
                                continue;
                            }
                            let (px, py) = (x as isize + dx, y as isize + dy);
                            if px < 0 || py < 0 || px >= size as isize || py >= size as isize {
                                continue;
                            }
                            let i = py as usize * size + px as usize;
                            // A splat is a little sphere: nearer and brighter at its centre.
                            let bulge = (1.0 - d2 / (r * r)).sqrt();
                            let z = z + bulge * r / px_per_unit;
                            if z > depth[i] {
                                depth[i] = z;
                                img.pixels[i] = shade(*color, 0.55 + 0.45 * bulge);
                            }
                        }
                    }
                }
            }
        }
    }
    img
}

fn fill_triangle(
    img: &mut Image,
    depth: &mut [Real],
    a: (Real, Real, Real),
    b: (Real, Real, Real),
    c: (Real, Real, Real),
    color: [u8; 3],
) {
    let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    if area.abs() < 1e-12 {
        return;
    }
    let (w, h) = (img.width as isize, img.height as isize);
    let x0 = (a.0.min(b.0).min(c.0).floor() as isize).max(0);
    let x1 = (a.0.max(b.0).max(c.0).ceil() as isize).min(w - 1);
    let y0 = (a.1.min(b.1).min(c.1).floor() as isize).max(0);
    let y1 = (a.1.max(b.1).max(c.1).ceil() as isize).min(h - 1);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (px, py) = (x as Real + 0.5, y as Real + 0.5);
            let w0 = ((b.0 - px) * (c.1 - py) - (b.1 - py) * (c.0 - px)) / area;
            let w1 = ((c.0 - px) * (a.1 - py) - (c.1 - py) * (a.0 - px)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * a.2 + w1 * b.2 + w2 * c.2;
            let i = y as usize * img.width + x as usize;
            if z > depth[i] {
                depth[i] = z;
                img.pixels[i] = color;
            }
        }
    }
}
