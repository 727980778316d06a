//! Times planning through the Rust API the way the Python package plans (`clamber.plan(problem)`): for each
//! shipped problem named, `runs` plans of the loaded problem (the classifier chosen and the job built each
//! time, as every Python call does), and prints the median seconds per plan as JSON. `python/bench/overhead.py`
//! runs this beside the same plans from Python to measure what the bindings cost.
//!
//! `cargo run --release -p clamber --example plan_timing -- RUNS paper-1 paper-2 ...`; with `THREAD=1` in the
//! environment each plan runs on a thread made for it, which is what showed that a cold thread costs 5-10%
//! (the Python package keeps its worker threads).

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().ok_or("usage: plan_timing RUNS PROBLEM...")?.parse()?;
    let mut medians = Vec::new();
    for name in args {
        let problem = clamber::shipped::problem(&name)?;
        let mut times = Vec::with_capacity(runs);
        for _ in 0..runs {
            let t0 = Instant::now();
            let job = clamber::PlanJob::new(&problem, &clamber::PlanOptions::default())?;
            let planned = if std::env::var_os("THREAD").is_some() {
                std::thread::scope(|s| {
                    s.spawn(|| job.run(&problem, &clamber::prm::Termination::never(), None)).join().unwrap()
                })?
            } else {
                job.run(&problem, &clamber::prm::Termination::never(), None)?
            };
            times.push(t0.elapsed().as_secs_f64());
            assert!(planned.found(), "{name}: {:?}", planned.result.status);
        }
        medians.push(format!("\"{name}\": {}", clamber::render::chart::median(&mut times)));
    }
    println!("{{{}}}", medians.join(", "));
    Ok(())
}
