use std::process::ExitCode;

use ggl_core::io::{Shape, read_mesh, read_point_cloud, read_shape};
use ggl_core::render::{Drawable, Panel, RenderConfig, render_panels};

use crate::cli::RenderArgs;
use crate::output::say;

const MESH: [u8; 3] = [150, 175, 210];
const POINTS: [u8; 3] = [230, 120, 40];

fn drawable(shape: &Shape) -> Drawable<'_> {
    match shape {
        Shape::Mesh(m) => Drawable::Mesh(m, MESH),
        Shape::Points(c) => Drawable::Points(c, POINTS),
    }
}

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    if !(16..=4096).contains(&args.size) {
        anyhow::bail!("--size must be between 16 and 4096");
    }
    if !(1..=16).contains(&args.views) {
        anyhow::bail!("--views must be between 1 and 16");
    }
    let config = RenderConfig {
        size: args.size,
        views: args.views,
        shared_frame: !args.own_frame,
        columns: args.columns,
        ..Default::default()
    };
    let image = if !args.grid.is_empty() {
        if args.mesh.is_some() || args.points.is_some() {
            anyhow::bail!("--grid lays out its own files; leave out --mesh and --points");
        }
        let shapes: Vec<Shape> = args
            .grid
            .iter()
            .map(|p| read_shape(p))
            .collect::<Result<_, _>>()?;
        let labels: Vec<String> = match &args.labels {
            Some(l) => l.iter().map(|s| s.trim().to_string()).collect(),
            None => args
                .grid
                .iter()
                .map(|p| {
                    p.file_stem()
                        .and_then(|s| s.to_str())
                        .unwrap_or("")
                        .to_string()
                })
                .collect(),
        };
        if labels.len() != shapes.len() {
            anyhow::bail!(
                "--labels has {} names for {} files",
                labels.len(),
                shapes.len()
            );
        }
        let panels: Vec<Panel> = shapes
            .iter()
            .zip(labels)
            .map(|(s, label)| Panel {
                label,
                items: vec![drawable(s)],
            })
            .collect();
        render_panels(&panels, &config)
    } else {
        let mesh = args.mesh.as_ref().map(|p| read_mesh(p)).transpose()?;
        let cloud = args
            .points
            .as_ref()
            .map(|p| read_point_cloud(p))
            .transpose()?;
        let mut panels = Vec::new();
        if let Some(m) = &mesh {
            panels.push(Panel {
                label: String::new(),
                items: vec![Drawable::Mesh(m, MESH)],
            });
        }
        if let Some(c) = &cloud {
            panels.push(Panel {
                label: String::new(),
                items: vec![Drawable::Points(c, POINTS)],
            });
        }
        if panels.is_empty() {
            anyhow::bail!("nothing to draw: give --mesh, --points or --grid");
        }
        render_panels(&panels, &config)
    };
    image.write_png(&args.out)?;
    say!(
        "wrote {} ({}x{})",
        args.out.display(),
        image.width,
        image.height
    );
    Ok(ExitCode::SUCCESS)
}
