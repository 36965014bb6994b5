//! Issue 17's claims on simulated rigs, against the simulator's ground truth: range calibration
//! recovers a short-reading firmware's scale, the range rule keeps a far can whole and two close
//! cans apart, and the beam estimate places a half-hidden can. `error_table` prints the mean /
//! arc / beam error table (run with `--nocapture`).

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::calibrate::{calibrate, Target};
use sonarmap_core::cluster::{Estimator, Method, Params, ThresholdRule};
use sonarmap_core::decode::{DecoderConfig, Dialect, RangeCalibration};
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::truth::{compare, TrueObject};
use sonarmap_sim::{log_bytes, Object, Scene, SonarConfig, PRESETS};

/// The log a firmware reading `k` short and truncating to whole cm sends: every range of the
/// simulated rig's lines times (1 − k), rounded down (no echo stays no echo).
fn short(bytes: &[u8], k: f64) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::new();
    for line in text.lines() {
        match line.split_once(',').filter(|_| !line.starts_with('#')) {
            Some((a, r)) => match r.trim().parse::<f64>() {
                Ok(r) if r > 0.0 => out.push_str(&format!("{a},{}\n", (r * (1.0 - k)).floor())),
                _ => out.push_str(&format!("{line}\n")),
            },
            None => out.push_str(&format!("{line}\n")),
        }
    }
    out.into_bytes()
}

fn round(centre: Point, radius: f64, label: &str) -> Object {
    Object::Round { centre: [centre.x, centre.y], radius, label: Some(label.into()), path: None }
}

/// A quiet sensor: only Gaussian noise of `sigma` cm, no lobes, dropouts or spurious echoes.
fn quiet(sigma: f64) -> SonarConfig {
    SonarConfig {
        noise_cm: sigma,
        noise_per_m_cm: 0.0,
        side_lobe_probability: 0.0,
        dropout_probability: 0.0,
        spurious_probability: 0.0,
        ..SonarConfig::default()
    }
}

fn analyse(bytes: &[u8], decoder: DecoderConfig, params: Params) -> (Log, Analysis) {
    let log = Log::from_bytes_with(bytes, decoder);
    let a = Analysis::new(&log, Scope::PerSweep, params).expect("clusters");
    (log, a)
}

/// Targets for `scene`'s round objects: the true distance to the near surface at its bearing.
fn targets(scene: &Scene) -> Vec<Target> {
    scene
        .objects
        .iter()
        .filter_map(|o| match o {
            Object::Round { centre, radius, .. } => {
                let c = Point::new(centre[0], centre[1]);
                Some(Target { range_cm: c.range() - radius, bearing_deg: Some(c.bearing_deg()) })
            }
            _ => None,
        })
        .collect()
}

#[test]
fn calibration_recovers_a_short_firmwares_scale_within_a_fifth_of_a_percent() {
    let at = |b: f64, r: f64| Point::from_polar(r, b);
    let mut scene = Scene::new(
        "calibration",
        vec![
            round(at(60.0, 60.0), 3.3, "near"),
            round(at(100.0, 150.0), 3.3, "mid"),
            round(at(140.0, 280.0), 5.0, "far"),
        ],
    );
    scene.sonar = SonarConfig { side_lobe_probability: 0.0, ..SonarConfig::default() };
    let bytes = log_bytes(&scene, 20, Dialect::Lines, 3).expect("simulates");
    for k in [0.01, 0.015, 0.02, 0.03] {
        let data = short(&bytes, k);
        let (_, a) = analyse(&data, DecoderConfig::default(), Params::default().with_min_weight(3).expect("valid"));
        let c = calibrate(&a, &targets(&scene), RangeCalibration::default()).expect("fits");
        let truth = 1.0 / (1.0 - k);
        let err = (c.range.scale / truth - 1.0).abs();
        assert!(
            err < 0.002,
            "k = {k}: scale {} against {truth} ({:.3} %), offset {}",
            c.range.scale,
            err * 100.0,
            c.range.offset_cm
        );
        // Decoded with it, the ranges are the true ones again (to the noise).
        let cal = DecoderConfig { range: c.range, ..DecoderConfig::default() };
        let (_, again) = analyse(&data, cal, Params::default().with_min_weight(3).expect("valid"));
        let residual = calibrate(&again, &targets(&scene), RangeCalibration::default()).expect("fits");
        assert!((residual.fit.scale - 1.0).abs() < 0.002 && residual.fit.offset_cm.abs() < 0.5, "{residual:?}");
    }
}

