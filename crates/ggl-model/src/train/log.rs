//! The loss log of a run: `loss.csv` and its plot `loss.png`.

use std::path::Path;

use ggl_core::io::write_bytes_atomically;
use ggl_core::render::{Series, plot_log_curves};

use crate::{ModelError, Result};

/// Loss values by step, with named columns.
#[derive(Clone, Debug)]
pub struct LossLog {
    /// Column names (after `step`).
    pub columns: Vec<String>,
    /// `(step, values)` rows.
    pub rows: Vec<(usize, Vec<f64>)>,
}

impl LossLog {
    /// An empty log.
    pub fn new(columns: &[&str]) -> Self {
        LossLog {
            columns: columns.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// The rows of an existing `loss.csv` up to `max_step` (later rows are redone on resume).
    pub fn read(path: &Path, columns: &[&str], max_step: usize) -> Result<Self> {
        let mut log = LossLog::new(columns);
        let Ok(text) = std::fs::read_to_string(path) else {
            return Ok(log);
        };
        for line in text.lines().skip(1) {
            let mut fields = line.split(',');
            let step: usize = match fields.next().and_then(|s| s.parse().ok()) {
                Some(s) => s,
                None => continue,
            };
            let values: Vec<f64> = fields.filter_map(|s| s.parse().ok()).collect();
            if step <= max_step && values.len() == columns.len() {
                log.rows.push((step, values));
            }
        }
        Ok(log)
    }

    /// Add a row.
    pub fn push(&mut self, step: usize, values: Vec<f64>) {
        self.rows.push((step, values));
    }

    /// Write `loss.csv` and `loss.png` into `run`.
    pub fn write(&self, run: &Path, title: &str) -> Result<()> {
        let mut csv = format!("step,{}\n", self.columns.join(","));
        for (step, values) in &self.rows {
            let v: Vec<String> = values.iter().map(|x| format!("{x:.6e}")).collect();
            csv.push_str(&format!("{step},{}\n", v.join(",")));
        }
        write_bytes_atomically(&run.join("loss.csv"), csv.as_bytes())?;
        // Plot the loss columns (not timings), smoothed over a window so trends show.
        let series: Vec<Series> = self
            .columns
            .iter()
            .enumerate()
            .filter(|(_, name)| *name != "seconds")
            .map(|(k, name)| {
                let window = (self.rows.len() / 50).max(1);
                let points = self
                    .rows
                    .chunks(window)
                    .map(|c| {
                        let x = c.iter().map(|r| r.0 as f64).sum::<f64>() / c.len() as f64;
                        let y = c.iter().map(|r| r.1[k]).sum::<f64>() / c.len() as f64;
                        (x, y)
                    })
                    .collect();
                Series {
                    name: name.clone(),
                    points,
                }
            })
            .collect();
        plot_log_curves(&series, title, 720, 420)
            .write_png(&run.join("loss.png"))
            .map_err(ModelError::from)
    }
}
