//! The `deltamush` command: bakes Delta Mush with self-intersection resolution into a skinned
//! glTF character's animation (`bake`), shows it on the bundled character (`demo`), and
//! describes a file (`info`).

mod bake;
mod cli;
mod demo;
mod evaluate;
mod glb;
mod info;
mod obj;
mod output;
mod progress;
mod report;
mod summary;

use clap::Parser;

/// Errors of the command, already phrased for the user.
type CliResult<T> = Result<T, String>;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    let outcome = match args.command {
        cli::Command::Bake(bake) => bake::run(&bake),
        cli::Command::Demo(demo) => demo::run(&demo),
        cli::Command::Info(info) => info::run(&info),
    };
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
