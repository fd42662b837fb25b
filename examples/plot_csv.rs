//! Plot columns of a CSV file against one of its columns, on a log y axis, as a PNG: the
//! held-out curve of a training run (`training/vae/heldout.csv`, CD against training hours),
//! or any `loss.csv`.
//!
//! `cargo run --release --example plot_csv -- FILE.csv X_COLUMN Y1,Y2,... TITLE OUT.png`
//!
//! e.g. `cargo run --release --example plot_csv -- training/vae/heldout.csv hours
//! clean_cd,sparse_cd "held-out CD x100" heldout.png`

use ggl_core::render::{Series, plot_log_curves};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [file, x_col, y_cols, title, out] = args.as_slice() else {
        return Err("usage: plot_csv FILE.csv X_COLUMN Y1,Y2,... TITLE OUT.png".into());
    };
    let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| format!("{file}: empty file"))?
        .split(',')
        .collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{file}: no column `{name}` (it has {})", header.join(", ")))
    };
    let x = column(x_col)?;
    let ys = y_cols
        .split(',')
        .map(|n| column(n).map(|k| (n, k)))
        .collect::<Result<Vec<_>, _>>()?;
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(i, line)| {
            line.split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| format!("{file}: line {}: {e}", i + 2))
        })
        .collect::<Result<_, _>>()?;
    let series: Vec<Series> = ys
        .iter()
        .map(|&(name, k)| Series {
            name: name.to_string(),
            points: rows
                .iter()
                .filter(|r| r.len() == header.len())
                .map(|r| (r[x], r[k]))
                .collect(),
        })
        .collect();
    plot_log_curves(&series, title, 720, 420).write_png(std::path::Path::new(out))?;
    println!("wrote {out}");
    Ok(())
}
