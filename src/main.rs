//! The `demfat` command line: a thin layer that maps the library's results
//! to files, messages and exit codes.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand};

mod cli;
use cli::sweep::{collect, run_member, sweep, SlurmFlags, SweepAction};
use demfat::case::Case;
use demfat::runner::{run_case, Failure, RunOptions};

#[derive(Parser)]
#[command(
    name = "demfat",
    version,
    about = "Discrete element simulation of fatigue damage and fatigue crack growth"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case: writes DIR/history.csv and DIR/summary.json.
    Run {
        /// The case file (TOML).
        case: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// No progress line.
        #[arg(long)]
        quiet: bool,
        /// Continue an interrupted run from DIR/checkpoint.json.
        #[arg(long)]
        resume: bool,
        /// Worker threads (default: one per core); recorded in summary.json.
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
        threads: Option<u16>,
        /// Run even when the lattice's estimated memory exceeds this machine's.
        #[arg(long)]
        allow_large: bool,
    },
    /// Run a family of cases in parallel: DIR/<case>/..., DIR/sweep.csv,
    /// and DIR/sn.png for an amplitude sweep; or plan it, run one member,
    /// collect the members.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        action: Option<SweepAction>,
        /// The base case file (TOML).
        case: Option<PathBuf>,
        /// KEY=V1,V2,... or KEY=A..B (repeat for the product of several keys).
        #[arg(long = "vary")]
        vary: Vec<String>,
        /// Output folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cases run at once (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Write the members' case files and DIR/manifest.json, run nothing.
        #[arg(long)]
        plan: bool,
        #[command(flatten)]
        slurm: SlurmFlags,
    },
    /// Static K-calibration of a centre-cracked plate or of a specimen's
    /// cut: writes DIR/kcal.csv.
    Kcal {
        /// The case file (TOML), with [geometry.crack] and imposed stress.
        case: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Miner's rule for a case with a load history: runs the history and
    /// each of its loads alone, and prints Σ n_i/N_i.
    Miner {
        /// The case file (TOML) with [[loading.block]] or loading.history.
        case: PathBuf,
    },
    /// Check a case file without running it: the keys, the lattice's size
    /// (estimated first) and the specimen on the lattice.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Build the lattice even when its estimated memory exceeds this
        /// machine's.
        #[arg(long)]
        allow_large: bool,
    },
    /// Run the validation suite and print measured against theory.
    Validate {
        /// Include the fine lattices and long runs.
        #[arg(long)]
        full: bool,
        /// Where to write the report (markdown; its figures go to
        /// `figures/` beside it).
        #[arg(long, default_value = "validation/REPORT.md")]
        report: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            quiet,
            resume,
            threads,
            allow_large,
        } => run(
            &case,
            &out,
            RunFlags {
                quiet,
                resume,
                threads: threads.map(usize::from),
                allow_large,
            },
        ),
        Command::Kcal { case, out } => kcal(&case, &out),
        Command::Sweep {
            action: Some(SweepAction::RunMember { dir, member }),
            ..
        } => run_member(&dir, member),
        Command::Sweep {
            action:
                Some(SweepAction::Collect {
                    dir,
                    resubmit,
                    wait,
                }),
            ..
        } => collect(&dir, resubmit, wait),
        Command::Sweep {
            action: None,
            case,
            vary,
            out,
            jobs,
            plan,
            slurm,
        } => match (case, out) {
            (Some(case), Some(out)) if !vary.is_empty() => {
                sweep(&case, &vary, &out, jobs, plan, &slurm)
            }
            (case, _) => {
                eprintln!(
                    "error: {}: demfat sweep needs CASE, at least one --vary KEY=V1,V2,... and --out DIR",
                    case.map_or("sweep".into(), |c| c.display().to_string())
                );
                ExitCode::from(2)
            }
        },
        Command::Check { case, allow_large } => check(&case, allow_large),
        Command::Miner { case } => miner(&case),
        Command::Validate { full, report } => {
            let checks = demfat::studies::validate::run_suite(full, &mut std::io::stdout());
            if let Err(e) = demfat::studies::validate::report::write(&report, &checks, full) {
                eprintln!("error: {}: cannot write the report: {e}", report.display());
                return ExitCode::from(2);
            }
            println!("report: {}", report.display());
            if checks.iter().all(|c| c.passed) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn input_error(path: &std::path::Path, msg: &str) -> ExitCode {
    eprintln!("error: {}: {}", path.display(), msg);
    ExitCode::from(2)
}

/// `demfat miner`: the history's life and Σ n_i/N_i over its loads.
fn miner(path: &std::path::Path) -> ExitCode {
    let case = match Case::from_file(path) {
        Ok(c) => c,
        Err(e) => return input_error(path, &e.to_string()),
    };
    if case.loading.schedule.is_none() {
        return input_error(
            path,
            "the case has no load history: miner needs [[loading.block]] or loading.history",
        );
    }
    match demfat::studies::miner::miner(&case) {
        Ok(m) => {
            println!(
                "{:>14} {:>8} {:>14} {:>14} {:>10}",
                "amplitude", "ratio", "n_i (cycles)", "N_i (cycles)", "n_i/N_i"
            );
            for r in &m.rows {
                let life = r
                    .life
                    .map_or("no failure".to_string(), |n| format!("{n:.2}"));
                let fraction = r
                    .life
                    .map_or("-".to_string(), |n| format!("{:.4}", r.cycles / n));
                println!(
                    "{:>14.6e} {:>8} {:>14.2} {:>14} {:>10}",
                    r.amplitude,
                    r.ratio.value(),
                    r.cycles,
                    life,
                    fraction
                );
            }
            match m.history_life {
                Some(n) => println!(
                    "history: life {n:.2} cycles; Miner sum Σ n_i/N_i = {:.4}",
                    m.sum()
                ),
                None => println!(
                    "history: no failure before it ended; Σ n_i/N_i = {:.4} so far",
                    m.sum()
                ),
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(1)
        }
    }
}

/// `demfat check`: the case's keys, its estimated size, then the model.
fn check(path: &std::path::Path, allow_large: bool) -> ExitCode {
    let case = match Case::from_file(path) {
        Ok(c) => c,
        Err(e) => return input_error(path, &e.to_string()),
    };
    let estimate = demfat::case::size::SizeEstimate::of(&case);
    println!("{}: estimated {}", path.display(), estimate.describe());
    if !allow_large {
        if let Err(e) = estimate.guard(demfat::case::size::machine_memory()) {
            return input_error(path, &e);
        }
    }
    match demfat::model::Model::from_case(&case) {
        Ok(model) => {
            println!(
                "{}: ok: {} discs, {} contacts, {} initially broken",
                path.display(),
                model.lattice.particles.len(),
                model.lattice.contacts.len(),
                model.initial_state().broken_count()
            );
            if let Some(phase) = &model.factors.aggregate {
                let inside = phase.iter().filter(|p| **p).count();
                println!(
                    "{}: aggregates: {inside} of the discs ({:.3} of them)",
                    path.display(),
                    inside as f64 / phase.len() as f64
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => input_error(path, &e.to_string()),
    }
}

/// The flags of `demfat run`.
struct RunFlags {
    quiet: bool,
    resume: bool,
    threads: Option<usize>,
    allow_large: bool,
}

fn run(path: &std::path::Path, out: &std::path::Path, flags: RunFlags) -> ExitCode {
    let RunFlags {
        quiet,
        resume,
        threads,
        allow_large,
    } = flags;
    let case = match Case::from_file(path) {
        Ok(c) => c,
        Err(e) => return input_error(path, &e.to_string()),
    };
    let interrupt = interrupt_flag();
    let progress = !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let opts = RunOptions {
        out: Some(out),
        progress,
        interrupt: &interrupt,
        resume,
        threads,
        allow_large,
    };
    match run_case(&case, &opts) {
        Ok((_, result)) => {
            if !quiet {
                let life = result.cycles_to_stiffness(
                    case.stop
                        .stiffness_ratio
                        .unwrap_or(demfat::runner::DEFAULT_LIFE_RATIO),
                    case.stop.reference_cycle,
                );
                println!(
                    "{}: {} cycles, {} solves, {:.3} s, stop: {}, stiffness ratio {:.4}{}; wrote {}",
                    path.display(),
                    result.cycles(),
                    result.solves,
                    result.wall.as_secs_f64(),
                    result.stop,
                    result.history.last().map_or(1.0, |r| r.stiffness_ratio),
                    life.map_or(String::new(), |n| format!(", life {n:.2} cycles")),
                    out.display()
                );
            }
            if interrupt.load(Ordering::SeqCst) {
                ExitCode::from(130)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(Failure::Input(msg)) => input_error(path, &msg),
        Err(e) => {
            eprintln!("error: {}: {}", path.display(), e);
            ExitCode::from(1)
        }
    }
}

/// A ctrlc flag: Ctrl-C (or SIGTERM, as from `scancel`) sets it; a second
/// one exits at once.
fn interrupt_flag() -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    interrupt
}

fn kcal(path: &std::path::Path, out: &std::path::Path) -> ExitCode {
    use demfat::studies::kcal::{Calibration, KcalError};
    let case = match Case::from_file(path) {
        Ok(c) => c,
        Err(e) => return input_error(path, &e.to_string()),
    };
    let calibration = match Calibration::of(&case) {
        Ok(c) => c,
        Err(KcalError::Input(msg)) => return input_error(path, &msg),
        Err(e) => {
            eprintln!("error: {}: {}", path.display(), e);
            return ExitCode::from(1);
        }
    };
    if let Err(e) = calibration.write(&out.join("kcal.csv")) {
        eprintln!(
            "error: {}: cannot write to the output folder: {}",
            out.display(),
            e
        );
        return ExitCode::from(1);
    }
    match &calibration {
        Calibration::Crack(rows) => {
            for r in rows {
                println!(
                    "a = {:7.4} m  K = {:.4e} Pa m^0.5  K/K_Tada = {:.4}",
                    r.a,
                    r.k_lattice,
                    r.k_lattice / r.k_tada
                );
            }
        }
        Calibration::Cut(rows) => {
            for r in rows {
                let ratio = r.k_reference.map_or(String::new(), |k| {
                    format!("  K/K_E399 = {:.4}", r.k_lattice / k)
                });
                println!("a = {:7.4} m  K = {:.4e} Pa m^0.5{ratio}", r.a, r.k_lattice);
            }
        }
    }
    ExitCode::SUCCESS
}
