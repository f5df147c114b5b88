//! `umv`: reproduce the U-model marine-robotics paper, run, compare, tune and sweep
//! controllers on the ROV and USV models, and identify a U-model from a log.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use comfy_table::{CellAlignment, Table};
use umv_ident::{SavedModel, UModel};
use umv_report::format_mse;
use umv_scenario::{ControllerSpec, IdentifySpec, Initialisation, Scenario, TableSpec};
use umv_sim::{Progress, RunOptions, RunResult};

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
        /// Skip the SVG figures.
        #[arg(long)]
        no_plots: bool,
        /// Also write the report to this file with its figure links pointing into the
        /// results folder (`cargo xtask docs` writes docs/REPRODUCTION.md this way).
        #[arg(long)]
        docs: Option<PathBuf>,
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
        /// Also write each run's identification log (time, commands, measured outputs) to
        /// `<out>/<scenario>_<controller>_log.csv`, the format `umv identify` reads.
        #[arg(long)]
        log_csv: bool,
        /// Start the U-model controller named by `--controller` from this model file
        /// (written by `umv identify`), as if its entry said `initialisation = { kind =
        /// "file", path = ... }`; the path is relative to the working folder.
        #[arg(long, requires = "controller")]
        model_file: Option<PathBuf>,
    },
    /// Fit a U-model to a CSV log (time, commands, measured outputs) by batch least
    /// squares, score its predictions at the model's horizon on the held-out end of the log
    /// beside a linear ARX baseline of the same orders, and write the model file that a
    /// scenario's `initialisation = { kind = "file", path = ... }` reads.
    ///
    /// Example: `umv identify runs/usv_realistic_pid_log.csv --scenario
    /// scenarios/usv_realistic.toml --controller u-model --commands rudder_rad,thruster_cmd
    /// --outputs psi_rad,u_mps --out models/usv.json` (docs/IDENTIFY.md)
    Identify(IdentifyArgs),
    /// Tune a controller of a scenario by the documented pattern search (umv_sim::tuning)
    /// and print the tuned `[[controllers]]` entry; says whether it matches the one stored.
    ///
    /// Example: `umv tune scenarios/rov_realistic.toml --controller flc`
    Tune {
        /// The scenario file.
        scenario: PathBuf,
        /// The controller to start from.
        #[arg(long)]
        controller: String,
        /// Objective evaluations allowed.
        #[arg(long, default_value_t = umv_sim::tuning::DEFAULT_BUDGET)]
        budget: usize,
        /// The tuned entry's name (default: `<controller>-tuned`), e.g. `flc-tuned` for a
        /// search started from the scenario's `flc-incremental`.
        #[arg(long)]
        name: Option<String>,
    },
    /// Run every controller of a scenario and print its tables as Markdown: a row per
    /// controller, the MSE of every (window, channel) cell, the saturated samples.
    ///
    /// Example: `umv compare scenarios/rov_paper.toml`
    Compare {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Ablate the paper's U-model structure against ours (umv_sim::ablation): run the
    /// paper's structure with each part of ours and each pair, and ours with each part taken
    /// back, and print the Markdown tables (the reproduction report carries the same).
    ///
    /// Example: `umv ablate scenarios/rov_realistic.toml`
    Ablate {
        /// The scenario file.
        scenario: PathBuf,
        /// The controller taken as the paper's structure.
        #[arg(long, default_value = umv_sim::reproduction::ABLATED.0)]
        paper: String,
        /// The controller taken as ours.
        #[arg(long, default_value = umv_sim::reproduction::ABLATED.1)]
        ours: String,
    },
    /// Run every controller of the given scenarios with their floors, and write their time
    /// series, figures and a report of their tables and commands (as `reproduce` does for
    /// the paper's experiments).
    ///
    /// Example: `umv report scenarios/bluerov2_mission.toml scenarios/bluerov2_current.toml
    /// --title "BlueROV2 Heavy missions" --out results/bluerov2 --docs docs/BLUEROV2.md`
    Report {
        /// The scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// The report's title.
        #[arg(long, default_value = "Scenario report")]
        title: String,
        /// Folder the results are written to (the report as REPORT.md).
        #[arg(long)]
        out: PathBuf,
        /// Skip the SVG figures.
        #[arg(long)]
        no_plots: bool,
        /// Also write the report to this file with its figure links pointing into the
        /// results folder.
        #[arg(long)]
        docs: Option<PathBuf>,
    },
    /// Monte Carlo robustness sweep over the parameter uncertainty and faults of a
    /// scenario's `[sweep]` table, on every core; writes per-run CSV, the aggregate per
    /// controller (printed too), the breakdown per fault and box plots.
    ///
    /// Example: `umv sweep scenarios/rov_sweep.toml --runs 1000` (docs/ROBUSTNESS.md)
    Sweep(SweepArgs),
}

