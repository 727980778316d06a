//! `clamber check`: a test-by-test feasibility report for one configuration.

use crate::CliError;
use clamber::model::{Config, LimbSet, Problem, Stance};
use clamber::statics::equilibrium::{EquilibriumLp, reference};
use clamber::statics::{EquilibriumSolver, Statics};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `clamber check`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Problem file (.ron or .json; a plan file stands for the problem it records), or the name of a shipped
    /// problem.
    problem: PathBuf,
    /// Configuration to check, 11 comma-separated numbers (default: the problem's start configuration).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    config: Option<Vec<f64>>,
    /// Stance, 4 comma-separated hold ids or `-` for a free limb (default: the problem's start stance).
    #[arg(long)]
    stance: Option<String>,
    /// Limbs that carry load, comma-separated (default: every limb on a hold).
    #[arg(long, value_delimiter = ',')]
    support: Option<Vec<usize>>,
    /// Print one JSON object (the verdict, the failed test, centre of mass, strip) instead of the report.
    #[arg(long)]
    json: bool,
}

fn parse_stance(s: &str, problem: &Problem) -> Result<Stance, CliError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(CliError::Usage(format!(
            "--stance `{s}`: needs 4 entries (a hold id or - per limb, e.g. 0,1,2,- ), got {}",
            parts.len()
        )));
    }
    let mut holds = [None; 4];
    for (i, p) in parts.iter().enumerate() {
        if *p != "-" {
            let id: u32 =
                p.parse().map_err(|_| CliError::Usage(format!("--stance entry {i}: `{p}` is not a hold id or -")))?;
            holds[i] = Some(id);
        }
    }
    let stance = Stance::new(holds);
    stance.validate(&problem.terrain, "--stance", "stance")?;
    Ok(stance)
}

/// Runs `clamber check`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    // Load without the start-feasibility check: reporting on an infeasible start is this command's job.
    let problem = match clamber::shipped::named(&args.problem) {
        Some(name) => clamber::shipped::problem(name)?,
        None => Problem::load(&args.problem)?,
    };
    let stance = match &args.stance {
        Some(s) => parse_stance(s, &problem)?,
        None => problem.start_stance,
    };
    let q = match &args.config {
        Some(v) => Config::from_slice(v, "--config", "config")?,
        None => problem
            .start_config
            .ok_or_else(|| CliError::Usage(format!("{} has no start.config; pass --config", args.problem.display())))?,
    };
    let support = match &args.support {
        Some(limbs) => {
            if let Some(l) = limbs.iter().find(|&&l| l >= 4) {
                return Err(CliError::Usage(format!("--support: limb {l} does not exist (limbs are 0..3)")));
            }
            LimbSet::from_fn(|i| limbs.contains(&i))
        }
        None => stance.limbs(),
    };
    let robot = &problem.robot;
    let statics = Statics::new(robot.clone(), problem.terrain.clone());
    let checker = statics.checker(stance, support)?;
    let pose = robot.forward(&q);
    let com = robot.center_of_mass(&pose);
    let strip = checker.strip();
    if args.json {
        let verdict = checker.check(&q);
        let reference = checker.clone().with_solver(EquilibriumSolver::Reference).check(&q);
        let bound = |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
        let out = serde_json::json!({
            "problem": problem.name,
            "stance": stance.to_string(),
            "support": support.iter().collect::<Vec<_>>(),
            "feasible": verdict.is_ok(),
            "failed_test": verdict.as_ref().err().map(|f| f.test().to_string()),
            "reason": verdict.as_ref().err().map(|f| f.to_string()),
            "reference_feasible": reference.is_ok(),
            "center_of_mass": [com.x, com.y],
            "strip": [bound(strip.lo), bound(strip.hi)],
        });
        crate::say!("{out}");
        return Ok(if verdict.is_ok() { ExitCode::SUCCESS } else { ExitCode::from(1) });
    }
    crate::say!(
        "problem  {} ({} holds, incline {:.1} deg, friction {})",
        problem.name,
        problem.terrain.holds().len(),
        problem.terrain.incline().to_degrees(),
        problem.terrain.friction()
    );
    crate::say!(
        "robot    {} ({:.2} kg, torque limits {})",
        robot.name(),
        robot.total_mass(),
        match robot.torque_limits() {
            Some([hip, elbow]) => format!("hip {hip} N m, elbow {elbow} N m"),
            None => "none".into(),
        }
    );
    let limbs: Vec<String> = support.iter().map(|l| l.to_string()).collect();
    crate::say!("stance   {stance}, support limbs {}", limbs.join(", "));
    crate::say!("centre of mass ({:.4}, {:.4}) m; support strip [{:.4}, {:.4}] m", com.x, com.y, strip.lo, strip.hi);
    let t0 = Instant::now();
    let verdict = checker.check(&q);
    let fast_time = t0.elapsed();
    // An independent second opinion on the equilibrium LP from the clarabel reference.
    let lp = EquilibriumLp::new(checker.geometry(), &pose, com);
    let reference = reference::feasible(&lp);
    let ref_checker = checker.clone().with_solver(EquilibriumSolver::Reference);
    let ref_verdict = ref_checker.check(&q);
    match &verdict {
        Ok(()) => crate::say!("verdict  FEASIBLE (checked in {:.2} us)", fast_time.as_secs_f64() * 1e6),
        Err(f) => crate::say!("verdict  INFEASIBLE: {f} (failed test: {})", f.test()),
    }
    crate::say!(
        "reference (clarabel): equilibrium LP {}, full check {}",
        match reference {
            Ok(true) => "feasible".to_string(),
            Ok(false) => "infeasible".to_string(),
            Err(e) => format!("undecided ({e})"),
        },
        if ref_verdict.is_ok() { "feasible" } else { "infeasible" }
    );
    Ok(if verdict.is_ok() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
