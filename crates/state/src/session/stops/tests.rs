//! Estimating poses in the page's state: a rig carried between stops over a few cans, drawn by
//! a small ray caster (each reading the range to the nearest can along its bearing).

use super::*;
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;

/// Cans (x, y, radius cm) the rig sweeps, none alike in their distances.
const CANS: [(f64, f64, f64); 7] = [
    (-120.0, 60.0, 12.0),
    (-70.0, 150.0, 12.0),
    (-10.0, 110.0, 12.0),
    (50.0, 190.0, 12.0),
    (100.0, 120.0, 12.0),
    (140.0, 50.0, 12.0),
    (30.0, 250.0, 12.0),
];

/// Two sweeps (out and back, 0–180° by 1°) from `pose` over `cans`, as log lines.
fn sweeps(pose: Pose, cans: &[(f64, f64, f64)], out: &mut String) {
    for k in 0..2 {
        for step in 0..=180 {
            let a = if k == 0 { step } else { 180 - step };
            let b = (pose.heading_deg + f64::from(a)).to_radians();
            let (dx, dy) = (b.cos(), b.sin());
            // The nearest can the ray meets: |p + t·d − c| = r.
            let hit = cans
                .iter()
                .filter_map(|&(cx, cy, r)| {
                    let (ox, oy) = (pose.x - cx, pose.y - cy);
                    let half = ox * dx + oy * dy;
                    let disc = half * half - (ox * ox + oy * oy - r * r);
                    (disc >= 0.0).then(|| -half - disc.sqrt()).filter(|t| *t > 0.0)
                })
                .fold(f64::INFINITY, f64::min);
            let range = if hit < 300.0 { (hit * 100.0).round() / 100.0 } else { 0.0 };
            out.push_str(&format!("{a},{range}\n"));
        }
    }
}

/// The second stop's true pose.
const SECOND: Pose = Pose { x: 40.0, y: -10.0, heading_deg: 8.0 };

/// A log of two stops over [`CANS`] (and a third that sees one can only), with `#stop` marks
/// when `marked`.
fn tour(marked: bool, third: bool) -> Session {
    let mut text = String::new();
    sweeps(Pose::ORIGIN, &CANS, &mut text);
    if marked {
        text.push_str("#stop\n");
    }
    sweeps(SECOND, &CANS, &mut text);
    if third {
        if marked {
            text.push_str("#stop,by the door\n");
        }
        sweeps(Pose { x: 300.0, y: 0.0, heading_deg: 0.0 }, &CANS[3..4], &mut text);
    }
    Session::open_with("tour.txt", text.as_bytes(), Params::default(), DecoderConfig::default()).expect("opens")
}

fn placed(s: &Session, k: usize) -> Pose {
    match &s.estimates()[k] {
        Proposal { placed: true, pose: Some(p), .. } => *p,
        other => panic!("stop {} not placed: {other:?}", k + 1),
    }
}

#[test]
fn a_stop_is_placed_and_fused_only_once_accepted() {
    let mut s = tour(true, false);
    s.set_accumulate(Some((1, 4))).expect("accumulates");
    let before = s.rows().len();
    s.estimate_poses().expect("estimates");
    assert_eq!(s.stops(), Ok(vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 4 }]));
    let p = placed(&s, 1);
    assert!((p.x - SECOND.x).hypot(p.y - SECOND.y) < 5.0 && (p.heading_deg - SECOND.heading_deg).abs() < 2.0, "{p:?}");
    // Estimated, not fused: no pose set, the same clusters as before.
    assert!(s.analysis().spans().is_empty());
    assert_eq!(s.rows().len(), before);
    let rows = s.stop_rows();
    assert_eq!(rows.len(), 2);
    assert!(rows[0].said.starts_with("Stop 1 (sweeps 1–2): the world frame") && !rows[0].acceptable);
    assert!(rows[1].said.starts_with("Stop 2 (sweeps 3–4): placed: press Accept") && rows[1].acceptable);
    assert!(!rows[1].in_use);
    assert!(rows[1].hint.starts_with(&format!(" · at {} · residual ", pose_text(&p))), "{rows:?}");
    assert!(rows[1].hint.contains(" cm · ") && rows[1].hint.ends_with("matched) landmarks "), "{rows:?}");
    // Accepted: sweeps 3–4 stand there, and the two stops' views of each can become one.
    s.accept_stop(1).expect("accepts");
    assert_eq!(s.analysis().spans(), &[PoseSpan { first: 3, last: 4, pose: p }]);
    assert_eq!(s.stop_in_use(1), Some(p));
    let row = &s.stop_rows()[1];
    assert!(row.in_use && !row.acceptable && row.said.contains("in use"), "{row:?}");
    assert!(s.rows().len() < before, "fused: {} clusters, {before} before", s.rows().len());
    assert_eq!(s.analysis().vantages().len(), 2);
}