/// Clusters per sweep near `p`.
fn clusters_near(a: &Analysis, p: Point, within: f64) -> Vec<usize> {
    a.groups().iter().map(|g| g.clusters.iter().filter(|c| c.mean.distance(p) <= within).count()).collect()
}

#[test]
fn the_range_rule_keeps_a_far_can_whole_and_two_close_cans_apart() {
    // A 5 cm-radius can at 300 cm, 1° steps, 1 cm of range noise.
    let can = Point::from_polar(300.0, 90.0);
    let mut scene = Scene::new("far can", vec![round(can, 5.0, "can")]);
    scene.sonar = quiet(1.0);
    let bytes = log_bytes(&scene, 30, Dialect::Lines, 5).expect("simulates");
    let fixed = Params::new(6.0, 1, Method::Sweep).expect("valid");
    let (_, split) = analyse(&bytes, DecoderConfig::default(), fixed);
    let (_, whole) = analyse(&bytes, DecoderConfig::default(), fixed.with_rule(ThresholdRule::Range));
    let (s, w) = (clusters_near(&split, can, 30.0), clusters_near(&whole, can, 30.0));
    assert!(w.iter().all(|&n| n == 1), "range rule: {w:?}");
    println!("clusters per sweep on the far can: fixed 6 cm {s:?}, range rule {w:?}");
    assert!(s.iter().any(|&n| n > 1), "fixed 6 cm should split it: {s:?}");
    // The two close cans (15 cm apart at 100 cm) stay apart with the rule.
    let two = Scene::named("two-close").expect("preset");
    let bytes = log_bytes(&two, 6, Dialect::Lines, 1).expect("simulates");
    let t = two.truths();
    for threshold in [6.0, 10.0] {
        let p = Params::new(threshold, 1, Method::Sweep).expect("valid").with_rule(ThresholdRule::Range);
        let (_, a) = analyse(&bytes, DecoderConfig::default(), p);
        // Which can an echo came from, by its range (their surfaces are 14 cm apart in range).
        let near = |r: f64, c: Point| r >= c.range() - 3.3 - 2.0 && r <= c.range() + 2.0;
        for g in a.groups() {
            for c in &g.clusters {
                let ranges = c.members.iter().map(|&i| g.particles[i as usize].pos().range());
                let (x, y) =
                    ranges.fold((false, false), |(x, y), r| (x || near(r, t[0].point), y || near(r, t[1].point)));
                assert!(!(x && y), "threshold {threshold}: one cluster holds both cans: {c:?}");
            }
        }
    }
}

/// Mean and worst error (cm) of mean, arc and beam.
type Table = [(f64, f64); 3];

/// The scenes built for the beam estimate: a can half hidden behind a nearer one (on either
/// side), and a board seen obliquely.
fn built_scenes() -> Vec<Scene> {
    let at = |b: f64, r: f64| Point::from_polar(r, b);
    let hidden =
        Scene::new("half-hidden", vec![round(at(90.0, 80.0), 3.3, "near can"), round(at(96.0, 130.0), 3.3, "far can")]);
    let hidden_left = Scene::new(
        "half-hidden-left",
        vec![round(at(70.0, 70.0), 3.3, "near can"), round(at(64.0, 140.0), 3.3, "far can")],
    );
    let board = Scene::new(
        "oblique-board",
        vec![Object::Box {
            centre: [-40.0, 120.0],
            width: 60.0,
            depth: 2.0,
            angle_deg: 25.0,
            label: Some("board".into()),
        }],
    );
    vec![hidden, hidden_left, board]
}

