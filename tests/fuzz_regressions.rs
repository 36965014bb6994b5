//! Replays the fuzz targets' seed corpus (`fuzz/seeds/`) and every saved crash
//! (`fuzz/regressions/`) through the same checks the fuzz targets run
//! ([`sonarmap_fuzzing`]), so a crash found once stays fixed with a plain `cargo test`:
//! no cargo-fuzz, no nightly flags. To keep a new crash, copy its artifact into
//! `fuzz/regressions/<target>/` (see `fuzz/README.md`).
#![cfg(not(target_arch = "wasm32"))]

use std::fs;
use std::path::Path;

use sonarmap_fuzzing::{check, TARGETS};

/// Every file under `fuzz/<folder>/<target>/`, with its target.
fn inputs(folder: &str) -> Vec<(&'static str, std::path::PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(folder);
    let mut all = Vec::new();
    for target in TARGETS {
        let Ok(dir) = fs::read_dir(root.join(target)) else { continue };
        let mut files: Vec<_> = dir.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
        files.sort();
        all.extend(files.into_iter().map(|p| (target, p)));
    }
    all
}

fn replay(folder: &str) -> usize {
    let all = inputs(folder);
    let mut failures = Vec::new();
    for (target, path) in &all {
        let data = fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        match check(target, &data) {
            Some(Ok(())) => {}
            Some(Err(v)) => failures.push(format!("{}: {v}", path.display())),
            None => failures.push(format!("{}: no such target", path.display())),
        }
    }
    assert!(failures.is_empty(), "{} of {} inputs fail:\n{}", failures.len(), all.len(), failures.join("\n"));
    all.len()
}

#[test]
fn every_seed_passes_its_check() {
    let n = replay("seeds");
    assert!(n >= TARGETS.len(), "only {n} seeds found");
}

#[test]
fn every_saved_crash_stays_fixed() {
    replay("regressions");
}
