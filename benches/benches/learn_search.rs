//! Benchmarks of layers 4-5: the encoding, the shipped classifiers' single-query inference, and a whole
//! Fuzzy-MSP plan. Run: `cargo bench -p clamber-benches --bench learn_search` (or `just bench`).

use clamber_learn::{Body, Classifier, Encoder, Input, ModelFile, Transition, Wall};
use clamber_model::Robot;
use clamber_search::{MspSettings, Planner, Posterior, TransitionClassifier, plan};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn fixtures(rel: &str) -> String {
    format!("{}/../fixtures/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn learn(c: &mut Criterion) {
    let robot = Robot::lemur2b();
    let enc = Encoder::new(&robot).unwrap();
    let t = Transition { holds: [[0.0, 0.0, 1.6], [0.3, 0.2, 1.2], [0.1, -0.4, 1.9], [-0.3, -0.2, 1.5]], free_limb: 2 };
    c.bench_function("learn/encode", |b| b.iter(|| enc.encode(black_box(&t))));
    let wall = Wall { incline_deg: 60.0, friction: 0.5 };
    let body = Body::of(robot.spec());
    let f = Input { features: enc.encode(&t), wall, body };
    for name in ["nn", "nn-large", "svm", "nn-wall", "nn-robot"] {
        let m = ModelFile::load(Path::new(&fixtures(&format!("models/{name}.json")))).unwrap();
        // As a planner queries it: specialised to the problem's wall (a no-op for models of one wall).
        let model = m.model.specialise(&wall, &body);
        model.probability(&f);
        c.bench_function(&format!("learn/{name}/probability"), |b| b.iter(|| model.probability(black_box(&f))));
    }
}

fn search(c: &mut Criterion) {
    let file = ModelFile::load(Path::new(&fixtures("models/nn.json"))).unwrap();
    let mut g = c.benchmark_group("search");
    g.sample_size(10);
    for p in ["paper-3", "paper-4"] {
        let problem = clamber::load_problem(fixtures(&format!("problems/{p}.ron"))).unwrap();
        let cls = TransitionClassifier::from_file(&file, &problem.robot, &problem.terrain).unwrap();
        g.bench_function(format!("fuzzy-msp/nn/{p}/seed-1"), |b| {
            b.iter(|| {
                plan(black_box(&problem), Planner::Fuzzy(&cls, Posterior::Binary), &MspSettings::default(), 1).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, learn, search);
criterion_main!(benches);
