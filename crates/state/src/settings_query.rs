//! Reading the page's settings from a query string ([`Settings::from_query`]), in a module of its
//! own: no other core module uses it, so the page's module compiles this file itself, for size
//! (it runs on a load and on a session file's opening, not per reading; see page/lib.rs), while
//! the CLI and the tests take it from the core.

use crate::settings::{percent_decode, Settings};
use sonarmap_core::cluster::Method;
use sonarmap_core::decode::{Dialect, Units};
use sonarmap_render::Persistence;

/// Reads a query string (with or without `?`) over `base`; returns the result and a message
/// for each value that could not be used.
pub fn from_query(query: &str, base: Settings) -> (Settings, Vec<String>) {
    let mut s = base;
    let mut problems = Vec::new();
    for pair in query.trim_start_matches('?').split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        let v = v.replace('+', " ");
        let result: Result<(), String> = match k {
            "threshold" => sonarmap_core::numfmt::parse_f64(&v)
                .ok_or_else(|| format!("threshold `{v}` is not a number"))
                .and_then(crate::session::threshold_from_control)
                .and_then(|t| s.params.with_threshold(t).map_err(|e| e.to_string()))
                .map(|p| s.params = p),
            "min_weight" => sonarmap_core::numfmt::parse_f64(&v)
                .ok_or_else(|| format!("min_weight `{v}` is not a number"))
                .and_then(crate::session::min_weight_from_control)
                .and_then(|w| s.params.with_min_weight(w).map_err(|e| e.to_string()))
                .map(|p| s.params = p),
            "method" => Method::parse(&v).map(|m| s.params = s.params.with_method(m)).map_err(|e| e.to_string()),
            "min_neighbours" => v
                .parse::<u64>()
                .map_err(|_| format!("min_neighbours `{v}` is not a whole number"))
                .and_then(|n| s.params.with_min_neighbours(n).map_err(|e| e.to_string()))
                .map(|p| s.params = p),
            "estimate" => sonarmap_core::cluster::Estimator::parse(&v)
                .map(|e| s.params = s.params.with_estimator(e))
                .map_err(|e| e.to_string()),
            "particles" => {
                s.particles = v != "0";
                Ok(())
            }
            "lines" => {
                s.lines = v != "0";
                Ok(())
            }
            "sweeps" => match v.as_str() {
                "all" => {
                    s.persistence = Persistence::All;
                    Ok(())
                }
                "current" => {
                    s.persistence = Persistence::Current;
                    Ok(())
                }
                w => w
                    .strip_prefix("last")
                    .and_then(|n| n.parse::<u32>().ok())
                    .filter(|&n| (1..=1000).contains(&n))
                    .map(|n| s.persistence = Persistence::Last(n))
                    .ok_or_else(|| format!("sweeps `{w}`: use all, current or lastN")),
            },
            "dialect" => Dialect::parse(&v).map(|d| s.dialect = d).map_err(|e| e.to_string()),
            "units" => Units::parse(&v).map(|u| s.units = u).map_err(|e| e.to_string()),
            "scene" => percent_decode(&v)
                .filter(|v| !v.trim().is_empty())
                .map(|v| s.scene = Some(v))
                .ok_or_else(|| "scene: the link's scene is damaged (a bad % escape)".to_string()),
            _ => Ok(()),
        };
        if let Err(e) = result {
            problems.push(e);
        }
    }
    (s, problems)
}