#[test]
fn accept_all_takes_every_placed_stop_and_leaves_the_rest() {
    let mut s = tour(true, true);
    s.estimate_poses().expect("estimates");
    let placed: Vec<bool> = s.estimates().iter().map(|e| e.placed).collect();
    assert_eq!(placed, [false, true, false]);
    assert!(s.estimates()[0].pose.is_some() && s.estimates()[2].pose.is_none());
    s.accept_all_stops().expect("accepts");
    let ranges: Vec<(usize, usize)> = s.analysis().spans().iter().map(|p| (p.first, p.last)).collect();
    assert_eq!(ranges, [(1, 2), (3, 4)]);
    assert_eq!(s.stop_in_use(2), None);
}

#[test]
fn a_stop_with_too_few_landmarks_is_not_fused_and_says_what_to_do() {
    let mut s = tour(true, true);
    s.estimate_poses().expect("estimates");
    assert_eq!(s.accept_stop(2), Err(SessionError::Stops(ProposalError::NothingToAccept(3))));
    assert!(s.analysis().spans().is_empty());
    let row = &s.stop_rows()[2];
    assert!(!row.acceptable && !row.hint.contains(" at ") && !row.hint.contains("residual"), "{row:?}");
    assert!(row.said.starts_with("Stop 3 (sweeps 5–6): not enough landmarks"), "{}", row.said);
    assert!(row.said.contains("set its pose above (sweeps 5–6) or drag it on the map"), "{}", row.said);
    // Typed: in use, and said so.
    let typed = Pose { x: 300.0, y: 0.0, heading_deg: 0.0 };
    s.set_stop_pose(2, typed).expect("sets");
    assert_eq!(s.stop_in_use(2), Some(typed));
    assert!(s.stop_rows()[2].said.ends_with("In use: the pose set by hand (listed above)"));
    assert_eq!(s.stop_rows()[2].hint, " · 0 landmarks ");
}

#[test]
fn stops_come_from_poses_set_by_hand_when_the_log_has_no_marks() {
    let mut s = tour(false, false);
    assert_eq!(s.stops(), Err(StopsError::NoStops));
    assert!(s.estimate_poses().unwrap_err().to_string().contains("#stop"));
    for (first, last) in [(3, 4), (1, 2)] {
        s.set_pose(PoseSpan { first, last, pose: Pose::ORIGIN }).expect("sets");
    }
    assert_eq!(s.stops(), Ok(vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 4 }]));
    s.estimate_poses().expect("estimates");
    let marked = {
        let mut m = tour(true, false);
        m.estimate_poses().expect("estimates");
        placed(&m, 1)
    };
    assert_eq!(placed(&s, 1), marked, "the same stops give the same estimate");
    // The guess for sweeps 3–4 is in use until the estimate is accepted in its place.
    assert_eq!(s.stop_in_use(1), Some(Pose::ORIGIN));
    s.accept_stop(1).expect("accepts");
    assert_eq!(s.stop_in_use(1), Some(marked));
    assert_eq!(s.analysis().spans().len(), 2);
    s.set_pose(PoseSpan { first: 9, last: 9, pose: Pose::ORIGIN }).expect("sets");
    assert_eq!(s.stops(), Err(StopsError::PastTheEnd { first: 9, last: 9, sweeps: 4 }));
}

