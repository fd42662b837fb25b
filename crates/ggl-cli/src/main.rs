//! The `ggl` command-line tool: a thin layer over `ggl-core` and `ggl-model`.

mod cli;
mod commands;
mod progress;

use std::process::ExitCode;

use clap::Parser;

// Tensor code allocates and frees large buffers every step; mimalloc keeps the pages instead of
// returning them to the system and faulting them in again (about 30% of a decoder step).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::run(cli) {
        Ok(code) => code,
        Err(err) => {
            // A closed pipe (`ggl eval ... | head`) is not an error.
            if err
                .chain()
                .filter_map(|e| e.downcast_ref::<std::io::Error>())
                .any(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
