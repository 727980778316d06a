//! What each classifier says about the transitions a plan went through: for every transition of every plan
//! file given (the 4-hold stance and the limb the 3-hold side frees), each classifier's probability that it is
//! feasible, and how many of them each would have predicted infeasible. A plan's transitions were all sampled
//! feasible, so a probability under 0.5 there is a false negative, which sends a search round it.
//!
//! ```text
//! cargo run --release -p clamber --example transition_probabilities -- \
//!     fixtures/problems/paper-1.ron PLAN.json... [--classifiers nn,nn-large,nn-wall] [--each]
//! ```

use clamber::model::Problem;
use clamber::search::PlanFile;
use clamber::search::predictor::TransitionClassifier;
use clamber::search::transition::TransitionKey;

/// Reads the problem, the classifiers and the plans, and prints one line per plan (and, with `--each`, one per
/// transition).
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let each = take_flag(&mut args, "--each");
    let names = match args.iter().position(|a| a == "--classifiers") {
        Some(i) if i + 1 < args.len() => {
            let list = args.remove(i + 1);
            args.remove(i);
            list.split(',').map(str::to_owned).collect()
        }
        _ => vec!["nn".to_owned(), "nn-large".to_owned(), "nn-wall".to_owned()],
    };
    let [problem_path, plans @ ..] = args.as_slice() else {
        return Err("usage: transition_probabilities PROBLEM PLAN... [--classifiers A,B] [--each]".into());
    };
    let problem = Problem::load(problem_path)?;
    let classifiers: Vec<TransitionClassifier> = names
        .iter()
        .map(|n| clamber::classifier::named(n, &problem).map(|c| c.classifier))
        .collect::<Result<_, _>>()?;
    for path in plans {
        let plan = PlanFile::load(path)?;
        let mut below = vec![0usize; classifiers.len()];
        let mut count = 0;
        for pair in plan.motions.windows(2) {
            let (a, b) = (pair[0].stance, pair[1].stance);
            let (four, three) = if a.num_holds() == 4 { (a, b) } else { (b, a) };
            let (true, Some(free_limb)) = (four.num_holds() == 4, three.free_limb()) else { continue };
            let key = TransitionKey { stance: four, free_limb };
            let p: Vec<f64> = classifiers.iter().map(|c| c.probability_at(&problem.terrain, &key)).collect();
            count += 1;
            for (b, p) in below.iter_mut().zip(&p) {
                *b += usize::from(*p < 0.5);
            }
            if each {
                let holds: Vec<String> = (0..4).map(|l| four.hold(l).map_or("-".into(), |h| h.0.to_string())).collect();
                let cells: Vec<String> = names.iter().zip(&p).map(|(n, p)| format!("{n} {p:.3}")).collect();
                println!("  stance [{}], free limb {free_limb}: {}", holds.join(", "), cells.join(", "));
            }
        }
        let cells: Vec<String> = names.iter().zip(&below).map(|(n, b)| format!("{n} {b}")).collect();
        println!("{path}: {count} transitions; predicted infeasible (p < 0.5): {}", cells.join(", "));
    }
    Ok(())
}

/// Removes `flag` from `args`; whether it was there.
fn take_flag(args: &mut Vec<String>, flag: &str) -> bool {
    let before = args.len();
    args.retain(|a| a != flag);
    args.len() != before
}
