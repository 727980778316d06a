//! `clamber bench --scaling --sparse`: the default planner on ladder-free walls ([`clamber_bench::Sparse`]).

use crate::CliError;
use clamber::search::{MspSettings, TransitionClassifier};
use std::path::Path;
use std::process::ExitCode;

/// Runs the sparse suite: `cells` of (density, height), `seeds` walls each, the first of `planners` with the
/// first of `classifiers`, written to `out_dir`.
pub fn sparse(
    cells: Vec<(f64, f64)>,
    seeds: u64,
    planners: &[String],
    classifiers: &[String],
    settings: MspSettings,
    out_dir: &Path,
) -> Result<ExitCode, CliError> {
    if let Some((d, h)) = cells.iter().find(|(d, h)| !(*d > 0.0 && *d <= 400.0 && *h > 0.0 && *h <= 200.0)) {
        return Err(CliError::Usage(format!(
            "--densities must be in (0, 400] holds per m^2 and --heights in (0, 200] m, got {d} and {h}"
        )));
    }
    let robot = clamber::model::Robot::load(clamber_bench::fixture("robots/lemur2b.ron"))?;
    let wall = clamber_bench::sparse_wall(&robot, cells[0].0, cells[0].1, 1)
        .ok_or_else(|| CliError::Usage("the sparse suite's wall generator found no wall".into()))?;
    let classifiers: Vec<TransitionClassifier> = classifiers
        .iter()
        .take(1)
        .map(|c| {
            TransitionClassifier::from_file(&crate::load_classifier(c)?, &robot, &wall.terrain)
                .map_err(|e| CliError::Usage(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let mut contenders = clamber_bench::contenders(&planners[..1], &classifiers)
        .map_err(|e| CliError::Usage(format!("--planners: {e}")))?;
    std::fs::create_dir_all(out_dir).map_err(|e| CliError::Usage(format!("{}: {e}", out_dir.display())))?;
    let suite = clamber_bench::Sparse { cells, seeds, contender: contenders.remove(0), settings };
    let bar = crate::progress::bar(suite.cells.len() as u64 * seeds, "sparse walls");
    let report = suite.run(&robot, &|_| bar.inc(1)).map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();
    report.write_to(out_dir).map_err(|e| CliError::Usage(e.to_string()))?;
    print!("{}", report.tables());
    crate::say!("\nwritten: {}/sparse.json, sparse.md", out_dir.display());
    Ok(ExitCode::SUCCESS)
}
