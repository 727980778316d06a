//! The README's library program is `examples/quickstart.rs`, word for word, and so is the crate
//! documentation's: this test reads both out of their files, fails if either differs from the example, and
//! runs the example itself (compiled in here as a module).

#[path = "../examples/quickstart.rs"]
#[allow(dead_code)]
mod quickstart;

/// The example's `main`, from its file: the lines from `fn main` to its closing brace.
fn example_main() -> String {
    let text = include_str!("../examples/quickstart.rs");
    let start = text.find("pub fn main()").expect("the example has a main");
    let end = text[start..].find("\n}\n").expect("main ends") + start + 2;
    text[start..end].to_string()
}

#[test]
fn the_readme_and_the_crate_docs_show_the_tested_example() {
    let main = example_main();
    let body_lines = main.lines().count() - 2;
    assert!(body_lines <= 8, "the library program has {body_lines} lines of body");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    if let Ok(readme) = std::fs::read_to_string(format!("{root}/README.md")) {
        assert!(readme.contains(&main), "README.md's library program differs from examples/quickstart.rs");
    }
    let docs: String = include_str!("../src/lib.rs")
        .lines()
        .filter_map(|l| l.strip_prefix("//! ").or_else(|| l.strip_prefix("//!")))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(docs.contains(&main), "the crate documentation's example differs from examples/quickstart.rs");
}

#[test]
fn the_readme_example_plans_verifies_and_saves() {
    let dir = std::env::temp_dir().join(format!("clamber-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let t0 = std::time::Instant::now();
    quickstart::main().unwrap();
    let file = clamber::search::PlanFile::load(dir.join("plan.json")).unwrap();
    assert_eq!(file.planner.name, "route-msp");
    assert_eq!(file.planner.classifier.as_deref(), Some("nn"));
    assert!(file.motions.len() >= 10, "paper-1 is a 10-step problem, got {}", file.motions.len());
    eprintln!("README example: {} motions in {:.3} s", file.motions.len(), t0.elapsed().as_secs_f64());
    std::fs::remove_dir_all(&dir).ok();
}
