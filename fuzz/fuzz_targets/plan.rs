//! Plan files: any bytes give a plan (which then verifies or not) or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::path::Path::new("fuzz.json");
    if let Ok(file) = clamber::model::io::parse_str::<clamber::search::PlanFile>(text, clamber::model::io::Format::Json, path) {
        let _ = clamber::verify::verify(&file, clamber::statics::EquilibriumSolver::Fast);
    }
});
