//! Lines on standard output. A reader that closes early (`ggl bench ... | head -3`) is not an
//! error: the command goes on, writes its files and exits with success; the lines it would
//! still print are dropped. Other write errors are reported once on standard error.

use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once standard output has failed: later lines are not tried again.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Print a line (`format!` arguments) on standard output, as `println!` does, without
/// panicking when standard output is closed.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::output::line(format_args!($($arg)*))
    };
}
pub(crate) use say;

/// Write one line to standard output; see [`say!`].
pub fn line(args: fmt::Arguments<'_>) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = io::stdout().lock();
    if let Err(err) = out
        .write_fmt(format_args!("{args}\n"))
        .and_then(|()| out.flush())
    {
        CLOSED.store(true, Ordering::Relaxed);
        if err.kind() != io::ErrorKind::BrokenPipe {
            let _ = writeln!(
                io::stderr(),
                "warning: cannot write to standard output: {err}"
            );
        }
    }
}
