//! `clamber verify`: an independent check of a plan file against the model (docs/model.md, sections 5-6).

use crate::CliError;
use clamber::search::{PlanFile, PlanFileError};
use clamber::statics::EquilibriumSolver;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `clamber verify`.
#[derive(clap::Args)]
pub struct Args {
    /// Plan file (JSON).
    plan: PathBuf,
    /// The original problem file: check the plan against it rather than against the problem the plan file
    /// embeds (which anyone can edit), and warn when the two differ.
    #[arg(long)]
    problem: Option<PathBuf>,
    /// Decide equilibrium with the clarabel reference instead of the fast simplex.
    #[arg(long)]
    reference: bool,
}

/// Reads a plan file (lenient about unknown fields, as `render` needs).
pub fn read_plan(path: &Path) -> Result<PlanFile, CliError> {
    PlanFile::load(path).map_err(|e| CliError::Usage(format!("not a plan file: {e}")))
}

/// Runs `clamber verify`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let original = a.problem.as_ref().map(clamber::load_problem).transpose()?;
    let file = match PlanFile::load_strict(&a.plan) {
        Ok(f) => f,
        Err(PlanFileError::UnknownFields { fields, .. }) => {
            crate::say!(
                "{}: INVALID: fields the clamber-plan/1 format does not define: {}",
                a.plan.display(),
                fields.join(", ")
            );
            return Ok(ExitCode::from(1));
        }
        Err(e) => return Err(CliError::Usage(format!("not a plan file: {e}"))),
    };
    let solver = if a.reference { EquilibriumSolver::Reference } else { EquilibriumSolver::Fast };
    let result = match &original {
        Some(problem) => {
            if problem.spec() != file.problem {
                eprintln!(
                    "warning: the problem embedded in {} differs from {}; checking against {}",
                    a.plan.display(),
                    a.problem.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
                    a.problem.as_ref().map(|p| p.display().to_string()).unwrap_or_default()
                );
            }
            clamber::verify::verify_against(&file, problem, solver)
        }
        None => clamber::verify::verify(&file, solver),
    };
    match result {
        Ok(r) => {
            crate::say!("{}: valid ({} motions, {} waypoints checked)", a.plan.display(), r.motions, r.waypoints);
            Ok(ExitCode::SUCCESS)
        }
        Err(v) => {
            crate::say!("{}: INVALID: {v}", a.plan.display());
            Ok(ExitCode::from(1))
        }
    }
}
