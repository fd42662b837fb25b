//! The allocator. Tensor code allocates and frees large buffers every step; mimalloc reuses
//! them, and with purging off it keeps their pages instead of returning them to the system
//! 10 ms after a free and faulting them in again (about 40% of a GG-Langevin step of the
//! built-in model, BENCHMARKS.md). `benches/model.rs` includes this file.

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

unsafe extern "C" {
    /// mimalloc's `mi_option_set`.
    fn mi_option_set(option: std::ffi::c_int, value: std::ffi::c_long);
}

/// `mi_option_purge_delay` in mimalloc 2 and 3 (`mimalloc.h`); -1: never purge.
const MI_OPTION_PURGE_DELAY: std::ffi::c_int = 15;

/// Keep freed pages for reuse for the rest of the process.
pub fn keep_freed_pages() {
    // SAFETY: sets one of mimalloc's options, which mimalloc reads at each purge.
    unsafe { mi_option_set(MI_OPTION_PURGE_DELAY, -1) };
}
