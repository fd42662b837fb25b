//! The preset table and the configurations built from it: the paper's numbers as its text
//! gives them, the tuned row as the default, and overrides applied one by one.

use ggl_core::sampler::preset::{PAPER_INCOMPLETE, PAPER_SPARSE, TUNED_INCOMPLETE, TUNED_SPARSE};
use ggl_core::sampler::{GgLangevinConfig, Preset, SigmaSchedule};
use ggl_core::sampler::{Overrides, SamplerKind};
use ggl_core::scan::ScanMode;
use ggl_model::reconstruct::ReconstructConfig;
use ggl_model::reconstruct::Sampler;

fn gg(mode: ScanMode, o: &Overrides) -> GgLangevinConfig {
    match ReconstructConfig::new(mode, SamplerKind::GgLangevin, o)
        .unwrap()
        .sampler
    {
        Sampler::GgLangevin(c) => c,
        other => panic!("expected GG-Langevin, got {other:?}"),
    }
}

#[test]
fn the_paper_preset_holds_the_papers_numbers() {
    // Section 4, "Hyperparameters": N = 2000, sigma = 0.05 constant, beta = 0.03, lambda = 0.1.
    let paper = Overrides {
        preset: Preset::Paper,
        ..Default::default()
    };
    let c = gg(ScanMode::Sparse, &paper);
    assert_eq!(c.steps, 2000);
    assert_eq!(c.schedule, SigmaSchedule::Constant { sigma: 0.05 });
    assert_eq!(c.lr, 0.03);
    assert_eq!(c, GgLangevinConfig::sparse());
    let rc = ReconstructConfig::new(ScanMode::Sparse, SamplerKind::Map, &paper).unwrap();
    assert_eq!(rc.igr.lambda, 0.1);
    // Incomplete scans: cosine 0.2 -> 0.02 over 4000 of 5000 steps, beta 0.05, lambda 0.01.
    let c = gg(ScanMode::Incomplete, &paper);
    assert_eq!(c.steps, 5000);
    assert_eq!(c.lr, 0.05);
    assert_eq!(c.schedule, SigmaSchedule::incomplete());
    assert!((c.schedule.sigma(0) - 0.2).abs() < 1e-6);
    assert!((c.schedule.sigma(4000) - 0.02).abs() < 1e-6);
    assert!((c.schedule.sigma(4999) - 0.02).abs() < 1e-6);
    assert_eq!(c, GgLangevinConfig::incomplete());
    let rc = ReconstructConfig::new(ScanMode::Incomplete, SamplerKind::Daps, &paper).unwrap();
    assert_eq!(rc.igr.lambda, 0.01);
    match rc.sampler {
        Sampler::Daps(d) => assert_eq!((d.levels, d.inner_steps), (20, 250)),
        other => panic!("expected DAPS, got {other:?}"),
    }
    assert!(rc.partial);
    assert_eq!(PAPER_SPARSE.daps_levels, 8);
    assert_eq!(
        (PAPER_SPARSE.dps_steps, PAPER_INCOMPLETE.dps_steps),
        (500, 500)
    );
}

#[test]
fn with_no_preset_named_the_tuned_rows_apply() {
    for (mode, row) in [
        (ScanMode::Sparse, TUNED_SPARSE),
        (ScanMode::Incomplete, TUNED_INCOMPLETE),
    ] {
        let rc =
            ReconstructConfig::new(mode, SamplerKind::GgLangevin, &Overrides::default()).unwrap();
        assert_eq!(rc.igr.lambda, row.lambda);
        assert_eq!(
            rc.sampler,
            Sampler::GgLangevin(GgLangevinConfig::from_defaults(&row))
        );
        assert_eq!(Preset::default().defaults(mode), row);
    }
}

#[test]
fn overrides_replace_one_number_each_and_keep_the_rest() {
    let o = Overrides {
        preset: Preset::Paper,
        steps: Some(100),
        sigma: Some(0.3),
        sigma_end: Some(0.01),
        lambda: Some(0.5),
        ..Default::default()
    };
    let c = gg(ScanMode::Incomplete, &o);
    assert_eq!(c.steps, 100);
    assert_eq!(c.lr, PAPER_INCOMPLETE.lr);
    assert_eq!(
        c.schedule,
        SigmaSchedule::Cosine {
            start: 0.3,
            end: 0.01,
            length: 80
        }
    );
    let rc = ReconstructConfig::new(ScanMode::Incomplete, SamplerKind::Daps, &o).unwrap();
    assert_eq!(rc.igr.lambda, 0.5);
    match rc.sampler {
        Sampler::Daps(d) => assert_eq!((d.levels, d.inner_steps), (20, 5)),
        other => panic!("expected DAPS, got {other:?}"),
    }
    // DPS's step count is its noise schedule: an override of the steps sets it too.
    let rc =
        ReconstructConfig::new(ScanMode::Sparse, SamplerKind::Dps, &Overrides::default()).unwrap();
    match rc.sampler {
        Sampler::Dps(d) => assert_eq!(
            (d.steps, d.lr),
            (TUNED_SPARSE.dps_steps, TUNED_SPARSE.dps_lr)
        ),
        other => panic!("expected DPS, got {other:?}"),
    }
}

#[test]
fn a_schedule_end_on_a_constant_row_is_an_error() {
    let o = Overrides {
        preset: Preset::Paper,
        sigma_end: Some(0.01),
        ..Default::default()
    };
    let e = ReconstructConfig::new(ScanMode::Sparse, SamplerKind::GgLangevin, &o).unwrap_err();
    assert!(e.to_string().contains("cosine schedule only"), "{e}");
    for bad in [Some(0), None] {
        let o = Overrides {
            steps: bad,
            sigma: if bad.is_none() { Some(-1.0) } else { None },
            ..Default::default()
        };
        assert!(ReconstructConfig::new(ScanMode::Sparse, SamplerKind::GgLangevin, &o).is_err());
    }
}

#[test]
fn benchmark_folders_made_before_presets_read_as_the_papers() {
    let old: Overrides = serde_json::from_str(r#"{"steps": 3}"#).unwrap();
    assert_eq!(old.preset, Preset::Paper);
    let new: Overrides =
        serde_json::from_value(serde_json::to_value(Overrides::default()).unwrap()).unwrap();
    assert_eq!(new.preset, Preset::Tuned);
    assert_eq!("paper".parse::<Preset>().unwrap(), Preset::Paper);
    assert!("papers".parse::<Preset>().is_err());
}
