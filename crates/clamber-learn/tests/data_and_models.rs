//! Training data (determinism, shards, files) and classifiers (learning, files, cross-validation).

use clamber_learn::dataset::{DataSettings, LABELS_FORMAT, LabelsHeader, Shard, generate, read_labels, write_labels};
use clamber_learn::{
    Body, BodyRange, Classifier, Encoder, FeatureMap, Features, Input, MlpParams, ModelFile, ModelParams, SvmParams,
    Wall, WallRange, cross_validate,
};
use clamber_model::Robot;
use rand::{RngExt, SeedableRng};

fn small() -> DataSettings {
    DataSettings {
        label_budget: 3000,
        block_size: 40,
        uniform_positives: 3,
        max_uniform: 3000,
        ..DataSettings::default()
    }
}

#[test]
fn generation_is_deterministic_for_any_thread_count_and_shards_concatenate_to_one_run() {
    let robot = Robot::lemur2b();
    let s = small();
    let one = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| generate(&robot, &s, 7, 150, None, &|_| {}).unwrap().0)
    };
    let (a, b) = (one(1), one(2));
    assert_eq!(a.len(), 150);
    assert_eq!(a, b, "same seed, different thread counts");
    let mut joined = Vec::new();
    for k in 0..3 {
        joined.extend(generate(&robot, &s, 7, 150, Some(Shard { index: k, count: 3 }), &|_| {}).unwrap().0);
    }
    assert_eq!(joined, a, "shards concatenate to the single run");
    assert!(a.iter().any(|r| r.label) && a.iter().any(|r| !r.label));
    // Every positive carries its witness; features are the canonical encoding of the holds.
    let enc = Encoder::new(&robot).unwrap();
    for r in &a {
        assert_eq!(r.label, r.witness.is_some());
        let f = enc.encode(&r.transition());
        assert!(f.iter().zip(&r.features).all(|(x, y)| (x - y).abs() < 1e-9));
    }
    let other = generate(&robot, &s, 8, 150, None, &|_| {}).unwrap().0;
    assert_ne!(other, a, "another seed gives other data");
}

