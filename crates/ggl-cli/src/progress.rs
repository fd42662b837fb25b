//! Progress bars on standard error (hidden when it is not a terminal).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `len` items, labelled `what`.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>10} [{bar:30}] {pos}/{len} {elapsed_precise} (eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// A bar over sampler steps with the current loss and sigma; feed it with [`show_step`].
pub fn steps_bar(prefix: &str) -> ProgressBar {
    let pb = ProgressBar::new(0);
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed_precise}, eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_prefix(prefix.to_string());
    pb
}

/// Show a sampler step on a [`steps_bar`] (every fifth step, and the last).
pub fn show_step(pb: &ProgressBar, s: &ggl_core::sampler::StepInfo) {
    if s.step.is_multiple_of(5) || s.step == s.steps {
        pb.set_length(s.steps as u64);
        pb.set_position(s.step as u64);
        pb.set_message(format!("loss {:.4} sigma {:.3}", s.loss, s.sigma));
    }
}
