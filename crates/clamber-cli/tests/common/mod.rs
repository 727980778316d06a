//! What the command-line tests share: the binary run from the repository's root, and scratch directories.
#![allow(dead_code)]

use std::process::Command;

/// The binary run from the repository's root with `args`: exit code, standard output, standard error.
pub fn clamber(args: &[&str]) -> (i32, String, String) {
    clamber_with(args, &[])
}

/// The binary run from the repository's root with `args` and extra environment variables: exit code,
/// standard output, standard error.
pub fn clamber_with(args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// The binary started from the repository's root with `args` and the given standard output and error.
pub fn spawn(args: &[&str], stdout: std::process::Stdio, stderr: std::process::Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .expect("runs")
}

/// The demo problem with robot and terrain inline, as a plan of it embeds it (made in `dir`).
pub fn demo_problem(dir: &std::path::Path) -> serde_json::Value {
    let plan = dir.join("demo-plan.json");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--out", plan.to_str().unwrap(), "--force"]);
    assert_eq!(code, 0, "{err}");
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    file["problem"].clone()
}

/// A scratch directory of this test process.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("clamber-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
