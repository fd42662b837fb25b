//! The `ggl` command-line tool: a thin layer over `ggl-core` and `ggl-model`.

mod alloc;
mod cli;
mod commands;
mod error_message;
mod output;
mod progress;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    alloc::keep_freed_pages();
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
            eprintln!("error: {}", error_message::error_message(&err));
            ExitCode::FAILURE
        }
    }
}