/// `umv identify LOG ...`: where the columns and the model structure come from.
#[derive(Debug, clap::Args)]
struct IdentifyArgs {
    /// The CSV log, with a header naming its columns.
    log: PathBuf,
    /// An identification file (TOML: `[columns]`, `held_out_fraction`, `[model]`;
    /// docs/IDENTIFY.md); the options below override it.
    #[arg(long)]
    spec: Option<PathBuf>,
    /// The time column (default `t_s`).
    #[arg(long)]
    time: Option<String>,
    /// The command columns, comma-separated, in the model's input order.
    #[arg(long, value_delimiter = ',')]
    commands: Vec<String>,
    /// The measured output columns, comma-separated, in the model's output order.
    #[arg(long, value_delimiter = ',')]
    outputs: Vec<String>,
    /// Fraction of the rows, at the end of the log, held out from the fit and scored.
    #[arg(long)]
    held_out: Option<f64>,
    /// Take the model structure from this scenario's U-model controller (with
    /// `--controller`), instead of the identification file's `[model]`.
    #[arg(long, requires = "controller")]
    scenario: Option<PathBuf>,
    /// The U-model controller of `--scenario`.
    #[arg(long, requires = "scenario")]
    controller: Option<String>,
    /// The model file written (JSON).
    #[arg(long)]
    out: PathBuf,
    /// Also draw the held-out part of the log with both models' predictions (SVG).
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// How to spread a sweep over machines, for `umv sweep --help`.
const SHARD_HELP: &str = "\
Sharding (one job per shard on a batch scheduler):
  Run i of a sweep draws its parameters and fault from (seed, i) only, so a sweep can be
  split into M shards that run anywhere, in any order: shard I computes the runs with
  i ≡ I (mod M) and writes runs-shard-I-of-M.csv. Then merge the shards' CSVs; the merged
  runs.csv is byte-identical to that of the unsharded sweep, and the aggregate is recomputed.

  # e.g. a Slurm job array of 10 tasks, each running one shard:
  #   sbatch --array=0-9 --wrap \\
  #     'umv sweep scenarios/rov_sweep.toml --runs 1000 --seed 1 \\
  #      --shard ${SLURM_ARRAY_TASK_ID}/10 --out sweeps/rov'
  # then, when every task has finished:
  umv sweep merge sweeps/rov sweeps/rov/runs-shard-*-of-10.csv

  Every file is written to a temporary file and renamed into place, so a job that is
  killed never leaves a half-written CSV for the merge to read.";

/// `umv sweep SCENARIO ...` or `umv sweep merge OUT SHARD_CSV...`.
#[derive(Debug, clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_long_help = SHARD_HELP
)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// The scenario file (with a `[sweep]` table).
    #[arg(required = true)]
    scenario: Option<PathBuf>,
    /// Runs per controller in the whole sweep (N).
    #[arg(long, required = true)]
    runs: Option<usize>,
    /// The sweep seed: run i draws from (seed, i) only.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Compute only the runs i ≡ I (mod M); shards are 0-based: I runs from 0 to M − 1.
    #[arg(long, value_name = "I/M", default_value = "0/1")]
    shard: umv_sim::sweep::Shard,
    /// Folder the results are written to (default: `results/sweeps/<scenario name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The controllers to sweep, comma-separated (default: the `[sweep]` table's list, or
    /// every controller of the scenario).
    #[arg(long, value_delimiter = ',')]
    controllers: Vec<String>,
    /// Also write every run's time series into OUT/records/ (for a few runs: run i alone is
    /// `--runs i+1 --shard i/i+1`).
    #[arg(long)]
    records: bool,
}

