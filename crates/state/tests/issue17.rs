//! Issue 17 in the page's state: the bridge, the threshold rule and the beam width as choices,
//! kept in settings and session files with the range calibration; Calibrate…'s pick and fit are
//! the CLI's (`sonarmap calibrate`) on the same targets; explain mode tells the range rule.

use sonarmap_core::analysis::SweepLabel;
use sonarmap_core::calibrate::{calibrate, Target};
use sonarmap_core::cluster::{Estimator, Params, ThresholdRule};
use sonarmap_core::decode::{DecoderConfig, RangeCalibration};
use sonarmap_state::session::{Choice, Session};
use sonarmap_state::session_file;

/// A wall at 70 cm from 120° to 60° with stray echoes at 93° and 105°, then a can read 1.5 %
/// short at 80 cm around 45°.
fn log() -> String {
    let mut s = String::new();
    for a in (30..=120).rev() {
        let r = match a {
            93 => 7.0,
            105 => 9.0,
            60..=120 => 70.0 + f64::from(a % 3) * 0.5,
            38..=52 => (80.0f64 * 0.985).floor(),
            _ => 0.0,
        };
        s.push_str(&format!("{a},{r}\n"));
    }
    s
}

#[test]
fn the_new_choices_recluster_and_travel_in_settings_and_session_files() {
    let text = log();
    let mut s = Session::open("wall.txt", text.as_bytes(), Params::default()).expect("opens");
    let before = s.analysis().counts().clusters;
    s.choose(Choice::Bridge(1)).expect("valid");
    s.choose(Choice::Rule(ThresholdRule::Range)).expect("valid");
    s.choose(Choice::Estimator(Estimator::Beam)).expect("valid");
    s.choose(Choice::BeamWidth(20.0)).expect("valid");
    assert!(s.choose(Choice::Bridge(11)).is_err());
    assert!(s.choose(Choice::BeamWidth(0.0)).is_err());
    assert!(s.refresh().expect("reclusters"));
    // The two strays no longer cut the wall in five: it is one, beside the strays' own two.
    assert_eq!(s.analysis().counts().clusters, before - 2, "{before}");
    let p = s.params();
    assert_eq!(
        (p.bridge(), p.rule(), p.estimator(), p.beam_width_deg()),
        (1, ThresholdRule::Range, Estimator::Beam, 20.0)
    );
    // Settings: written and read back.
    let settings = s.settings();
    let (back, problems) = sonarmap_state::settings::Settings::from_query(&settings.to_query(), Default::default());
    assert!(problems.is_empty(), "{problems:?}");
    assert_eq!(back.params, p);
    // A session file keeps the parameters and the decoder's calibration.
    let decoder =
        DecoderConfig { range: RangeCalibration { scale: 1.0152, offset_cm: 0.5 }, ..DecoderConfig::default() };
    let file = session_file::write(&s, text.as_bytes(), &decoder);
    let opened = session_file::read(file.as_bytes()).expect("reads");
    assert_eq!(opened.decoder.range, decoder.range);
    assert_eq!(opened.settings.range, decoder.range);
    assert_eq!(opened.session.params(), p);
}

#[test]
fn calibrate_in_the_page_is_the_clis_fit() {
    let text = log();
    let mut s = Session::open("wall.txt", text.as_bytes(), Params::default()).expect("opens");
    // The can: the first sweep's cluster near 45°.
    let g = &s.analysis().groups()[0];
    let can = g.clusters.iter().find(|c| (c.bearing_deg - 45.0).abs() < 5.0).expect("the can").id;
    s.set_highlight(Some((SweepLabel::Index(0), can)));
    let pick = s.calibration_pick().expect("a pick");
    assert!((pick.bearing_deg - 45.0).abs() < 0.5 && (pick.measured_cm - 78.0).abs() < 1e-5, "{pick:?}"); // f32 particle positions
    let targets = [Target { range_cm: 80.0, bearing_deg: Some(pick.bearing_deg) }];
    let page = s.fit_calibration(&targets).expect("fits");
    let cli = calibrate(s.analysis(), &targets, RangeCalibration::default()).expect("fits");
    assert_eq!(page, cli);
    assert!((page.range.scale - 80.0 / 78.0).abs() < 1e-7); // f32 particle positions
}

#[test]
fn explain_mode_tells_the_range_rules_numbers() {
    let text = log();
    let mut s = Session::open("wall.txt", text.as_bytes(), Params::default()).expect("opens");
    s.choose(Choice::Rule(ThresholdRule::Range)).expect("valid");
    s.refresh().expect("ok");
    s.set_explain(Some(1));
    let (words, _) = s.explain_text().expect("a step");
    assert!(words.contains("the range rule") && words.contains("at least the fixed 10 cm"), "{words}");
}
