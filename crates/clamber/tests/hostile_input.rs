//! Hostile input for every reader: the inputs that once crashed clamber (`fuzz/regressions/`) and a seeded
//! mutation fuzzer over the shipped fixtures. Every reader must answer with an error or a value, never a
//! panic; whatever loads must then be usable (a model evaluates to a probability, a plan verifies or not).

use clamber::learn::ModelFile;
use clamber::learn::dataset::read_labels;
use clamber::search::PlanFile;
use clamber::statics::EquilibriumSolver;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clamber-hostile-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every reader on a file: errors are fine, panics are not; loaded models are evaluated.
fn read_everything(path: &Path) {
    let _ = clamber::load_problem(path);
    let _ = clamber::model::Robot::load(path);
    let _ = clamber::model::Terrain::load(path);
    if let Ok(m) = ModelFile::load(path) {
        let p = m.model_probability_check();
        assert!(p.is_finite() && (0.0..=1.0).contains(&p), "a model that loads gives probabilities, got {p}");
    }
    if let Ok(f) = PlanFile::load(path) {
        let _ = clamber::verify::verify(&f, EquilibriumSolver::Fast);
    }
    let _ = PlanFile::load_strict(path);
    let _ = read_labels(path);
}

trait ProbabilityCheck {
    fn model_probability_check(&self) -> f64;
}

impl ProbabilityCheck for ModelFile {
    fn model_probability_check(&self) -> f64 {
        use clamber::learn::Classifier;
        let features = [0.1, -0.2, 1.0, 0.3, 0.4, -2.0, -0.3, 0.2, 0.5];
        let wall = clamber::learn::Wall { incline_deg: self.incline_deg, friction: self.friction };
        let body = clamber::learn::Body::of(&self.robot);
        self.model.probability(&clamber::learn::Input { features, wall, body })
    }
}

#[test]
fn inputs_that_once_crashed_are_refused_with_an_error() {
    let dir = root().join("fuzz/regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        read_everything(&path);
        if name.starts_with("problem-bom") {
            let e = clamber::load_problem(&path).unwrap_err().to_string();
            assert!(e.contains("byte-order mark (BOM)"), "{name}: the mark is named: {e}");
        } else if name.starts_with("problem-") {
            let e = clamber::load_problem(&path).unwrap_err().to_string();
            assert!(e.contains("field"), "{name}: {e}");
        } else if name.starts_with("plan-") {
            // Plans whose records no run could write: strict reading takes them, the record check refuses them
            // naming the field.
            let f = PlanFile::load_strict(&path).unwrap();
            let e = clamber::verify::check_record(&f).unwrap_err().to_string();
            assert!(e.contains("planner.settings") || e.contains("stats.time_s"), "{name}: {e}");
        } else if name.starts_with("model-") {
            let e = ModelFile::load(&path).unwrap_err().to_string();
            assert!(e.contains(&name), "{name}: the error names the file: {e}");
        }
        n += 1;
    }
    assert!(n >= 16, "the regression corpus is in fuzz/regressions ({n} files)");
}

#[test]
fn special_files_are_refused_by_every_reader() {
    for p in ["/dev/zero", "/dev/null", "/"] {
        let p = Path::new(p);
        assert!(clamber::load_problem(p).is_err());
        assert!(ModelFile::load(p).is_err());
        assert!(PlanFile::load(p).is_err());
        assert!(read_labels(p).is_err());
    }
}

fn mutate(rng: &mut ChaCha8Rng, text: &str) -> String {
    const TOKENS: [&str; 14] =
        ["NaN", "inf", "1e308", "-1", "0", "null", "[]", "{}", "\"\"", "[[[[[[[[", "}", ",", "-0", "4294967296"];
    let mut t: Vec<char> = text.chars().collect();
    for _ in 0..rng.random_range(1..5) {
        let i = rng.random_range(0..t.len().max(1));
        match rng.random_range(0..4) {
            // Replace the number at or after i.
            0 => {
                if let Some(s) = (i..t.len()).find(|&k| t[k].is_ascii_digit()) {
                    let e = (s..t.len())
                        .find(|&k| !(t[k].is_ascii_digit() || t[k] == '.' || t[k] == 'e'))
                        .unwrap_or(t.len());
                    let tok: Vec<char> = TOKENS[rng.random_range(0..TOKENS.len())].chars().collect();
                    t.splice(s..e, tok);
                }
            }
            1 => {
                let e = (i + rng.random_range(1..50)).min(t.len());
                t.drain(i.min(t.len())..e);
            }
            2 => {
                let tok: Vec<char> = TOKENS[rng.random_range(0..TOKENS.len())].chars().collect();
                let at = i.min(t.len());
                t.splice(at..at, tok);
            }
            _ => t.truncate(i),
        }
    }
    t.into_iter().collect()
}

#[test]
fn mutated_fixtures_never_panic_a_reader() {
    let dir = scratch("mut");
    let problem = clamber::load_problem(root().join("fixtures/problems/paper-2.ron")).unwrap();
    let problem_json = serde_json::to_string(&problem.spec()).unwrap();
    let robot = std::fs::read_to_string(root().join("fixtures/robots/lemur2b.ron")).unwrap();
    let paper = std::fs::read_to_string(root().join("fixtures/problems/paper-1.ron")).unwrap();
    // A small model (the shipped nn, first hidden layer cut to keep mutation cheap, but valid).
    let model = std::fs::read_to_string(root().join("fixtures/models/nn.json")).unwrap();
    // A real plan of paper-1, to tamper with.
    let p1 = clamber::load_problem(root().join("fixtures/problems/paper-1.ron")).unwrap();
    let file = ModelFile::load(root().join("fixtures/models/nn.json")).unwrap();
    let c = clamber::search::TransitionClassifier::from_file(&file, &p1.robot, &p1.terrain).unwrap();
    let planner = clamber::search::Planner::Fuzzy(&c, clamber::search::Posterior::Binary);
    let settings = clamber::search::MspSettings::default();
    let r = clamber::search::plan(&p1, planner, &settings, 1).unwrap();
    let info = clamber::search::PlannerInfo::new(&planner, 1, &settings);
    let plan = PlanFile::new(p1.spec(), info, &r).to_json(false);
    let seeds: [(&str, &str); 5] =
        [("p.json", &problem_json), ("r.ron", &robot), ("q.ron", &paper), ("m.json", &model), ("plan.json", &plan)];
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let mut runs = 0;
    for round in 0..400 {
        for (name, text) in seeds {
            // Models are large: mutate fewer of them.
            if (name == "m.json" || name == "plan.json") && round % 8 != 0 {
                continue;
            }
            let path = dir.join(name);
            std::fs::write(&path, mutate(&mut rng, text)).unwrap();
            read_everything(&path);
            runs += 1;
        }
    }
    assert!(runs > 1000);
    std::fs::remove_dir_all(&dir).ok();
}
