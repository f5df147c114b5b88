//! `umv`: reproduce the U-model marine-robotics paper, and run, compare, tune and sweep
//! controllers on the ROV and USV models.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use umv_sim::{RunOptions, Scenario};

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
    /// Run one controller of a scenario (or all) and write its time series as CSV.
    ///
    /// Example: `umv run scenarios/usv_paper.toml --controller u-model --out runs/`
    Run {
        /// The scenario file.
        scenario: PathBuf,
        /// The controller to run (default: every controller of the scenario).
        #[arg(long)]
        controller: Option<String>,
        /// Folder the CSV files are written to.
        #[arg(long, default_value = "runs")]
        out: PathBuf,
    },
    /// Run every controller of a scenario and print its tables.
    ///
    /// Example: `umv compare scenarios/rov_paper.toml`
    Compare {
        /// The scenario file.
        scenario: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("umv: {err:#}");
            ExitCode::FAILURE
        }
    }
}

fn execute(command: Command) -> Result<()> {
    match command {
        Command::Reproduce { out } => {
            anyhow::bail!(
                "`reproduce` is not built yet (the report of issue 7 has not landed); nothing was written to {}",
                out.display()
            )
        }
        Command::Run {
            scenario,
            controller,
            out,
        } => {
            let scenario = Scenario::from_file(&scenario)?;
            let names: Vec<String> = match controller {
                Some(name) => vec![name],
                None => scenario
                    .controllers
                    .iter()
                    .map(|c| c.name().to_string())
                    .collect(),
            };
            for name in names {
                let run = umv_sim::compare::run_one(&scenario, &name, &RunOptions::default())?;
                let path = out.join(format!("{}_{}.csv", scenario.name, name));
                umv_sim::output::write_atomic(&path, &umv_sim::output::record_csv(&run.record)?)?;
                println!(
                    "{}: {} samples -> {}",
                    name,
                    run.record.samples(),
                    path.display()
                );
            }
            Ok(())
        }
        Command::Compare { scenario } => {
            let scenario = Scenario::from_file(&scenario)?;
            let comparison = umv_sim::compare(&scenario, &RunOptions::default())
                .context("running the comparison")?;
            for (t, table) in scenario.tables.iter().enumerate() {
                println!("{}: {}", table.name, table.title);
                for run in &comparison.runs {
                    let cells: Vec<String> = run.tables[t]
                        .iter()
                        .map(|row| {
                            row.iter()
                                .map(|v| format!("{v:.3e}"))
                                .collect::<Vec<_>>()
                                .join(" ")
                        })
                        .collect();
                    println!(
                        "  {:<16} {} | sat {} {}",
                        run.controller,
                        cells.join(" | "),
                        run.summary.saturated_samples,
                        run.record.failure.as_deref().unwrap_or("")
                    );
                }
            }
            Ok(())
        }
    }
}
