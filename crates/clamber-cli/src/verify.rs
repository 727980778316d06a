//! `clamber verify`: an independent check of a plan file against MODEL.md sections 5 and 6.

use crate::CliError;
use clamber::search::PlanFile;
use clamber::statics::EquilibriumSolver;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `clamber verify`.
#[derive(clap::Args)]
pub struct Args {
    /// Plan file (JSON).
    plan: PathBuf,
    /// Decide equilibrium with the clarabel reference instead of the fast simplex.
    #[arg(long)]
    reference: bool,
}

/// Reads a plan file.
pub fn read_plan(path: &Path) -> Result<PlanFile, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Usage(format!("{}: cannot read file: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| CliError::Usage(format!("{}: not a plan file: {e}", path.display())))
}

/// Runs `clamber verify`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let file = read_plan(&a.plan)?;
    let solver = if a.reference { EquilibriumSolver::Reference } else { EquilibriumSolver::Fast };
    match clamber::verify::verify(&file, solver) {
        Ok(r) => {
            println!("{}: valid ({} motions, {} waypoints checked)", a.plan.display(), r.motions, r.waypoints);
            Ok(ExitCode::SUCCESS)
        }
        Err(v) => {
            println!("{}: INVALID: {v}", a.plan.display());
            Ok(ExitCode::from(1))
        }
    }
}
