//! Reading the page's settings from a query string ([`Settings::from_query`]): a reload's saved
//! settings, then a shared link's over them.
//!
//! Unknown keys are ignored (links from newer versions still open); a bad value is skipped and
//! reported, the others still apply. Each value is percent-decoded first (`+` is a space, as in
//! a form); a damaged escape is reported for its key. This module imports the settings, the
//! control ranges and the codec; none of them imports it.

use crate::controls::{min_weight_from_control, threshold_from_control};
use crate::percent;
use crate::settings::{parse_persistence, Settings};
use sonarmap_core::cluster::{Estimator, Method, ThresholdRule};
use sonarmap_core::decode::{Dialect, Units};
use sonarmap_core::excerpt::excerpt;
use sonarmap_core::numfmt::parse_f64;

impl Settings {
    /// Reads a query string (with or without `?`) over `base`; returns the result and a message
    /// for each value that could not be used.
    pub fn from_query(query: &str, base: Settings) -> (Settings, Vec<String>) {
        from_query(query, base)
    }
}

/// Reads a query string (with or without `?`) over `base`; returns the result and a message
/// for each value that could not be used.
pub fn from_query(query: &str, base: Settings) -> (Settings, Vec<String>) {
    let mut s = base;
    let mut problems = Vec::new();
    for pair in query.trim_start_matches('?').split('&').filter(|p| !p.is_empty()) {
        let (k, raw) = pair.split_once('=').unwrap_or((pair, ""));
        let result = match percent::decode(&raw.replace('+', " ")) {
            Ok(v) => apply(&mut s, k, &v),
            Err(e) if k == "scene" => Err(format!("scene: the link's scene is damaged: {e}")),
            Err(e) => Err(format!("{}: {e}", excerpt(k))),
        };
        if let Err(e) = result {
            problems.push(e);
        }
    }
    (s, problems)
}

/// Sets the setting `k` from its decoded value `v`; unknown keys are ignored.
fn apply(s: &mut Settings, k: &str, v: &str) -> Result<(), String> {
    let p = s.params;
    match k {
        "threshold" => {
            let t = parse_f64(v).ok_or_else(|| format!("threshold `{}` is not a number", excerpt(v)))?;
            s.params = p.with_threshold(threshold_from_control(t)?).map_err(|e| e.to_string())?;
        }
        "min_weight" => {
            let w = parse_f64(v).ok_or_else(|| format!("min_weight `{}` is not a number", excerpt(v)))?;
            s.params = p.with_min_weight(min_weight_from_control(w)?).map_err(|e| e.to_string())?;
        }
        "method" => s.params = p.with_method(Method::parse(v).map_err(|e| quoting("method", &e, v))?),
        "min_neighbours" => {
            let n = v.parse::<u64>().map_err(|_| format!("min_neighbours `{}` is not a whole number", excerpt(v)))?;
            s.params = p.with_min_neighbours(n).map_err(|e| e.to_string())?;
        }
        "estimate" => s.params = p.with_estimator(Estimator::parse(v).map_err(|e| quoting("estimate", &e, v))?),
        "rule" => s.params = p.with_rule(ThresholdRule::parse(v).map_err(|e| quoting("rule", &e, v))?),
        "bridge" => {
            let n = v.parse::<u64>().map_err(|_| format!("bridge `{}` is not a whole number", excerpt(v)))?;
            s.params = p.with_bridge(n).map_err(|e| e.to_string())?;
        }
        "beam" => {
            let w = parse_f64(v).ok_or_else(|| format!("beam `{}` is not a number", excerpt(v)))?;
            s.params = p.with_beam_width(w).map_err(|e| e.to_string())?;
        }
        "range_scale" | "range_offset" => {
            let mut d = s.decoder(sonarmap_core::decode::DecoderConfig::default());
            d.apply(&k.replace('_', "-"), v).map_err(|e| e.to_string())?;
            s.range = d.range;
        }
        "particles" => s.particles = v != "0",
        "lines" => s.lines = v != "0",
        "sweeps" => s.persistence = parse_persistence(v)?,
        "dialect" => s.dialect = Dialect::parse(v).map_err(|e| quoting("dialect", &e, v))?,
        "units" => s.units = Units::parse(v).map_err(|e| quoting("units", &e, v))?,
        "scene" if v.trim().is_empty() => return Err("scene: the link names no scene".into()),
        "scene" => s.scene = Some(v.to_string()),
        _ => {}
    }
    Ok(())
}