#[test]
fn labels_files_round_trip_and_reject_bad_lines() {
    let robot = Robot::lemur2b();
    let (records, _) = generate(&robot, &small(), 3, 40, None, &|_| {}).unwrap();
    // A header as other tools write it: no settings, count or record count.
    let header = LabelsHeader {
        settings: None,
        count: None,
        records: None,
        ..LabelsHeader::for_run(&robot, &small(), 3, 40, None)
    };
    let dir = std::env::temp_dir().join(format!("clamber-learn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("l.jsonl");
    write_labels(&p, &header, &records).unwrap();
    let (h, r) = read_labels(&p).unwrap();
    assert_eq!((h, r), (header.clone(), records.clone()));
    // Concatenated shards repeat the header: accepted.
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, format!("{text}{text}")).unwrap();
    assert_eq!(read_labels(&p).unwrap().1.len(), 2 * records.len());
    for (bad, msg) in [
        ("{\"holds\": 1}\n".to_string(), "first line must be the header"),
        (format!("{}{{\"holds\": [[0,0,0]]}}\n", text.lines().next().unwrap().to_owned() + "\n"), ":2:"),
        (text.replace(LABELS_FORMAT, "other/9"), "format"),
    ] {
        std::fs::write(&p, bad).unwrap();
        let e = read_labels(&p).unwrap_err().to_string();
        assert!(e.contains(msg), "`{e}` lacks `{msg}`");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_header_that_counts_its_records_catches_a_file_cut_at_a_line_boundary() {
    let robot = Robot::lemur2b();
    let (records, _) = generate(&robot, &small(), 3, 40, None, &|_| {}).unwrap();
    let header = LabelsHeader::for_run(&robot, &small(), 3, 40, None);
    assert_eq!(header.records, Some(40));
    let dir = std::env::temp_dir().join(format!("clamber-learn-cut-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("l.jsonl");
    write_labels(&p, &header, &records).unwrap();
    assert_eq!(read_labels(&p).unwrap().1.len(), 40);
    let text = std::fs::read_to_string(&p).unwrap();
    let cut: String = text.lines().take(30).map(|l| format!("{l}\n")).collect();
    std::fs::write(&p, &cut).unwrap();
    let e = read_labels(&p).unwrap_err().to_string();
    assert!(e.contains("announces 40 records, 29 follow") && e.contains("cut short"), "{e}");
    // Records without the optional features are accepted (derived from the holds); wrong ones are not.
    let lines: Vec<&str> = text.lines().collect();
    let mut rec: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    rec.as_object_mut().unwrap().remove("features");
    let no_header_count = lines[0].replace(",\"records\":40", "");
    std::fs::write(&p, format!("{no_header_count}\n{rec}\n")).unwrap();
    // Derived from the holds as written: the normals are stored in degrees, so the angles come back within
    // rounding of the generator's radians, not always to the bit.
    let derived = &read_labels(&p).unwrap().1[0].features;
    assert_eq!(derived.len(), records[0].features.len());
    for (a, b) in derived.iter().zip(&records[0].features) {
        assert!((a - b).abs() < 1e-12, "{derived:?} against {:?}", records[0].features);
    }
    rec["features"] = serde_json::json!(vec![0.0; 9]);
    std::fs::write(&p, format!("{no_header_count}\n{rec}\n")).unwrap();
    assert!(read_labels(&p).unwrap_err().to_string().contains("features disagree"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_run_resumes_to_the_same_file() {
    use clamber_learn::dataset::{LabelsWriter, block_len, generate_blocks, shard_blocks};
    use std::sync::atomic::AtomicBool;
    let robot = Robot::lemur2b();
    let s = DataSettings { block_size: 10, ..small() };
    let count = 45;
    let blocks = shard_blocks(count, 10, None);
    let expected: u64 = blocks.clone().map(|b| block_len(count, 10, b)).sum();
    assert_eq!(expected, 45);
    let header = LabelsHeader::for_run(&robot, &s, 5, count, None);
    assert_eq!(header.records, Some(expected));
    let dir = std::env::temp_dir().join(format!("clamber-learn-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The whole run in one go.
    let whole = dir.join("whole.jsonl");
    let (all, _) = generate(&robot, &s, 5, count, None, &|_| {}).unwrap();
    write_labels(&whole, &header, &all).unwrap();
    // The same run, stopped after two blocks, with a torn line appended as by a killed writer.
    let partial = dir.join("part.jsonl.partial");
    let mut w = LabelsWriter::create(&partial, &header).unwrap();
    let never = std::sync::Arc::new(AtomicBool::new(false));
    generate_blocks(&robot, &s, 5, count, 0..2, &never, &|_| {}, &mut |_, r| w.append(r)).unwrap();
    drop(w);
    let mut torn = std::fs::read_to_string(&partial).unwrap();
    torn.push_str("{\"holds\": [[0.1, 0.2");
    std::fs::write(&partial, torn).unwrap();
    // A cancelled generation hands over nothing and says where it stopped.
    let stop = std::sync::Arc::new(AtomicBool::new(true));
    let (_, next) = generate_blocks(&robot, &s, 5, count, 2..5, &stop, &|_| {}, &mut |_, _| panic!()).unwrap();
    assert_eq!(next, 2);
    // Resume: two whole blocks kept, the torn line dropped, the rest generated.
    let (mut w, first) = LabelsWriter::resume(&partial, &header, count, 10, blocks.clone()).unwrap();
    assert_eq!((first, w.written()), (2, 20));
    generate_blocks(&robot, &s, 5, count, first..blocks.end, &never, &|_| {}, &mut |_, r| w.append(r)).unwrap();
    let done = dir.join("part.jsonl");
    w.finish(&done).unwrap();
    assert_eq!(std::fs::read_to_string(&done).unwrap(), std::fs::read_to_string(&whole).unwrap());
    // Another run's partial file is refused.
    let other = LabelsHeader { seed: 6, ..header.clone() };
    std::fs::copy(&done, &partial).unwrap();
    assert!(LabelsWriter::resume(&partial, &other, count, 10, blocks).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

/// A synthetic problem with a curved boundary: feasible when the first shared hold is within 0.6 m of the free
/// hold (about 28% of examples).
fn synthetic(n: usize, seed: u64) -> (Vec<Input>, Vec<bool>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let f = random_features(&mut rng);
            let label = f[0] * f[0] + f[1] * f[1] < 0.36;
            (input(f), label)
        })
        .unzip()
}

/// Offsets uniform in `[-1, 1]^2`, normal features uniform in `[-3, 3]`.
fn random_features(rng: &mut rand_chacha::ChaCha8Rng) -> Features {
    std::array::from_fn(|i| if i % 3 == 2 { rng.random_range(-3.0..3.0) } else { rng.random_range(-1.0..1.0) })
}

/// Features on the shipped models' wall.
fn input(features: Features) -> Input {
    Input { features, wall: Wall { incline_deg: 60.0, friction: 0.5 }, body: lemur() }
}

fn lemur() -> Body {
    Body::of(Robot::lemur2b().spec())
}

/// A synthetic problem whose boundary moves with the wall: feasible when the first shared hold is within
/// `0.3 + 0.5 friction` of the free hold, less on steeper walls (`- 0.2 sin(incline)`).
fn synthetic_walls(n: usize, seed: u64) -> (Vec<Input>, Vec<bool>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let features = random_features(&mut rng);
            let wall = Wall { incline_deg: rng.random_range(30.0..90.0), friction: rng.random_range(0.3..1.0) };
            let r = 0.3 + 0.5 * wall.friction - 0.2 * wall.incline_deg.to_radians().sin();
            let label = features[0].hypot(features[1]) < r;
            (Input { features, wall, body: lemur() }, label)
        })
        .unzip()
}

fn accuracy(m: &impl Classifier, x: &[Input], y: &[bool]) -> f64 {
    x.iter().zip(y).filter(|(f, l)| m.predict(f) == **l).count() as f64 / x.len() as f64
}

#[test]
fn both_classifiers_learn_a_curved_boundary_and_survive_a_file_round_trip() {
    let (x, y) = synthetic(3000, 1);
    let (tx, ty) = synthetic(2000, 2);
    let mlp = ModelParams::Mlp(MlpParams { epochs: 40, ..MlpParams::default() }).fit(&x, &y).unwrap();
    let svm = ModelParams::Svm(SvmParams::default()).fit(&x, &y).unwrap();
    let paper = ModelParams::Mlp(MlpParams { epochs: 40, ..MlpParams::paper() }).fit(&x, &y).unwrap();
    for (name, m) in [("mlp", &mlp), ("svm", &svm), ("paper", &paper)] {
        let acc = accuracy(m, &tx, &ty);
        assert!(acc > 0.94, "{name}: held-out accuracy {acc}");
        let file = ModelFile {
            format: clamber_learn::model::MODEL_FORMAT.into(),
            name: name.into(),
            robot: Robot::lemur2b().spec().clone(),
            incline_deg: 60.0,
            friction: 0.5,
            walls: None,
            robots: None,
            evaluation: None,
            provenance: "test".into(),
            model: m.clone(),
        };
        for ext in ["json", "ron"] {
            let p = std::env::temp_dir().join(format!("clamber-model-{}-{name}.{ext}", std::process::id()));
            file.save(&p).unwrap();
            let back = ModelFile::load(&p).unwrap();
            std::fs::remove_file(&p).ok();
            for f in tx.iter().take(50) {
                assert!((back.model.probability(f) - m.probability(f)).abs() < 1e-12, "{name}.{ext}");
            }
        }
    }
    // Probabilities are calibrated-ish: confident far from the boundary.
    let inside = input([0.05, 0.0, 0.0, 0.5, 0.5, 0.0, -0.5, 0.5, 0.0]);
    let outside = input([0.9, 0.9, 0.0, 0.5, 0.5, 0.0, -0.5, 0.5, 0.0]);
    for m in [&mlp, &svm] {
        assert!(m.probability(&inside) > 0.8 && m.probability(&outside) < 0.2);
    }
}

#[test]
fn cross_validation_reports_sane_figures_and_bad_parameters_are_errors() {
    let (x, y) = synthetic(1500, 3);
    let ev = cross_validate(&ModelParams::Mlp(MlpParams { epochs: 30, ..MlpParams::default() }), &x, &y, 3, 1).unwrap();
    assert_eq!(ev.per_fold.len(), 3);
    assert_eq!(ev.pooled.positives + ev.pooled.negatives, 1500);
    assert!(ev.pooled.auc > 0.97 && ev.pooled.eps_plus > 0.85 && ev.pooled.eps_minus > 0.85, "{:?}", ev.pooled);
    assert!(ev.eval_ns > 0.0);
    assert!(cross_validate(&ModelParams::Mlp(MlpParams::default()), &x, &y, 1, 1).is_err());
    assert!(MlpParams { hidden: vec![], ..MlpParams::default() }.check().is_err());
    assert!(MlpParams { learning_rate: -1.0, ..MlpParams::default() }.check().is_err());
    assert!(SvmParams { gamma: 0.0, ..SvmParams::default() }.check().is_err());
    assert!(SvmParams { c: f64::NAN, ..SvmParams::default() }.check().is_err());
    let _ = FeatureMap::Raw;
}

/// The single-precision SIMD inference agrees with the double-precision reference.
#[test]
fn single_precision_inference_matches_double_precision() {
    let (x, y) = synthetic(1000, 5);
    for params in [
        MlpParams { epochs: 10, ..MlpParams::default() },
        MlpParams { epochs: 10, ..MlpParams::paper() },
        MlpParams { epochs: 5, hidden: vec![13, 7, 5], ..MlpParams::default() },
    ] {
        let m = clamber_learn::Mlp::fit(&params, &x, &y).unwrap();
        for f in &x[..200] {
            let (a, b) = (m.logit(f), m.logit_f64(f));
            assert!((a - b).abs() < 1e-4 * (1.0 + b.abs()), "{a} vs {b} for {:?}", params.hidden);
        }
    }
}

/// A wall-conditioned network learns a boundary that moves with the wall, which a network of one wall cannot;
/// specialised to a wall it gives the same answers; a model file says which walls it serves.
#[test]
fn a_wall_conditioned_network_follows_the_wall_and_folds_into_a_network_of_one_wall() {
    let (x, y) = synthetic_walls(6000, 11);
    let (tx, ty) = synthetic_walls(3000, 12);
    let params = MlpParams { epochs: 40, feature_map: FeatureMap::GeometricWall, ..MlpParams::default() };
    let walled = clamber_learn::Mlp::fit(&params, &x, &y).unwrap();
    let blind =
        clamber_learn::Mlp::fit(&MlpParams { feature_map: FeatureMap::Geometric, ..params.clone() }, &x, &y).unwrap();
    let (aw, ab) = (
        accuracy(&clamber_learn::Model::Mlp(walled.clone()), &tx, &ty),
        accuracy(&clamber_learn::Model::Mlp(blind), &tx, &ty),
    );
    assert!(aw > 0.95 && aw > ab + 0.04, "wall-conditioned {aw}, wall-blind {ab}");
    // Folding the wall into the first layer changes no answer.
    for wall in [Wall { incline_deg: 35.0, friction: 0.9 }, Wall { incline_deg: 80.0, friction: 0.35 }] {
        let one = walled.specialise(&wall, &lemur());
        assert_eq!(one.pre.map, FeatureMap::Geometric);
        for f in tx.iter().take(300) {
            let q = Input { features: f.features, wall, body: lemur() };
            let (a, b) = (one.logit_f64(&q), walled.logit_f64(&q));
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
            assert!((one.logit(&q) - walled.logit(&q)).abs() < 1e-3 * (1.0 + b.abs()));
        }
    }
    // The file names the range of walls, and the range must match the model.
    let range = WallRange::covering(x.iter().map(|i| i.wall)).unwrap();
    assert!(range.incline_deg[0] >= 30.0 && range.incline_deg[1] <= 90.0 && range.friction[0] >= 0.3);
    let mut file = ModelFile {
        format: clamber_learn::model::MODEL_FORMAT.into(),
        name: "nn-wall".into(),
        robot: Robot::lemur2b().spec().clone(),
        incline_deg: range.middle().incline_deg,
        friction: range.middle().friction,
        walls: Some(range),
        robots: None,
        evaluation: None,
        provenance: "test".into(),
        model: clamber_learn::Model::Mlp(walled),
    };
    assert_eq!(file.validate(), Ok(()));
    let terrain = |incline_deg: f64, friction: f64| {
        clamber_model::Terrain::from_spec(&clamber_model::TerrainSpec { incline_deg, friction, holds: vec![] }).unwrap()
    };
    assert_eq!(file.physics_mismatch(&terrain(45.0, 0.4)), None);
    let far = file.physics_mismatch(&terrain(20.0, 0.4)).expect("outside the range");
    assert!(far.contains("outside that range"), "{far}");
    file.walls = None;
    assert!(file.validate().unwrap_err().contains("walls: missing"));
    file.walls = Some(WallRange { incline_deg: [50.0, 40.0], friction: [0.3, 1.0] });
    assert!(file.validate().unwrap_err().contains("walls.incline_deg"));
}

/// The wall sweep is the Halton sequence in bases 2 and 3, rounded: the walls below were computed
/// independently (a short Python script, ties to even).
#[test]
fn the_wall_sweep_spreads_over_the_rectangle_as_documented() {
    use clamber_learn::dataset::sweep::{DEFAULT_FRICTIONS, DEFAULT_INCLINES, wall};
    let expected = [
        (0, 60.0, 0.533),
        (1, 45.0, 0.767),
        (2, 75.0, 0.378),
        (11, 41.2, 0.404),
        (31, 30.9, 0.853),
        (47, 32.8, 0.438),
        (52, 70.3, 0.983),
        (63, 30.5, 0.577),
    ];
    for (k, inc, fr) in expected {
        let w = wall(k, DEFAULT_INCLINES, DEFAULT_FRICTIONS);
        assert_eq!((w.incline_deg, w.friction), (inc, fr), "wall {k}");
    }
}

/// A robot-conditioned network learns a boundary that moves with the robot's reach; specialised to one robot
/// it answers the same; a model file says which robots it serves and which parts they must share.
#[test]
fn a_robot_conditioned_network_follows_the_body_and_says_which_robots_it_serves() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let mut draw = |n: usize| -> (Vec<Input>, Vec<bool>) {
        (0..n)
            .map(|_| {
                let features = random_features(&mut rng);
                let l = [rng.random_range(0.16..0.24), rng.random_range(0.16..0.24)];
                let body = Body { link_lengths: l, ..lemur() };
                let label = features[0].hypot(features[1]) < 3.0 * (l[0] + l[1]) - 0.6;
                (Input { features, wall: Wall { incline_deg: 60.0, friction: 0.5 }, body }, label)
            })
            .unzip()
    };
    let (x, y) = draw(6000);
    let (tx, ty) = draw(3000);
    let params = MlpParams { epochs: 40, feature_map: FeatureMap::GeometricWallBody, ..MlpParams::default() };
    let m = clamber_learn::Mlp::fit(&params, &x, &y).unwrap();
    let blind =
        clamber_learn::Mlp::fit(&MlpParams { feature_map: FeatureMap::GeometricWall, ..params.clone() }, &x, &y)
            .unwrap();
    let (a, b) = (
        accuracy(&clamber_learn::Model::Mlp(m.clone()), &tx, &ty),
        accuracy(&clamber_learn::Model::Mlp(blind), &tx, &ty),
    );
    assert!(a > 0.93 && a > b + 0.04, "robot-conditioned {a}, robot-blind {b}");
    let body = Body { link_lengths: [0.17, 0.23], ..lemur() };
    let one = m.specialise(&Wall { incline_deg: 60.0, friction: 0.5 }, &body);
    for f in tx.iter().take(300) {
        let q = Input { body, ..*f };
        assert!((one.logit_f64(&q) - m.logit_f64(&q)).abs() < 1e-9 * (1.0 + m.logit_f64(&q).abs()));
    }
    let range = BodyRange::covering(x.iter().map(|i| i.body)).unwrap();
    let mut file = ModelFile {
        format: clamber_learn::model::MODEL_FORMAT.into(),
        name: "nn-robot".into(),
        robot: Robot::lemur2b().spec().clone(),
        incline_deg: 60.0,
        friction: 0.5,
        walls: Some(WallRange { incline_deg: [60.0, 60.0], friction: [0.5, 0.5] }),
        robots: Some(range),
        evaluation: None,
        provenance: "test".into(),
        model: clamber_learn::Model::Mlp(m),
    };
    assert_eq!(file.validate(), Ok(()));
    let mut other = Robot::lemur2b().spec().clone();
    other.name = "Long-arm".into();
    other.link_lengths = [0.18, 0.22];
    assert_eq!(file.serves(&other), Ok(()));
    assert_eq!(file.robot_mismatch(&other), None);
    other.link_lengths = [0.30, 0.22];
    assert!(file.robot_mismatch(&other).unwrap().contains("link_lengths[0] 0.3"));
    other.link_radius = 0.03;
    assert!(file.serves(&other).unwrap_err().contains("link radius"));
    file.robots = None;
    assert!(file.validate().unwrap_err().contains("robots: missing"));
}

/// The robot sweep: the points below were computed independently (a short Python script with the same
/// recurrence and rounding).
#[test]
fn the_robot_sweep_is_the_documented_recurrence() {
    use clamber_learn::dataset::robot_sweep::robot;
    let expected: [(u64, [f64; 9]); 6] = [
        (0, [60.0, 0.65, 0.15, 0.2, 0.2, 4.6, 0.3, 8.0, 8.0]),
        (1, [55.8, 0.555, 0.138, 0.18, 0.176, 3.96, 0.25, 6.58, 6.46]),
        (37, [83.6, 0.63, 0.133, 0.17, 0.174, 4.37, 0.32, 6.81, 8.56]),
        (63, [33.8, 0.957, 0.126, 0.203, 0.178, 3.97, 0.27, 8.4, 6.88]),
        (1000, [34.2, 0.72, 0.165, 0.174, 0.207, 4.96, 0.27, 6.45, 8.8]),
        (1003, [81.5, 0.435, 0.129, 0.193, 0.213, 4.84, 0.25, 8.6, 7.38]),
    ];
    for (k, v) in expected {
        let (w, r) = robot(k);
        let t = r.torque_limits.unwrap();
        let got = [
            w.incline_deg,
            w.friction,
            r.chassis_radius,
            r.link_lengths[0],
            r.link_lengths[1],
            r.chassis_mass,
            r.link_mass,
            t[0],
            t[1],
        ];
        assert_eq!(got, v, "robot {k}");
        assert_eq!(r.name, format!("sweep robot {k}"));
        Robot::from_spec(r).unwrap();
    }
}
