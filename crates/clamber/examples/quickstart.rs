//! The README's library program: plan a shipped problem the way `clamber plan` does, verify the plan with
//! every check `clamber verify` makes, and save it. `cargo run --release --example quickstart -p clamber`.

/// Plans, verifies and saves paper-1 (public, so that `tests/readme.rs` can run it).
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let problem = clamber::shipped::problem("paper-1")?;
    let planned = clamber::plan_default(&problem)?;
    assert!(planned.found(), "{:?}", planned.result.status);
    let report = clamber::verify::verify_plan(&planned.file)?;
    println!("{} motions, {} waypoints verified", report.motions, report.waypoints);
    planned.save("plan.json")?;
    Ok(())
}
