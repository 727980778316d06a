//! Labels files: any bytes give labels or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("clamber-fuzz-labels-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("l.jsonl");
    if std::fs::write(&path, data).is_ok() {
        let _ = clamber::learn::dataset::read_labels(&path);
    }
});