/// Mean and worst error (cm) of each estimator's found objects on `scene` (6 sweeps, or its
/// path), and each object's mean error with the beam estimate; `k` reads short by k and
/// truncates, `cal` decodes with the calibration fitted on the scene's round objects.
fn errors(scene: &Scene, k: f64, cal: bool) -> (Table, Vec<(String, f64)>) {
    let sweeps = if scene.poses.is_empty() { 6 } else { scene.poses.len() };
    let mut bytes = log_bytes(scene, sweeps, Dialect::Sonarmap, 1).expect("simulates");
    if k > 0.0 {
        bytes = short(&bytes, k);
    }
    let mut decoder = DecoderConfig::default();
    if cal {
        let (_, a) = analyse(&bytes, decoder, Params::default().with_min_weight(3).expect("valid"));
        decoder.range = calibrate(&a, &targets(scene), RangeCalibration::default()).expect("fits").range;
    }
    let truth: Vec<TrueObject> = scene.true_objects();
    let mut table = [(0.0, 0.0); 3];
    let mut per_object = Vec::new();
    for (e, est) in Estimator::ALL.into_iter().enumerate() {
        let (_, a) = analyse(&bytes, decoder, Params::default().with_min_weight(3).expect("valid").with_estimator(est));
        let (mut sum, mut worst, mut n) = (0.0, 0.0f64, 0);
        let mut by_object = vec![(0.0, 0usize); truth.len()];
        for g in a.groups() {
            let shown: Vec<Point> = g.clusters.iter().filter(|c| c.shown).map(|c| c.centroid).collect();
            for (i, o) in compare(&truth, &shown).objects.iter().enumerate() {
                if let Some(err) = o.error_cm.filter(|_| o.found()) {
                    sum += err;
                    worst = worst.max(err);
                    n += 1;
                    by_object[i].0 += err;
                    by_object[i].1 += 1;
                }
            }
        }
        table[e] = (if n > 0 { sum / n as f64 } else { f64::NAN }, worst);
        if est == Estimator::Beam {
            let names = truth.iter().filter(|o| !o.is_wall()).map(|o| o.label.clone());
            per_object = names.zip(by_object).map(|(l, (s, n))| (l, s / n.max(1) as f64)).collect();
        }
    }
    (table, per_object)
}

#[test]
fn error_table() {
    let mut scenes: Vec<Scene> = PRESETS.iter().map(|n| Scene::named(n).expect("preset")).collect();
    scenes.extend(built_scenes());
    println!("| scene | rig | mean: mean / worst | arc: mean / worst | beam: mean / worst |");
    println!("|---|---|---|---|---|");
    for scene in &scenes {
        if scene.true_objects().iter().all(|o| o.is_wall()) {
            continue;
        }
        let has_round = !targets(scene).is_empty();
        for (rig, k, cal) in
            [("true", 0.0, false), ("1.5 % short", 0.015, false), ("1.5 % short, calibrated", 0.015, true)]
        {
            if cal && (!has_round || !scene.poses.is_empty()) {
                continue;
            }
            let (t, _) = errors(scene, k, cal);
            let cell = |(m, w): (f64, f64)| format!("{m:.2} / {w:.2}");
            println!("| {} | {rig} | {} | {} | {} |", scene.name, cell(t[0]), cell(t[1]), cell(t[2]));
        }
    }
}

#[test]
fn the_beam_estimate_halves_the_means_error_on_the_built_scenes_and_places_the_half_hidden_can() {
    for scene in built_scenes() {
        let (t, objects) = errors(&scene, 0.0, false);
        assert!(t[2].0 <= t[0].0 / 2.0, "{}: beam {:.2} cm against mean {:.2} cm", scene.name, t[2].0, t[0].0);
        if scene.name.starts_with("half-hidden") {
            let far = objects.iter().find(|(l, _)| l == "far can").expect("the far can");
            assert!(far.1 <= 3.0, "{}: far can {:.2} cm off", scene.name, far.1);
        }
    }
}
