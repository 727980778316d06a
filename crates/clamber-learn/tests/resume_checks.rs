//! A resumed labelling run keeps only blocks that match the digests written with them: a partial file with a
//! block repeated, a label flipped, lines reordered or its digests file missing is refused, never finished
//! into a labels file that `eval` and `train` would then accept.

use clamber_learn::dataset::{DataSettings, LabelsHeader, LabelsWriter, digests_path, generate};
use clamber_model::Robot;
use std::path::{Path, PathBuf};

const COUNT: u64 = 40;
const BLOCK: u64 = 10;

fn setup(name: &str) -> (PathBuf, LabelsHeader, Vec<String>) {
    let dir = std::env::temp_dir().join(format!("clamber-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let robot = Robot::lemur2b();
    let s = DataSettings { label_budget: 300, block_size: BLOCK as usize, ..DataSettings::default() };
    let records = generate(&robot, &s, 4, COUNT, None, &|_| {}).unwrap().0;
    let header = LabelsHeader::for_run(&robot, &s, 4, COUNT, None);
    // An interrupted run: three of the four blocks written.
    let partial = dir.join("labels.jsonl.partial");
    let mut w = LabelsWriter::create(&partial, &header).unwrap();
    for block in records.chunks(BLOCK as usize).take(3) {
        w.append(block).unwrap();
    }
    drop(w);
    let text = std::fs::read_to_string(&partial).unwrap();
    (partial, header, text.lines().map(String::from).collect())
}

/// Removes the scratch directory of [`setup`].
fn cleanup(partial: &Path) {
    std::fs::remove_dir_all(partial.parent().unwrap()).ok();
}

fn write_lines(path: &Path, lines: &[String]) {
    std::fs::write(path, lines.iter().map(|l| format!("{l}\n")).collect::<String>()).unwrap();
}

fn resume(path: &Path, header: &LabelsHeader) -> Result<u64, String> {
    LabelsWriter::resume(path, header, COUNT, BLOCK, 0..COUNT / BLOCK).map(|(_, next)| next).map_err(|e| e.to_string())
}

#[test]
fn an_untouched_partial_file_resumes_after_its_last_whole_block() {
    let (partial, header, lines) = setup("whole");
    assert_eq!(resume(&partial, &header), Ok(3));
    // A torn last line and a block cut short are dropped, as an interrupted write leaves them.
    let mut cut = lines[..1 + 25].to_vec();
    cut.push("{\"holds\":[[0.1".into());
    write_lines(&partial, &cut);
    assert_eq!(resume(&partial, &header), Ok(2));
    cleanup(&partial);
}

#[test]
fn a_repeated_block_is_refused() {
    let (partial, header, lines) = setup("repeat");
    // Block 1 replaced by a copy of block 0.
    let mut l = lines.clone();
    for k in 0..BLOCK as usize {
        l[1 + BLOCK as usize + k] = lines[1 + k].clone();
    }
    write_lines(&partial, &l);
    let e = resume(&partial, &header).unwrap_err();
    assert!(e.contains("block 1 (lines 12-21) does not match the digest"), "{e}");
    cleanup(&partial);
}

#[test]
fn a_flipped_label_or_reordered_lines_are_refused() {
    let (partial, header, lines) = setup("flip");
    let mut l = lines.clone();
    let line = &l[5];
    l[5] = if line.contains("\"label\":true") {
        line.replace("\"label\":true", "\"label\":false")
    } else {
        line.replace("\"label\":false", "\"label\":true")
    };
    assert_ne!(l[5], lines[5], "the record has a label field");
    write_lines(&partial, &l);
    let e = resume(&partial, &header).unwrap_err();
    assert!(e.contains("block 0"), "{e}");
    let mut l = lines.clone();
    l.swap(12, 13);
    write_lines(&partial, &l);
    assert!(resume(&partial, &header).unwrap_err().contains("block 1"));
    cleanup(&partial);
}

#[test]
fn a_partial_file_without_its_digests_is_refused() {
    let (partial, header, _) = setup("nodigests");
    std::fs::remove_file(digests_path(&partial)).unwrap();
    let e = resume(&partial, &header).unwrap_err();
    assert!(e.contains("digests cannot be read") && e.contains("to label the run from the start"), "{e}");
    cleanup(&partial);
}
