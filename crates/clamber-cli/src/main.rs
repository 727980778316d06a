//! The `clamber` command-line tool.
//!
//! Exit codes: 0 success, 1 the job ran but found nothing (e.g. an infeasible configuration), 2 bad input
//! or usage.

mod bench;
mod bench_sparse;
mod check;
mod data;
mod flags;
mod interrupt;
mod learn;
mod output;
mod plan;
mod plan_report;
mod progress;
mod render;
mod replan;
mod search_args;
mod steps;
mod terrain;
mod train;
mod verify;
mod wall;

pub use flags::{classifier_error, heuristic_weight, load_classifier, time_limit};

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Learning-assisted multi-step motion planning for legged climbing robots.
#[derive(Parser)]
#[command(name = "clamber", version, about, long_about = None)]
struct Cli {
    /// Replace output files that already exist (inputs are never replaced).
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Command,
}

/// `println!` that ends the program quietly when standard output is a closed pipe (`clamber ... | head -1`),
/// as a Unix tool killed by SIGPIPE would, instead of panicking.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                $crate::exit_broken_pipe();
            }
        }
    }};
}

/// `eprintln!` that never panics: a message to standard error whose reader has gone (`clamber ... 2>&1 | head
/// -1`, a closed terminal) is dropped, as diagnostics may be; std's `eprintln!` would panic on the failed write.
#[macro_export]
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Ends the program after standard output was closed by its reader: exit status 141, as for SIGPIPE.
pub fn exit_broken_pipe() -> ! {
    std::process::exit(141)
}

#[derive(Subcommand)]
enum Command {
    /// Plan a problem: a multi-step motion from the start stance until a hand grasps the goal hold.
    Plan(plan::Args),
    /// Re-check a plan file against every rule of docs/model.md sections 5-6 (exit 0 valid, 1 invalid).
    Verify(verify::Args),
    /// Draw a plan (or a problem) as SVG, optionally animated.
    Render(render::Args),
    /// Replan from a motion of a plan on a wall that changed (holds gone or moved): a new plan from where the
    /// robot stands, reusing the plan's motions that are still valid.
    Replan(replan::Args),
    /// The paper's experiments: every planner on the shipped problems, several seeds; logs, tables, a chart.
    Bench(bench::Args),
    /// Generate a random terrain and problem with a given step count (verified by exhaustive search).
    Terrain(terrain::TerrainArgs),
    /// A problem's step count m: the fewest one-step motions after which a hand grasps the goal hold.
    Steps(steps::StepsArgs),
    /// Check a configuration's feasibility at a stance, test by test (default: the problem's start).
    Check(check::Args),
    /// Generate labelled training transitions (JSON Lines), in parallel, deterministic for a seed.
    Data(data::Args),
    /// Make a classifier for a robot in one command: label (resumably), train, evaluate, register.
    Learn(learn::LearnArgs),
    /// Merge the shard files of one `data --shard K/N` run, checking that no shard or block is missing or
    /// repeated and that their headers agree.
    Merge(data::MergeArgs),
    /// Train a transition classifier (MLP or SVM) on a labels file, with k-fold cross-validation.
    Train(train::TrainArgs),
    /// Score a saved classifier on any labels file: eps+, eps-, accuracy, AUC, time per query.
    Eval(train::EvalArgs),
    /// Print a shell completion script, e.g. `clamber completions bash > ~/.local/share/bash-completion/completions/clamber`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// An error that ends the program with exit code 2 (bad input).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file failed to load or validate.
    #[error(transparent)]
    Model(#[from] clamber::model::ModelError),
    /// A stance/support could not be set up.
    #[error(transparent)]
    Statics(#[from] clamber::statics::StaticsError),
    /// An argument is malformed or inconsistent with the problem.
    #[error("{0}")]
    Usage(String),
}

/// The command line's grammar: the derived one, with every option whose value is not a path taking values that
/// start with `-` (`--stance -,1,2,3` for a free limb, `--seed -inf`, `--shard -1/2`), so that such a value
/// reaches its own parser and is refused there with the flag named, not taken for an unknown flag. Path
/// options keep clap's default, so `--out --force` still reads as a missing value.
fn grammar() -> clap::Command {
    fn hyphens(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(|arg| {
            let path = matches!(
                arg.get_value_hint(),
                clap::ValueHint::AnyPath | clap::ValueHint::FilePath | clap::ValueHint::DirPath
            );
            if arg.get_action().takes_values() && !path && !arg.is_positional() {
                arg.allow_hyphen_values(true)
            } else {
                arg
            }
        })
        .mut_subcommands(hyphens)
    }
    use clap::CommandFactory;
    hyphens(Cli::command())
}

fn main() -> ExitCode {
    use clap::FromArgMatches;
    let cli = Cli::from_arg_matches(&grammar().get_matches()).unwrap_or_else(|e| e.exit());
    output::set_force(cli.force);
    let result = match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Check(args) => check::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Render(args) => render::run(args),
        Command::Replan(args) => replan::run(args),
        Command::Terrain(args) if args.wall => wall::wall(&args),
        Command::Terrain(args) => terrain::terrain(args),
        Command::Steps(args) => steps::steps(args),
        Command::Data(args) => data::run(args),
        Command::Merge(args) => data::merge(args),
        Command::Learn(args) => learn::learn(args),
        Command::Train(args) => train::train(args),
        Command::Eval(args) => train::eval(args),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            let mut out = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "clamber", &mut out);
            output::write(std::path::Path::new("-"), &out).map(|()| ExitCode::SUCCESS)
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            crate::tell!("error: {e}");
            ExitCode::from(2)
        }
    }
}
