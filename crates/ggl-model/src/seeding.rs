//! Seeded random draws that do not depend on what other threads draw.
//!
//! burn's CPU backend keeps one random stream for the whole process: [`Device::seed`] replaces
//! it, and a parameter draws its initial value from it when it is first used, not when its
//! module is made. Two models made at once on two threads (two trainings in one process, a
//! library user's worker threads, a test harness) would take turns on that stream in no fixed
//! order, and the same seed would give different weights. [`seeded_stream`] holds a
//! process-wide lock from the seed until it is dropped; [`build_seeded`] holds it until every
//! parameter of the module it makes has been drawn.

use std::sync::{Mutex, MutexGuard};

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};

static STREAM: Mutex<()> = Mutex::new(());

/// The device's random stream, seeded and held by this thread until the value is dropped.
/// Another thread's `seeded_stream` waits; draws made while it is held come in this thread's
/// order only. Not re-entrant: do not call it again on the same thread while one is held.
#[must_use = "the stream is released when this value is dropped"]
pub struct SeededStream {
    _held: MutexGuard<'static, ()>,
}

/// Seed the device's random stream and hold it (see [`SeededStream`]).
pub fn seeded_stream(device: &Device, seed: u64) -> SeededStream {
    // A panic while the stream was held leaves nothing inconsistent behind: the next holder
    // seeds it anew.
    let held = STREAM
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    device.seed(seed);
    SeededStream { _held: held }
}

/// Make a module with `build` and draw every parameter it has not drawn yet, in the
/// module's own order, all from the stream seeded with `seed`: the same weights for the same
/// seed whatever other threads draw through [`seeded_stream`] or `build_seeded` (a draw made
/// without them, such as a lazy parameter of a module made with a plain `new`, still takes
/// from the stream unheld). `build` may itself use the parameters (a first forward
/// pass fixes them in forward order); those are not drawn again.
pub fn build_seeded<M: Module>(device: &Device, seed: u64, build: impl FnOnce() -> M) -> M {
    let _stream = seeded_stream(device, seed);
    let module = build();
    module.visit(&mut DrawAll);
    module
}

/// Reads every float parameter, which draws the ones still lazy.
struct DrawAll;

impl ModuleVisitor for DrawAll {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}
