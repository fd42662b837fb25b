//! The benchmark's tables: the paper's Table 1 layout (rows: methods; columns: categories x
//! {CD, CA}) and its sampler ablation (the same numbers averaged over the categories).

use ggl_core::TriMesh;
use ggl_core::render::{Drawable, Image, Panel, RenderConfig, render_panels};
use serde::Serialize;

use crate::Result;
use crate::case::input_cloud;
use crate::config::{BenchConfig, CaseResult};
use crate::dataset::{BenchShape, GroundTruth};
use crate::layout::{RunLayout, case_mesh};

/// The paper's column order; categories it does not name follow in name order.
const ORDER: [&str; 4] = ["car", "airplane", "table", "chair"];

fn title(category: &str) -> String {
    match category {
        "car" => "Cars".into(),
        "airplane" => "Airplanes".into(),
        "table" => "Tables".into(),
        "chair" => "Chairs".into(),
        other => other.into(),
    }
}

/// One method's numbers in one category.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// Mean CD x100 over the shapes that succeeded.
    pub cd_x100: Option<f64>,
    /// Mean CA in degrees.
    pub ca_deg: Option<f64>,
    /// Shapes that succeeded.
    pub shapes: usize,
    /// Shapes that failed (no surface, diverged).
    pub failed: usize,
    /// Mean wall seconds per shape.
    pub seconds: f64,
}

/// One row.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The method.
    pub method: String,
    /// Per category, in `Summary::categories` order.
    pub categories: Vec<Cell>,
    /// Mean over the categories of the category means.
    pub average: Cell,
}

/// Both tables.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Column order.
    pub categories: Vec<String>,
    /// One row per method.
    pub rows: Vec<Row>,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Tabulate the results.
pub fn summarize(results: &[CaseResult], cfg: &BenchConfig) -> Summary {
    let mut categories: Vec<String> = results.iter().map(|r| r.category.clone()).collect();
    categories.sort_by_key(|c| {
        (
            ORDER.iter().position(|o| o == c).unwrap_or(ORDER.len()),
            c.clone(),
        )
    });
    categories.dedup();
    let rows = cfg
        .methods
        .iter()
        .map(|m| {
            let cells: Vec<Cell> = categories
                .iter()
                .map(|c| {
                    let rs: Vec<&CaseResult> = results
                        .iter()
                        .filter(|r| r.method == m.name() && &r.category == c)
                        .collect();
                    let ok: Vec<&&CaseResult> = rs.iter().filter(|r| r.cd_x100.is_some()).collect();
                    Cell {
                        cd_x100: mean(&ok.iter().filter_map(|r| r.cd_x100).collect::<Vec<_>>()),
                        ca_deg: mean(&ok.iter().filter_map(|r| r.ca_deg).collect::<Vec<_>>()),
                        shapes: ok.len(),
                        failed: rs.len() - ok.len(),
                        seconds: mean(&rs.iter().map(|r| r.seconds).collect::<Vec<_>>())
                            .unwrap_or(0.0),
                    }
                })
                .collect();
            let average = Cell {
                cd_x100: mean(&cells.iter().filter_map(|c| c.cd_x100).collect::<Vec<_>>()),
                ca_deg: mean(&cells.iter().filter_map(|c| c.ca_deg).collect::<Vec<_>>()),
                shapes: cells.iter().map(|c| c.shapes).sum(),
                failed: cells.iter().map(|c| c.failed).sum(),
                seconds: mean(&cells.iter().map(|c| c.seconds).collect::<Vec<_>>()).unwrap_or(0.0),
            };
            Row {
                method: m.name().into(),
                categories: cells,
                average,
            }
        })
        .collect();
    Summary { categories, rows }
}

/// Format a column's values, the lowest in bold.
fn column(values: &[Option<f64>], digits: usize) -> Vec<String> {
    let best = values
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    values
        .iter()
        .map(|v| match v {
            Some(x) if values.iter().flatten().count() > 1 && *x == best => {
                format!("**{x:.digits$}**")
            }
            Some(x) => format!("{x:.digits$}"),
            None => "–".into(),
        })
        .collect()
}