/// The subcommand of `umv sweep`.
#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Join the CSVs of a sharded sweep into OUT/runs.csv and recompute the aggregate and
    /// the plots.
    ///
    /// Example: `umv sweep merge sweeps/rov sweeps/rov/runs-shard-*-of-10.csv`
    Merge {
        /// Folder the merged results are written to.
        out: PathBuf,
        /// The shards' `runs-shard-I-of-M.csv` files.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// The `[[controllers]]` TOML entry of a controller, for pasting into a scenario file.
fn controller_toml(spec: &ControllerSpec) -> Result<String> {
    #[derive(serde::Serialize)]
    struct Entry<'a> {
        controllers: [&'a ControllerSpec; 1],
    }
    Ok(toml::to_string(&Entry {
        controllers: [spec],
    })?)
}

/// The link prefix from the folder of `file` to `folder`, with a trailing `/`:
/// `docs/REPRODUCTION.md` and `results` give `../results/`. Relative paths are taken from
/// the current folder; when no relative link exists, `folder` as given (made absolute).
fn relative_prefix(file: &Path, folder: &Path) -> Result<String> {
    let here = std::env::current_dir()?;
    let from = here.join(file.parent().unwrap_or(Path::new("")));
    let to = here.join(folder);
    let link = pathdiff::diff_paths(&to, &from).unwrap_or(to);
    let link = link.to_string_lossy().replace('\\', "/");
    Ok(if link.is_empty() {
        String::new()
    } else {
        format!("{link}/")
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("umv: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line, `a: b: c`, leaving out a cause whose text the line
/// already ends with (our errors' messages carry their source, which the chain repeats).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if line.is_empty() {
            line = text;
        } else if !line.ends_with(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// Reads a scenario file, validates its data and builds its plant and controllers once.
fn load(path: &Path) -> Result<Scenario> {
    let scenario = Scenario::from_file(path)?;
    umv_sim::check(&scenario, &path.display().to_string())?;
    Ok(scenario)
}

/// A progress bar as a [`Progress`] observer of a study.
struct Bar {
    bar: indicatif::ProgressBar,
    what: String,
}

impl Bar {
    /// A bar of `total` units with `template` (indicatif's syntax).
    fn new(total: usize, template: &str, what: String) -> Result<Self> {
        let bar = indicatif::ProgressBar::new(total as u64);
        bar.set_style(indicatif::ProgressStyle::with_template(template)?.progress_chars("=> "));
        bar.set_message(what.clone());
        Ok(Self { bar, what })
    }
}

impl Progress for Bar {
    fn advance(&self, done: usize, _total: usize, best: Option<f64>) {
        self.bar.set_position(done as u64);
        if let Some(best) = best {
            self.bar
                .set_message(format!("{}: objective {best:.4e}", self.what));
        }
    }
}

fn execute(command: Command) -> Result<()> {
    match command {
        Command::Reproduce {
            out,
            no_plots,
            docs,
        } => reproduce(&out, no_plots, docs.as_deref()),
        Command::Run {
            scenario,
            controller,
            out,
            log_csv,
            model_file,
        } => run(&scenario, controller, &out, log_csv, model_file),
        Command::Identify(args) => identify(args),
        Command::Tune {
            scenario,
            controller,
            budget,
            name,
        } => tune(&scenario, &controller, budget, name),
        Command::Sweep(args) => sweep(args),
        Command::Compare { scenario } => compare(&scenario),
        Command::Ablate {
            scenario,
            paper,
            ours,
        } => ablate(&scenario, &paper, &ours),
        Command::Report {
            scenarios,
            title,
            out,
            no_plots,
            docs,
        } => report(&scenarios, &title, &out, no_plots, docs.as_deref()),
    }
}

/// `umv report`: every controller of each scenario with its floor, the files and the report.
fn report(
    scenarios: &[PathBuf],
    title: &str,
    out: &Path,
    no_plots: bool,
    docs: Option<&Path>,
) -> Result<()> {
    // Every file is loaded and checked before anything runs.
    let loaded = scenarios
        .iter()
        .map(|path| Ok((load(path)?, path.display().to_string().replace('\\', "/"))))
        .collect::<Result<Vec<_>>>()?;
    let experiments = loaded
        .into_iter()
        .map(|(scenario, file)| {
            umv_sim::reproduction::run_experiment(scenario, &file)
                .with_context(|| format!("running {file}"))
        })
        .collect::<Result<Vec<_>>>()?;
    let reproduction = umv_sim::reproduction::Reproduction {
        experiments,
        energy: None,
    };
    let mut written = umv_report::figures::write_runs(&reproduction, out, !no_plots)?;
    let files: Vec<String> = scenarios
        .iter()
        .map(|p| p.display().to_string().replace('\\', "/"))
        .collect();
    let command = |docs: Option<&Path>| {
        let mut command = format!(
            "cargo run --release -- report {} --title \"{title}\" --out {}",
            files.join(" "),
            out.display()
        );
        if let Some(docs) = docs {
            command.push_str(&format!(" --docs {}", docs.display()));
        }
        command
    };
    let markdown = |prefix: &str| {
        umv_report::report::scenarios_markdown(title, &command(docs), &reproduction, prefix)
    };
    let main = out.join("REPORT.md");
    umv_report::output::write_atomic(&main, markdown("").as_bytes())?;
    written.push(main);
    if let Some(docs) = docs {
        let prefix = relative_prefix(docs, out)?;
        umv_report::output::write_atomic(docs, markdown(&prefix).as_bytes())?;
    }
    println!(
        "{} scenarios; {} files written to {}",
        scenarios.len(),
        written.len(),
        out.display()
    );
    Ok(())
}

/// `umv reproduce`: every experiment of the paper, its files, and the report.
fn reproduce(out: &Path, no_plots: bool, docs: Option<&Path>) -> Result<()> {
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message("running the paper's experiments with every controller");
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let started = std::time::Instant::now();
    let reproduction = umv_sim::reproduction::run()?;
    let ran = started.elapsed();
    spinner.set_message(format!("writing results to {}", out.display()));
    let written = umv_report::figures::write(&reproduction, out, !no_plots)?;
    if let Some(docs) = docs {
        let prefix = relative_prefix(docs, out)?;
        let report = umv_report::report::report_markdown(&reproduction, &prefix);
        umv_report::output::write_atomic(docs, report.as_bytes())?;
    }
    spinner.finish_and_clear();
    let runs: usize = reproduction
        .experiments
        .iter()
        .map(|e| e.comparison.runs.len())
        .sum();
    println!(
        "{} runs in {:.2} s; {} files written to {} (report: {})",
        runs,
        ran.as_secs_f64(),
        written.len(),
        out.display(),
        out.join("REPORT.md").display()
    );
    Ok(())
}

/// `umv run`: one controller of a scenario (or all), each run's time series as CSV, and its
/// identification log if asked; a U-model started from a model file if asked.
fn run(
    file: &Path,
    controller: Option<String>,
    out: &Path,
    log_csv: bool,
    model_file: Option<PathBuf>,
) -> Result<()> {
    let mut scenario = load(file)?;
    if let (Some(path), Some(name)) = (model_file, &controller) {
        scenario.controller(name)?;
        let Some(ControllerSpec::Umodel(spec)) =
            scenario.controllers.iter_mut().find(|c| c.name() == name)
        else {
            anyhow::bail!(
                "{}: --model-file: `{name}` is not a U-model controller",
                file.display()
            );
        };
        spec.initialisation = Initialisation::File { path };
    }
    let names: Vec<String> = match controller {
        Some(name) => vec![name],
        None => scenario
            .controllers
            .iter()
            .map(|c| c.name().to_string())
            .collect(),
    };
    for name in names {
        let run = umv_sim::run_one(&scenario, &name, &RunOptions::default())?;
        let path = out.join(format!("{}_{}.csv", scenario.name, name));
        umv_report::output::write_atomic(&path, &umv_report::output::record_csv(&run.record)?)?;
        let mse: Vec<String> = run
            .scores
            .summary
            .channels
            .iter()
            .zip(run.record.signal_names)
            .map(|(channel, signal)| format!("{signal} {}", format_mse(channel.mse)))
            .collect();
        println!(
            "{name}: {} samples, tracking MSE {} -> {}",
            run.record.samples(),
            mse.join(", "),
            path.display()
        );
        if log_csv {
            let record = &run.record;
            let path = out.join(format!("{}_{}_log.csv", scenario.name, name));
            umv_report::output::write_atomic(&path, &umv_report::log::log_csv(record)?)?;
            println!(
                "{name}: identification log -> {} (time t_s, commands {}, outputs {})",
                path.display(),
                record.command_names.join(","),
                record.signal_names[..record.tracked].join(",")
            );
        }
    }
    Ok(())
}

/// `umv identify`: a batch fit of a log, scored on its held-out end beside an ARX
/// baseline, written as a model file.
fn identify(args: IdentifyArgs) -> Result<()> {
    use umv_report::log::seconds;
    let mut spec = match &args.spec {
        Some(file) => IdentifySpec::from_file(file)?,
        None => IdentifySpec::default(),
    };
    if let Some(time) = args.time {
        spec.columns.time = time;
    }
    if !args.commands.is_empty() {
        spec.columns.commands = args.commands;
    }
    if !args.outputs.is_empty() {
        spec.columns.outputs = args.outputs;
    }
    if let Some(fraction) = args.held_out {
        spec.held_out_fraction = fraction;
    }
    if let (Some(file), Some(name)) = (&args.scenario, &args.controller) {
        let scenario = load(file)?;
        let ControllerSpec::Umodel(controller) = scenario.controller(name)? else {
            anyhow::bail!("{}: `{name}` is not a U-model controller", file.display());
        };
        if spec.model.is_some() {
            anyhow::bail!(
                "the model structure is given twice: by --spec's [model] and by --scenario"
            );
        }
        spec.model = Some(controller.settings.model.clone());
    }
    let named = args
        .spec
        .as_ref()
        .map_or_else(String::new, |f| format!("{}: ", f.display()));
    spec.validate()
        .map_err(|err| anyhow::anyhow!("{named}`{}`: {}", err.field, err.reason))?;
    let Some(config) = spec.model else {
        anyhow::bail!(
            "no model structure: give --spec with a [model] or --scenario and --controller"
        );
    };
    let bytes = std::fs::read(&args.log).with_context(|| args.log.display().to_string())?;
    let log = umv_report::log::read_log(&bytes, &args.log, &spec.columns)?;
    let model = UModel::new(config.clone())?;
    let result = umv_ident::identify(&model, &log.commands, &log.outputs, spec.held_out_fraction)?;
    let saved = SavedModel {
        config,
        parameters: result.fit.parameters.clone(),
        sample_period_s: Some(log.sample_period_s),
    };
    umv_report::output::write_atomic(&args.out, &umv_report::output::json(&saved)?)?;
    println!(
        "{}: {} rows at h = {} s; fitted on the first {}, scored on the last {}\n",
        args.log.display(),
        log.rows(),
        seconds(log.sample_period_s),
        result.training_rows,
        result.held_out_rows
    );
    let mut table = Table::new();
    table.load_preset(comfy_table::presets::ASCII_MARKDOWN);
    table.set_header([
        "output",
        "horizon",
        "U-model RMS (held out)",
        "ARX RMS (held out)",
        "U-model / ARX",
        "condition",
    ]);
    for (row, name) in spec.columns.outputs.iter().enumerate() {
        let (umodel, arx) = (result.prediction_rms[row], result.arx_prediction_rms[row]);
        let horizon = model.horizon(row);
        table.add_row([
            name.clone(),
            format!(
                "{horizon} ({} s)",
                seconds(horizon as f64 * log.sample_period_s)
            ),
            format!("{umodel:.4e}"),
            format!("{arx:.4e}"),
            format!("{:.3}", umodel / arx),
            format!("{:.2e}", result.fit.condition[row]),
        ]);
    }
    for column in table.column_iter_mut().skip(1) {
        column.set_cell_alignment(CellAlignment::Right);
    }
    println!("{table}\n\nmodel -> {}", args.out.display());
    if let Some(path) = &args.plot {
        plot_held_out(&model, &result, &log, &spec.columns.outputs, path)?;
        println!("figure -> {}", path.display());
    }
    Ok(())
}

/// The figure of `umv identify --plot`: each output's held-out samples with the fitted
/// U-model's and the ARX baseline's predictions of them.
fn plot_held_out(
    model: &UModel,
    result: &umv_ident::Identification,
    log: &umv_report::log::Log,
    names: &[String],
    path: &Path,
) -> Result<()> {
    let (start, umodel, arx) = (
        result.training_rows,
        &result.predictions,
        &result.arx_predictions,
    );
    let r = model.outputs();
    let samples = umodel.len() / r;
    let times: Vec<Vec<f64>> = (0..r)
        .map(|row| {
            (0..samples)
                .map(|i| log.time_s[start + i + model.horizon(row)])
                .collect()
        })
        .collect();
    let outputs: Vec<umv_report::plots::HeldOut> = (0..r)
        .map(|row| {
            let column = |values: &[f64]| (0..samples).map(|i| values[i * r + row]).collect();
            umv_report::plots::HeldOut {
                name: &names[row],
                horizon_s: model.horizon(row) as f64 * log.sample_period_s,
                times_s: &times[row],
                measured: (0..samples)
                    .map(|i| log.outputs[(start + i + model.horizon(row)) * r + row])
                    .collect(),
                umodel: column(umodel),
                arx: column(arx),
            }
        })
        .collect();
    umv_report::plots::held_out_predictions(
        "Held-out predictions at each output's horizon",
        &outputs,
        path,
    )?;
    Ok(())
}

/// `umv tune`: the documented search from one controller, its `[[controllers]]` entry.
fn tune(scenario: &Path, controller: &str, budget: usize, name: Option<String>) -> Result<()> {
    let scenario = load(scenario)?;
    let bar = Bar::new(
        budget,
        "{msg} [{bar:30}] {pos}/{len} evaluations",
        format!("tuning {controller}"),
    )?;
    let mut tuned = umv_sim::tuning::tune(&scenario, controller, budget, &bar)?;
    bar.bar.finish_and_clear();
    if let Some(name) = name {
        let record = tuned.spec.tuning().cloned();
        tuned.spec = tuned.spec.renamed(name, record);
    }
    let name = tuned.spec.name().to_string();
    let evaluations = tuned.spec.tuning().map_or(0, |t| t.evaluations);
    eprintln!(
        "{controller}: objective {:.4e} (effort {:+.1} % over the budget) -> {name}: {:.4e} \
         ({:+.1} %) after {evaluations} evaluations",
        tuned.start.objective,
        100.0 * tuned.start.excess,
        tuned.best.objective,
        100.0 * tuned.best.excess,
    );
    match scenario.controller(&name) {
        Ok(stored) if *stored == tuned.spec => {
            eprintln!("the scenario's `{name}` is exactly this result (reproduced)");
        }
        Ok(_) => eprintln!("the scenario's `{name}` differs from this result"),
        Err(_) => eprintln!("the scenario has no `{name}` yet"),
    }
    println!("{}", controller_toml(&tuned.spec)?);
    Ok(())
}

/// `umv ablate`: the ablation of the paper's structure against ours, as Markdown.
fn ablate(scenario: &Path, paper: &str, ours: &str) -> Result<()> {
    let scenario = load(scenario)?;
    let ablation = umv_sim::ablation::ablate(&scenario, paper, ours, &RunOptions::default())
        .context("running the ablation")?;
    print!(
        "{}",
        umv_report::ablation::ablation_markdown(&ablation, None)
    );
    Ok(())
}

/// `umv compare`: every controller of a scenario, its tables as Markdown.
fn compare(scenario: &Path) -> Result<()> {
    let scenario = load(scenario)?;
    let comparison =
        umv_sim::compare(&scenario, &RunOptions::default()).context("running the comparison")?;
    for (t, table) in scenario.tables.iter().enumerate() {
        println!("{}: {}\n", table.name, table.title);
        println!("{}\n", mse_table(table, &comparison.runs, t));
    }
    for run in &comparison.runs {
        if let Some(failure) = &run.record.failure {
            println!("{} stopped {failure}", run.controller);
        }
    }
    Ok(())
}

/// Table `t` of every run as an aligned Markdown table: a row per controller, a column per
/// (window, channel) cell with its MSE, and the count of saturated samples.
fn mse_table(table: &TableSpec, runs: &[RunResult], t: usize) -> Table {
    let mut text = Table::new();
    text.load_preset(comfy_table::presets::ASCII_MARKDOWN);
    let mut header = vec!["controller".to_string()];
    header.extend(table.cell_labels());
    header.push("saturated samples".to_string());
    text.set_header(header);
    for run in runs {
        let mut row = vec![run.controller.clone()];
        row.extend(
            run.scores.tables[t]
                .iter()
                .flatten()
                .map(|&mse| format_mse(mse)),
        );
        row.push(run.scores.summary.saturated_samples.to_string());
        text.add_row(row);
    }
    for column in text.column_iter_mut().skip(1) {
        column.set_cell_alignment(CellAlignment::Right);
    }
    text
}

/// `umv sweep`: run a shard (or all) of a sweep, or merge shards.
fn sweep(args: SweepArgs) -> Result<()> {
    use umv_report::sweep as report;
    use umv_sim::sweep::{self, SweepOptions};
    if let Some(SweepCommand::Merge { out, shards }) = args.merge {
        let tables = shards
            .iter()
            .map(|path| {
                let bytes = std::fs::read(path).with_context(|| path.display().to_string())?;
                Ok((path.clone(), report::from_csv(&bytes, path)?))
            })
            .collect::<Result<Vec<_>>>()?;
        let merged = report::merge(tables)?;
        let _held = umv_report::HeldFolder::acquire(&out, &[])?;
        let name = merged
            .rows
            .first()
            .map_or_else(String::new, |row| row.scenario.clone());
        let written = report::write(&merged, &name, &out, "")?;
        print!("{}", report::markdown(&merged));
        println!(
            "{} shards merged; {} files written to {}",
            shards.len(),
            written.len(),
            out.display()
        );
        return Ok(());
    }
    let (Some(file), Some(runs)) = (args.scenario, args.runs) else {
        anyhow::bail!("umv sweep needs a scenario and --runs (or `merge`)");
    };
    if runs == 0 {
        anyhow::bail!("--runs 0: a sweep needs at least one run");
    }
    let scenario = load(&file)?;
    let spec = sweep::spec_of(&scenario)?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("results/sweeps").join(&scenario.name));
    let options = SweepOptions {
        runs,
        seed: args.seed,
        shard: args.shard,
        controllers: args.controllers,
        keep_records: args.records,
    };
    let controllers = sweep::selected_controllers(&scenario, spec, &options)?.len();
    // Writable, ours alone, and clear of an earlier killed sweep's debris, before any run.
    let held = umv_report::HeldFolder::acquire(&out, &["records"])?;
    let records = held.path().join("records");
    let total = options.shard.runs(runs).count() * controllers;
    let bar = Bar::new(
        total,
        "{msg} [{bar:30}] {pos}/{len} runs, {elapsed} (ETA {eta})",
        format!("sweeping {}", scenario.name),
    )?;
    let started = std::time::Instant::now();
    let write_record = |row: &sweep::RunRow, record: &umv_sim::Record| {
        let path = records.join(format!("run-{}-{}.csv", row.run, row.controller));
        umv_report::output::record_csv(record)
            .and_then(|csv| umv_report::output::write_atomic(&path, &csv))
            .map_err(|err| err.to_string())
    };
    let table = sweep::run(&scenario, &options, &bar, &write_record)?;
    let elapsed = started.elapsed();
    bar.bar.finish_and_clear();
    let written = report::write(&table, &scenario.name, &out, &options.shard.suffix())?;
    let success = &spec.success;
    println!(
        "Success: the run completes, every recorded signal is finite, and |r - y| <= {:?} \
         (per channel: {}) outside the first {} s after t = 0 and after every reference step.\n",
        success.error_bound,
        table.channel_names.join(", "),
        success.settling_allowance_s
    );
    print!("{}", report::markdown(&table));
    println!(
        "{total} runs ({controllers} controllers) in {:.1} s on {} threads; {} files written to {}",
        elapsed.as_secs_f64(),
        // The pool the sweep ran on (RAYON_NUM_THREADS, or one thread per core).
        rayon::current_num_threads(),
        written.len(),
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{one_line, relative_prefix};
    use anyhow::Context;
    use std::path::Path;

    #[test]
    fn an_error_reads_as_one_line_without_repeats() {
        let source = std::fs::read_to_string("/nonexistent/umv.toml").expect_err("no such file");
        let reason = source.to_string();
        let err = Err::<(), _>(umv_report::ReportError::Io {
            path: "/nonexistent/umv.toml".into(),
            source,
        })
        .context("reading the scenario")
        .expect_err("an error");
        assert_eq!(
            one_line(&err),
            format!("reading the scenario: /nonexistent/umv.toml: {reason}")
        );
    }

    #[test]
    fn report_links_point_from_the_report_to_the_results() {
        let prefix = |file: &str, folder: &str| {
            relative_prefix(Path::new(file), Path::new(folder)).expect("a current folder")
        };
        assert_eq!(prefix("docs/REPRODUCTION.md", "results"), "../results/");
        assert_eq!(prefix("REPORT.md", "results"), "results/");
        assert_eq!(prefix("results/REPORT.md", "results"), "");
        assert_eq!(prefix("./docs/R.md", "./out/run"), "../out/run/");
        assert_eq!(prefix("/a/b/R.md", "/a/c"), "../c/");
    }
}
