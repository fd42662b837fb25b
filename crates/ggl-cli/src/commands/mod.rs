//! One module per subcommand.

mod data_prepare;
mod data_synth;
mod eval;
mod render;
mod scan;

use std::process::ExitCode;

use crate::cli::{Cli, Command, DataCommand};

/// Run the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Eval(args) => eval::run(&args),
        Command::Data(DataCommand::Prepare(args)) => data_prepare::run(&args),
        Command::Data(DataCommand::Synth(args)) => data_synth::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Scan(args) => scan::run(&args),
    }
}
