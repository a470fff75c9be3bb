//! Shared helpers of the data-driven tests: subsets of ../shared/data/merl-fits/materials.jsonl.
#![allow(dead_code)]

use std::path::PathBuf;

pub fn shared(rel: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(rel);
    assert!(p.exists(), "missing shared data {} (the tests read ../shared/data beside the repository)", p.display());
    p
}

/// The lines of materials.jsonl picked by `pick(line_index)`, written to a file in `dir`.
pub fn subset(dir: &std::path::Path, name: &str, pick: impl Fn(usize) -> bool) -> PathBuf {
    let text = std::fs::read_to_string(shared("merl-fits/materials.jsonl")).expect("materials.jsonl");
    let lines: Vec<&str> =
        text.lines().filter(|l| !l.trim().is_empty()).enumerate().filter(|(i, _)| pick(*i)).map(|(_, l)| l).collect();
    let p = dir.join(name);
    std::fs::write(&p, lines.join("\n") + "\n").expect("write subset");
    p
}

/// traits.csv restricted to the given materials.
pub fn labels_for(dir: &std::path::Path, names: &[String]) -> PathBuf {
    let text = std::fs::read_to_string(shared("merl-fits/traits.csv")).expect("traits.csv");
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 || names.iter().any(|n| l.split(',').next() == Some(n.as_str())) {
            out.push(l);
        }
    }
    let p = dir.join("labels.csv");
    std::fs::write(&p, out.join("\n") + "\n").expect("write labels");
    p
}
