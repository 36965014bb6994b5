//! The bridge on a real rig's sweeps: how many clusters the wall in front of the rig becomes
//! per sweep, with and without it. The sweeps are not ours to ship (see
//! `../shared/data/real/README.md`): the test reads them from `../shared` and skips, saying so,
//! where they are absent. Run with `--nocapture` for the table.
//!
//! The wall in front, per sweep: the servo looks from 120° to 31°, 90° ahead. Its plateau range
//! P is the most common range (2 cm bins) among the readings at 75–105°; a sweep has a wall in
//! front when at least 10 of those 31 readings lie within max(3 cm, 4 %) of P, and the wall's
//! readings are then every reading at 60–120° that does. Its clusters are the distinct clusters
//! holding one of them; its weighty clusters, those of them with 3 or more particles.

use std::collections::BTreeSet;
use std::path::PathBuf;

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::{Method, Params, ThresholdRule};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::log::Log;

fn data() -> Option<Vec<u8>> {
    let dir = std::env::var_os("SONARMAP_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    std::fs::read(dir.join("data/real/door-detection-sweeps.csv")).ok()
}

/// Per sweep with a wall in front: (its clusters, its weighty clusters).
fn wall_clusters(log: &Log, params: Params) -> Vec<(usize, usize)> {
    let a = Analysis::new(log, Scope::PerSweep, params).expect("clusters");
    let mut out = Vec::new();
    for g in a.groups() {
        let seen: Vec<(f64, f64)> = g
            .particles
            .iter()
            .map(|p| {
                let s = log.source_of(p);
                (s.bearing_deg, s.range_cm)
            })
            .collect();
        let window: Vec<f64> = seen.iter().filter(|(b, _)| (75.0..=105.0).contains(b)).map(|&(_, r)| r).collect();
        let mut bins = std::collections::BTreeMap::<i64, usize>::new();
        for r in &window {
            *bins.entry((r / 2.0).floor() as i64).or_default() += 1;
        }
        let Some((&bin, _)) = bins.iter().max_by_key(|(b, n)| (**n, -**b)) else { continue };
        let plateau =
            window.iter().copied().filter(|r| (r / 2.0).floor() as i64 == bin).sum::<f64>() / bins[&bin] as f64;
        let on = |r: f64| (r - plateau).abs() <= (0.04 * plateau).max(3.0);
        if window.iter().filter(|&&r| on(r)).count() < 10 {
            continue;
        }
        let mut label = vec![0usize; g.particles.len()];
        for (k, c) in g.clusters.iter().enumerate() {
            for &m in &c.members {
                label[m as usize] = k;
            }
        }
        let wall: BTreeSet<usize> = seen
            .iter()
            .enumerate()
            .filter(|(_, &(b, r))| (60.0..=120.0).contains(&b) && on(r))
            .map(|(i, _)| label[i])
            .collect();
        let weighty = wall.iter().filter(|&&k| g.clusters[k].weight >= 3).count();
        out.push((wall.len(), weighty));
    }
    out
}

#[test]
fn a_bridge_keeps_the_wall_in_front_whole_on_real_sweeps() {
    let Some(bytes) = data() else {
        eprintln!("skipped: ../shared/data/real/door-detection-sweeps.csv is absent (set SONARMAP_SHARED to its folder's parent)");
        return;
    };
    let config = DecoderConfig::from_words("dialect=per-sweep sweep-start=120 sweep-step=-1").expect("valid");
    let log = Log::from_bytes_with(&bytes, config);
    assert_eq!(log.stats.bad, 0);
    println!("| threshold | rule | bridge | sweeps with a wall | wall clusters per sweep (mean, median) | weighty (≥ 3) per sweep | sweeps where the wall is one weighty cluster |");
    println!("|---|---|---|---|---|---|---|");
    let mut means = Vec::new();
    for (t, rule) in [(5.0, ThresholdRule::Fixed), (10.0, ThresholdRule::Fixed), (10.0, ThresholdRule::Range)] {
        for bridge in [0, 1, 2, 3] {
            let p =
                Params::new(t, 1, Method::Sweep).and_then(|p| p.with_bridge(bridge)).expect("valid").with_rule(rule);
            let w = wall_clusters(&log, p);
            let n = w.len() as f64;
            let mean = w.iter().map(|x| x.0).sum::<usize>() as f64 / n;
            let weighty = w.iter().map(|x| x.1).sum::<usize>() as f64 / n;
            let one = w.iter().filter(|x| x.1 == 1).count();
            let mut sorted: Vec<usize> = w.iter().map(|x| x.0).collect();
            sorted.sort_unstable();
            println!(
                "| {t} cm | {rule} | {bridge} | {} | {mean:.2}, {} | {weighty:.2} | {one} ({:.0} %) |",
                w.len(),
                sorted[sorted.len() / 2],
                100.0 * one as f64 / n
            );
            means.push((t, rule, bridge, mean));
        }
    }
    for t in [5.0, 10.0] {
        let of =
            |b: u64| means.iter().find(|m| m.0 == t && m.1 == ThresholdRule::Fixed && m.2 == b).map_or(0.0, |m| m.3);
        assert!(of(1) < of(0) * 0.8, "threshold {t}: bridge 1 {} against none {}", of(1), of(0));
    }
}
