//! The `clamber` command-line tool.
//!
//! Exit codes: 0 success, 1 the job ran but found nothing (e.g. an infeasible configuration), 2 bad input
//! or usage.

mod check;
mod data;
mod learn;
mod progress;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Learning-assisted multi-step motion planning for legged climbing robots.
#[derive(Parser)]
#[command(name = "clamber", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a configuration's feasibility at a stance, test by test (default: the problem's start).
    Check(check::Args),
    /// Generate labelled training transitions (JSON Lines), in parallel, deterministic for a seed.
    Data(data::Args),
    /// Train a transition classifier (MLP or SVM) on a labels file, with k-fold cross-validation.
    Train(learn::TrainArgs),
    /// Score a saved classifier on any labels file: eps+, eps-, accuracy, AUC, time per query.
    Eval(learn::EvalArgs),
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(args) => check::run(args),
        Command::Data(args) => data::run(args),
        Command::Train(args) => learn::train(args),
        Command::Eval(args) => learn::eval(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