#[test]
fn a_stop_is_dragged_and_typed_and_the_map_refuses_at_once() {
    let mut s = tour(true, false);
    s.set_accumulate(Some((1, 4))).expect("accumulates");
    s.estimate_poses().expect("estimates");
    let p = placed(&s, 1);
    let view = s.view(800, 600, 1.0);
    let (x, y) = view.to_px(Point::new(p.x, p.y));
    assert_eq!(s.stop_at(&view, x + 3.0, y - 2.0), Some(1));
    assert_eq!(s.stop_at(&view, x + 200.0, y), None);
    // A drag of (5, −3) cm: in use there at once, heading kept, re-fused.
    s.nudge_stop(1, 5.0, -3.0).expect("nudges");
    let moved = s.stop_in_use(1).expect("in use");
    assert!((moved.x - p.x - 5.0).abs() < 1e-9 && (moved.y - p.y + 3.0).abs() < 1e-9);
    assert_eq!(moved.heading_deg, p.heading_deg);
    let fused = s.analysis().vantages().to_vec();
    assert!(fused.contains(&moved), "{fused:?}");
    // Typed far away: the cans seen from there no longer meet their first views.
    let accepted_rows = {
        s.accept_stop(1).expect("accepts");
        s.rows().len()
    };
    s.set_stop_pose(1, Pose { x: 500.0, ..p }).expect("types");
    assert!(s.rows().len() > accepted_rows);
    // Drawn: the estimate's circle, a heading tick and a label per stop.
    assert_eq!(s.stop_marks(&view).len(), 6);
}

#[test]
fn estimates_go_with_the_source_and_age_with_the_parameters() {
    let mut s = tour(true, false);
    s.estimate_poses().expect("estimates");
    assert!(!s.estimates_stale());
    s.set_threshold(12.0).expect("sets");
    assert!(s.estimates_stale());
    let other = tour(true, false).into_source();
    s.replace_source(other).expect("replaces");
    assert!(s.estimates().is_empty() && s.stop_rows().is_empty());
    assert_eq!(s.accept_stop(0), Err(SessionError::Stops(ProposalError::NoSuchStop(1))));
    let xy = Session::open("p.csv", b"x,y\n1,1\n2,2\n", Params::default()).expect("opens");
    assert_eq!(xy.stops(), Err(StopsError::NoSweeps));
}

#[test]
fn the_search_s_answer_from_the_bytes_is_what_the_core_estimates_and_a_garbled_one_is_refused() {
    let mut s = tour(true, true);
    let mut text = String::new();
    sweeps(Pose::ORIGIN, &CANS, &mut text);
    text.push_str("#stop\n");
    sweeps(SECOND, &CANS, &mut text);
    text.push_str("#stop,by the door\n");
    sweeps(Pose { x: 300.0, y: 0.0, heading_deg: 0.0 }, &CANS[3..4], &mut text);
    let params = s.analysis().params();
    let decoder = DecoderConfig::default().to_words();
    let a = answer::answer(text.as_bytes(), "tour.txt", &decoder, &params.to_words(), &[]).expect("answers");
    let stops = s.stops().expect("stops");
    let core = sonarmap_core::register::estimate_poses(s.source.log(), &stops, params, &Default::default());
    assert_eq!(Ok(a.estimates.clone()), core);
    let (numbers, words) = (a.numbers(), a.words());
    assert_eq!((numbers.len(), words.len()), (3 * answer::NUMBERS, 3 * answer::WORDS));
    // Cut short, or a word missing: refused, and the last estimates stay.
    s.estimate_poses().expect("estimates");
    let kept = s.estimates().to_vec();
    assert_eq!(s.take_estimates(params, &numbers[1..], words.clone()), Err(ProposalError::Garbled));
    assert_eq!(s.take_estimates(params, &numbers, words[1..].to_vec()), Err(ProposalError::Garbled));
    assert_eq!(s.estimates(), kept.as_slice());
    s.take_estimates(params, &numbers, words).expect("takes");
    assert_eq!(s.estimates(), kept.as_slice());
    // Poses set by hand travel as numbers; bad settings are refused with their message.
    let plain = text.replace("#stop,by the door\n", "").replace("#stop\n", "");
    let spans = [1.0, 2.0, 0.0, 0.0, 0.0, 3.0, 4.0, 0.0, 0.0, 0.0];
    let by_hand = answer::answer(plain.as_bytes(), "t.txt", &decoder, &params.to_words(), &spans).expect("answers");
    assert_eq!(by_hand.estimates.len(), 2);
    assert!(answer::answer(plain.as_bytes(), "t.txt", &decoder, &params.to_words(), &[])
        .unwrap_err()
        .contains("#stop"));
    assert!(answer::answer(b"", "t.txt", "dialect=nonsense", &params.to_words(), &[]).is_err());
}