/// `e`'s message, which quotes the link's value `v`, or a shorter one quoting an excerpt of it
/// when `v` is long or holds control characters (a link is anyone's text).
fn quoting(key: &str, e: &dyn std::fmt::Display, v: &str) -> String {
    let short = excerpt(v);
    if short == v {
        e.to_string()
    } else {
        format!("{key} `{short}` is not one of the choices")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::cluster::Params;
    use sonarmap_render::Persistence;

    #[test]
    fn a_scene_travels_in_a_link() {
        let json = r#"{"name":"my desk & co 100%+","objects":[{"kind":"round","centre":[0,100],"radius":3.3}]}"#;
        let s = Settings { scene: Some(json.into()), ..Settings::default() };
        let q = s.to_query();
        assert!(!q.contains('{') && !q.contains('"') && !q.contains(' ') && q.contains("&scene=%7B"), "{q}");
        assert_eq!(Settings::from_query(&q, Settings::default()), (s, vec![]));
    }

    /// A damaged escape is refused for its key, with the escape named; the rest still applies.
    #[test]
    fn damaged_escapes_are_refused_by_name() {
        for bad in ["%+5", "%", "%4", "%zz"] {
            let (t, problems) = Settings::from_query(&format!("scene={bad}&min_weight=4"), Settings::default());
            assert_eq!(t.scene, None, "{bad}");
            assert_eq!(t.params.min_weight(), 4, "{bad}: the other settings apply");
            assert_eq!(problems.len(), 1, "{bad}: {problems:?}");
            assert!(problems[0].starts_with("scene: the link's scene is damaged: `%"), "{}", problems[0]);
            let (t, problems) = Settings::from_query(&format!("threshold=2{bad}"), Settings::default());
            assert_eq!(t.params.threshold_cm(), 10.0, "{bad}");
            assert!(problems[0].starts_with("threshold: `%"), "{bad}: {problems:?}");
        }
        // `+` is a space before decoding (a form's rule), so `%+5` is the escape `% 5`.
        let (_, problems) = Settings::from_query("scene=%+5", Settings::default());
        assert!(problems[0].contains("`% 5`"), "{problems:?}");
        let (t, problems) = Settings::from_query("scene=%C3%A9t%C3%A9+room", Settings::default());
        assert_eq!((t.scene.as_deref(), problems), (Some("été room"), vec![]));
        let (t, problems) = Settings::from_query("scene=%FF", Settings::default());
        assert_eq!(t.scene, None);
        assert!(problems[0].contains("not UTF-8"), "{problems:?}");
    }

    #[test]
    fn long_values_are_quoted_as_short_excerpts() {
        // Issue 17: every message quotes at most a short escaped excerpt of what it was given.
        let long = "x\n".repeat(5000);
        for key in ["threshold", "min_weight", "min_neighbours", "method", "estimate", "sweeps", "dialect", "units"] {
            let (_, problems) = Settings::from_query(&format!("{key}={}", percent_encode(&long)), Settings::default());
            assert_eq!(problems.len(), 1, "{key}: {problems:?}");
            assert!(problems[0].len() < 300 && !problems[0].contains('\n'), "{key}: {}", problems[0]);
            assert!(problems[0].contains("x\\nx"), "{key}: {}", problems[0]);
        }
        let (_, problems) = Settings::from_query(&format!("{}=%zz", "k".repeat(5000)), Settings::default());
        assert!(problems[0].len() < 300, "{}", problems[0]);
    }

    fn percent_encode(s: &str) -> String {
        crate::percent::encode(s)
    }

    #[test]
    fn bad_values_are_skipped_and_reported() {
        let (t, problems) = Settings::from_query(
            "threshold=0&min_weight=abc&method=sweep&future=1&sweeps=last0&sweeps=last+3&scene=",
            Settings::default(),
        );
        assert_eq!(problems.len(), 5, "{problems:?}");
        assert!(problems[0].contains("Threshold: enter a distance from 1 to 100 cm"), "{problems:?}");
        assert_eq!(t.params.threshold_cm(), 10.0);
        assert_eq!(t.params.method(), Method::Sweep);
        assert_eq!(t.persistence, None);
    }

    /// Every setting, each at every value it takes (or a spread of them), survives a query.
    #[test]
    fn every_setting_round_trips() {
        let base = Settings::default();
        let mut cases = vec![base.clone()];
        for t in [1.0, 2.5, 10.0, 12.345, 99.5, 100.0] {
            cases.push(Settings { params: base.params.with_threshold(t).expect("valid"), ..base.clone() });
        }
        for w in [1, 2, 49, 50] {
            cases.push(Settings { params: base.params.with_min_weight(w).expect("valid"), ..base.clone() });
        }
        for m in [Method::Sweep, Method::Linkage] {
            cases.push(Settings { params: base.params.with_method(m), ..base.clone() });
        }
        for n in [1, 2, 1000] {
            cases.push(Settings { params: base.params.with_min_neighbours(n).expect("valid"), ..base.clone() });
        }
        for e in Estimator::ALL {
            cases.push(Settings { params: base.params.with_estimator(e), ..base.clone() });
        }
        for rule in ThresholdRule::ALL {
            cases.push(Settings { params: base.params.with_rule(rule), ..base.clone() });
        }
        for b in [0, 1, 10] {
            cases.push(Settings { params: base.params.with_bridge(b).expect("valid"), ..base.clone() });
        }
        for w in [0.5, 15.0, 22.5, 179.0] {
            cases.push(Settings { params: base.params.with_beam_width(w).expect("valid"), ..base.clone() });
        }
        for (scale, offset_cm) in [(1.0153846153846153, 0.0), (0.98, -1.25), (1.0, 0.5)] {
            let range = sonarmap_core::decode::RangeCalibration { scale, offset_cm };
            cases.push(Settings { range, ..base.clone() });
        }
        for (particles, lines) in [(false, true), (true, false), (false, false)] {
            cases.push(Settings { particles, lines, ..base.clone() });
        }
        let sweeps = [None, Some(Persistence::All), Some(Persistence::Current)];
        for persistence in sweeps.into_iter().chain([1, 3, 10, 1000].map(|n| Some(Persistence::Last(n)))) {
            cases.push(Settings { persistence, ..base.clone() });
        }
        for &dialect in Dialect::ALL.iter() {
            cases.push(Settings { dialect, ..base.clone() });
        }
        for &units in Units::ALL.iter() {
            cases.push(Settings { units, ..base.clone() });
        }
        for scene in ["off", "demo", "two-close", "%+5", "100% & more", "a+b=c", "é{\"x\":[1,2]}"] {
            cases.push(Settings { scene: Some(scene.into()), ..base.clone() });
        }
        let all = Settings {
            params: Params::new(12.5, 3, Method::Linkage)
                .and_then(|p| p.with_min_neighbours(4))
                .and_then(|p| p.with_bridge(2))
                .map(|p| p.with_estimator(Estimator::Beam).with_rule(ThresholdRule::Range))
                .expect("valid"),
            particles: false,
            lines: false,
            persistence: Some(Persistence::Last(10)),
            dialect: Dialect::Period,
            units: Units::Mm,
            range: sonarmap_core::decode::RangeCalibration { scale: 1.02, offset_cm: 0.4 },
            scene: Some("{\"objects\":[]}".into()),
        };
        cases.push(all);
        for s in cases {
            let q = s.to_query();
            assert_eq!(Settings::from_query(&format!("?{q}"), Settings::default()), (s.clone(), vec![]), "{q}");
            // Over other settings, too: every value is written, none left to the base.
            let (over, _) = Settings::from_query("sweeps=current&particles=0&scene=demo", Settings::default());
            let expected = Settings { scene: s.scene.clone().or(over.scene.clone()), ..s.clone() };
            assert_eq!(Settings::from_query(&q, over), (expected, vec![]), "{q}");
        }
    }
}
