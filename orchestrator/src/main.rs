//! The `orchestrator` command (see `orchestrator --help` and `orchestrator::cli`).

use std::process::ExitCode;

use clap::Parser;
use orchestrator::cli::{self, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli::logger::install(cli.verbose, cli.quiet);
    match cli::execute(cli) {
        Ok(cli::Outcome::Success) => ExitCode::SUCCESS,
        Ok(cli::Outcome::Diverged) => ExitCode::from(cli::DIVERGED_EXIT_CODE),
        Err(cli::CliError(message)) => {
            eprintln!("orchestrator: error: {message}");
            ExitCode::FAILURE
        }
    }
}
