use std::process::ExitCode;

use ggl_core::io::{read_mesh, write_json_atomically, write_point_cloud};
use ggl_core::scan::{ScanConfig, scan_mesh};

use crate::cli::ScanArgs;
use crate::output::say;

pub fn run(args: &ScanArgs) -> anyhow::Result<ExitCode> {
    if !(1..=100).contains(&args.scans) {
        anyhow::bail!("--scans must be between 1 and 100");
    }
    if !(args.noise >= 0.0 && args.noise < 1.0) {
        anyhow::bail!("--noise must be in [0, 1)");
    }
    let mesh = read_mesh(&args.input)?;
    let config = ScanConfig {
        mode: args.mode,
        scans: args.scans,
        noise: args.noise,
        ..Default::default()
    };
    let (cloud, record) =
        scan_mesh(&mesh, &config, args.seed).map_err(|e| e.in_file(&args.input))?;
    write_point_cloud(&args.out, &cloud)?;
    if let Some(path) = &args.json {
        let mut v = serde_json::to_value(&record)?;
        v["input"] = serde_json::json!(args.input);
        v["output"] = serde_json::json!(args.out);
        write_json_atomically(path, &v)?;
    }
    say!(
        "{} scan of {}: {} points from {} viewpoints{}",
        args.mode,
        args.input.display(),
        record.points,
        record.viewpoints.len(),
        record.plane.map_or(String::new(), |p| format!(
            ", {:.0}% of the surface cut away",
            100.0 * p.surface_fraction_beyond
        ))
    );
    Ok(ExitCode::SUCCESS)
}
