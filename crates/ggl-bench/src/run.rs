//! Every case of a benchmark, shapes in parallel: each worker takes the next shape and runs
//! its methods one after the other, skipping the cases already in the run folder.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use ggl_core::PointCloud;
use ggl_core::io::{write_json_atomically, write_mesh};
use ggl_model::latent::LatentModel;
use ggl_model::reconstruct::MIN_POINTS;

use crate::case::{ground_truth_points, input_cloud, run_case};
use crate::config::{BenchConfig, CaseResult};
use crate::dataset::BenchShape;
use crate::guard::{into_inner, lock};
use crate::layout::{RunLayout, check_settings, mkdirs, read_case};
use crate::{BenchError, Result};

/// Reports each finished case: `(done, total, result)`.
pub type OnCase<'a> = &'a (dyn Fn(usize, usize, &CaseResult) + Sync);

/// What the workers share.
struct Shared<'a> {
    model: &'a LatentModel,
    cfg: &'a BenchConfig,
    layout: RunLayout,
    total: usize,
    done: AtomicUsize,
    results: Mutex<Vec<CaseResult>>,
    on_case: OnCase<'a>,
}

/// Run every case of `shapes` x `cfg.methods` not already in the run folder, `cfg.jobs`
/// shapes at a time. `on_case(done, total, result)` reports each finished case (cases found
/// done count at once). The first error stops the run; the cases finished by then are kept.
pub fn run_bench(
    model: &LatentModel,
    shapes: &[BenchShape],
    cfg: &BenchConfig,
    out: &Path,
    on_case: OnCase<'_>,
) -> Result<Vec<CaseResult>> {
    if cfg.methods.is_empty() {
        return Err(BenchError::NoMethods);
    }
    let shared = Shared {
        model,
        cfg,
        layout: RunLayout::new(out, cfg.input),
        total: shapes.len() * cfg.methods.len(),
        done: AtomicUsize::new(0),
        results: Mutex::new(Vec::new()),
        on_case,
    };
    check_settings(&shared.layout, cfg)?;
    let next = AtomicUsize::new(0);
    let failure: Mutex<Option<BenchError>> = Mutex::new(None);
    let work = || {
        while lock(&failure).is_none() {
            let Some(shape) = shapes.get(next.fetch_add(1, Ordering::SeqCst)) else {
                return;
            };
            if let Err(e) = run_shape(&shared, shape) {
                *lock(&failure) = Some(e);
            }
        }
    };
    std::thread::scope(|s| {
        for _ in 0..cfg.jobs.clamp(1, 64) {
            s.spawn(work);
        }
    });
    if let Some(e) = into_inner(failure) {
        return Err(e);
    }
    let mut results = into_inner(shared.results);
    results.sort_by(|a, b| (&a.category, &a.id, &a.method).cmp(&(&b.category, &b.id, &b.method)));
    Ok(results)
}

/// Every method on one shape; the input cloud and the ground truth's metric points are made
/// once, on the first case that needs them.
fn run_shape(w: &Shared<'_>, shape: &BenchShape) -> Result<()> {
    let mut cloud: Option<PointCloud> = None;
    let mut gt: Option<std::result::Result<PointCloud, String>> = None;
    for &method in &w.cfg.methods {
        let case_path = w.layout.case(&shape.id, method);
        let result = match read_case(&case_path)? {
            Some(r) => r,
            None => {
                let c = match &cloud {
                    Some(c) => c,
                    None => cloud.insert(input_cloud(shape, w.cfg, &w.layout)?),
                };
                if c.len() < MIN_POINTS {
                    return Err(BenchError::TooFewPoints {
                        id: shape.id.clone(),
                        points: c.len(),
                    });
                }
                let g = gt.get_or_insert_with(|| {
                    ground_truth_points(shape, w.cfg).map_err(|e| e.to_string())
                });
                let g = g.as_ref().map_err(|e| e.as_str());
                let (r, mesh) = run_case(w.model, shape, c, g, method, w.cfg);
                if let Some(m) = mesh {
                    let p = w.layout.mesh(&shape.id, method);
                    mkdirs(&p)?;
                    write_mesh(&p, &m)?;
                }
                mkdirs(&case_path)?;
                write_json_atomically(&case_path, &r)?;
                r
            }
        };
        let d = w.done.fetch_add(1, Ordering::SeqCst) + 1;
        (w.on_case)(d, w.total, &result);
        lock(&w.results).push(result);
    }
    Ok(())
}
