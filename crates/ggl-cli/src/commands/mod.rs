//! One module per subcommand.

mod bench;
mod data_import;
mod data_prepare;
mod data_signs;
mod data_synth;
mod demo;
mod eval;
mod normals;
pub mod reconstruct;
mod reconstruct_igr;
mod reconstruct_poisson;
mod render;
mod sample;
mod scan;
mod train;

use std::process::ExitCode;

use crate::cli::{Cli, Command, DataCommand, TrainCommand};

/// Run the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Bench(args) => bench::run(&args),
        Command::Demo(args) => demo::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Data(DataCommand::Prepare(args)) => data_prepare::run(&args),
        Command::Data(DataCommand::Synth(args)) => data_synth::run(&args),
        Command::Data(DataCommand::ImportFurniture(args)) => data_import::run(&args),
        Command::Data(DataCommand::Signs(args)) => data_signs::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Reconstruct(args) => reconstruct::run(&args),
        Command::Sample(args) => sample::run(&args),
        Command::Scan(args) => scan::run(&args),
        Command::Normals(args) => normals::run(&args),
        Command::Train(TrainCommand::Vae(args)) => train::vae(&args),
        Command::Train(TrainCommand::Prior(args)) => train::prior(&args),
    }
}
