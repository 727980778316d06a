//! Model files: any bytes give a validated model, whose probabilities are finite, or an error.
#![no_main]
use clamber::learn::Classifier;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(m) = clamber::learn::ModelFile::from_json(text, "fuzz") {
        let p = m.model.probability(&[0.1, -0.2, 1.0, 0.3, 0.4, -2.0, -0.3, 0.2, 0.5]);
        assert!((0.0..=1.0).contains(&p));
    }
});
