//! `hri`, the operator command line: parses arguments and calls into the
//! library crates; no logic lives only here.

mod deictic;
mod svg;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "hri", about = "Operator command line of the hri fleet")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Choose how to point to a person or product (thesis ch. 4).
    Deictic(deictic::DeicticArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Deictic(args) => deictic::run(args),
    };
    result.unwrap_or_else(|e| {
        eprintln!("error: {e:#}");
        ExitCode::FAILURE
    })
}