impl Summary {
    /// The Table 1 layout in Markdown: rows methods, columns categories x {CD, CA}; the lowest
    /// of each column in bold; failed shapes counted in the last column.
    pub fn table_markdown(&self) -> String {
        let mut s = String::from("| method |");
        for c in &self.categories {
            s += &format!(" {} CD | {} CA |", title(c), title(c));
        }
        s += " failed |\n|---|";
        for _ in &self.categories {
            s += "---:|---:|";
        }
        s += "---:|\n";
        let cols: Vec<(Vec<String>, Vec<String>)> = (0..self.categories.len())
            .map(|j| {
                let cd: Vec<_> = self.rows.iter().map(|r| r.categories[j].cd_x100).collect();
                let ca: Vec<_> = self.rows.iter().map(|r| r.categories[j].ca_deg).collect();
                (column(&cd, 2), column(&ca, 1))
            })
            .collect();
        for (i, r) in self.rows.iter().enumerate() {
            s += &format!("| {} |", r.method);
            for (cd, ca) in &cols {
                s += &format!(" {} | {} |", cd[i], ca[i]);
            }
            s += &format!(" {} |\n", r.average.failed);
        }
        s
    }

    /// The sampler-ablation layout: CD and CA averaged over the categories, with seconds per
    /// shape.
    pub fn average_markdown(&self) -> String {
        let cd = column(
            &self
                .rows
                .iter()
                .map(|r| r.average.cd_x100)
                .collect::<Vec<_>>(),
            2,
        );
        let ca = column(
            &self
                .rows
                .iter()
                .map(|r| r.average.ca_deg)
                .collect::<Vec<_>>(),
            1,
        );
        let mut s = String::from(
            "| method | CD | CA | s / shape | shapes | failed |\n|---|---:|---:|---:|---:|---:|\n",
        );
        for (i, r) in self.rows.iter().enumerate() {
            s += &format!(
                "| {} | {} | {} | {:.1} | {} | {} |\n",
                r.method, cd[i], ca[i], r.average.seconds, r.average.shapes, r.average.failed
            );
        }
        s
    }
}

/// A picture of the first `count` shapes (the first of each category, then the next): per
/// row the input, each method's mesh, and the ground truth.
pub fn grid_picture(
    layout: &RunLayout,
    shapes: &[BenchShape],
    cfg: &BenchConfig,
    count: usize,
) -> Result<Image> {
    // Each shape's rank within its category; the first of each category come first.
    let mut ranked: Vec<(usize, &BenchShape)> = shapes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            (
                shapes[..i]
                    .iter()
                    .filter(|o| o.category == s.category)
                    .count(),
                s,
            )
        })
        .collect();
    ranked.sort_by_key(|(rank, _)| *rank);
    let picked: Vec<&BenchShape> = ranked.into_iter().take(count).map(|(_, s)| s).collect();
    let mut inputs = Vec::new();
    let mut meshes = Vec::new();
    for s in &picked {
        inputs.push(input_cloud(s, cfg, layout)?);
        meshes.push(
            cfg.methods
                .iter()
                .map(|&m| case_mesh(layout, &s.id, m))
                .collect::<Vec<Option<TriMesh>>>(),
        );
    }
    let mut panels = Vec::new();
    for (i, s) in picked.iter().enumerate() {
        panels.push(Panel {
            label: format!("{} input", s.category),
            items: vec![Drawable::Points(&inputs[i], [230, 120, 40])],
        });
        for (j, m) in cfg.methods.iter().enumerate() {
            panels.push(Panel {
                label: m.name().into(),
                items: meshes[i][j]
                    .iter()
                    .map(|mesh| Drawable::Mesh(mesh, [150, 175, 210]))
                    .collect(),
            });
        }
        panels.push(Panel {
            label: "ground truth".into(),
            items: vec![match &s.gt {
                GroundTruth::Mesh(m) => Drawable::Mesh(m, [140, 190, 140]),
                GroundTruth::Points(c) => Drawable::Points(c, [140, 190, 140]),
            }],
        });
    }
    Ok(render_panels(
        &panels,
        &RenderConfig {
            size: 200,
            columns: cfg.methods.len() + 2,
            shared_frame: false,
            ..Default::default()
        },
    ))
}
