//! Problem, robot and terrain readers (RON and JSON): any bytes give a problem or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let base = std::path::Path::new(".");
    for format in [clamber::model::io::Format::Ron, clamber::model::io::Format::Json] {
        if let Ok(spec) = clamber::model::io::parse_str::<clamber::model::ProblemSpec>(text, format, base) {
            if let Ok(p) = clamber::model::Problem::from_spec(&spec, base, "fuzz") {
                // A problem that loads can be checked at its start.
                let statics = clamber::statics::Statics::new(p.robot.clone(), p.terrain.clone());
                if let Some(q) = p.start_config {
                    let _ = statics.check(&q, p.start_stance);
                }
            }
        }
    }
});
