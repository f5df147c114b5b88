//! `umv`: reproduce the U-model marine-robotics paper, and run, compare, tune and sweep
//! controllers on the ROV and USV models.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// U-model adaptive control of unmanned marine vehicles.
#[derive(Debug, Parser)]
#[command(name = "umv", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands of `umv`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Run the paper's ROV and USV experiments and write tables, plots and REPORT.md.
    ///
    /// Example: `umv reproduce --out results/`
    Reproduce {
        /// Folder the results are written to.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Reproduce { out } => {
            eprintln!(
                "umv: `reproduce` is not built yet (the harness of issue 7 has not landed); nothing was written to {}",
                out.display()
            );
            ExitCode::from(2)
        }
    }
}
