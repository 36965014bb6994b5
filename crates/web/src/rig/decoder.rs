//! The decoder settings (dialect, units, range calibration, no-echo rules, angle convention,
//! per-sweep layout) and the list of bad records. The settings are a preference kept in the session; a file on show
//! is decoded again with them at once, a rig uses them when it connects.

use sonarmap_core::numfmt::floatfmt::shortest;
use web_sys::{Element, HtmlElement, HtmlSelectElement};

use super::files::open_source;
use super::view::{fill_select, say, View};
use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use sonarmap_core::decode::{BadLine, DecoderConfig, Dialect, Units};
use sonarmap_core::excerpt::excerpt_bytes;

/// Bad records listed when the count is clicked (a live rig's latest).
const LISTED_BAD: usize = 20;

/// The decoder setting fields, by id (each names its `DecoderConfig` key in `data-key`).
const FIELDS: [&str; 8] = [
    "dec-no-echo",
    "dec-max-range",
    "dec-angle-offset",
    "dec-angle-direction",
    "dec-sweep-start",
    "dec-sweep-step",
    "dec-range-scale",
    "dec-range-offset",
];

/// Fills and binds the decoder settings under `root`, and the bad-records list.
pub(super) fn bind(root: &Element, inner: &Shared, view: &View, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    let dialect: HtmlSelectElement = dom::find(root, "dialect")?;
    let units: HtmlSelectElement = dom::find(root, "units")?;
    // The choices come from the core, so the page and the CLI offer the same names.
    fill_select(
        &dialect,
        Dialect::ALL.iter().map(|d| (d.name().to_string(), format!("{} — {}", d.name(), d.example()))),
    )?;
    fill_select(&units, Units::ALL.iter().map(|u| (u.name().to_string(), u.name().to_string())))?;
    show(root, &dialect, &units, inner.borrow().session.preferences().decoder);
    for select in [dialect.clone(), units.clone()] {
        let (inner, view, dialect, units) = (inner.clone(), view.clone(), dialect.clone(), units.clone());
        l.push(Listener::new(&select, "change", move |_| {
            let (Ok(d), Ok(u)) = (Dialect::parse(&dialect.value()), Units::parse(&units.value())) else {
                return;
            };
            let config = inner.borrow().session.preferences().decoder;
            changed(&inner, &view, DecoderConfig { dialect: d, units: u, ..config });
        })?);
    }
    for id in FIELDS {
        let el: HtmlElement = dom::find(root, id)?;
        let key = el.get_attribute("data-key").unwrap_or_default();
        let (inner, view, target) = (inner.clone(), view.clone(), el.clone());
        l.push(Listener::new(&el, "change", move |_| {
            let value = crate::js::get(&target, "value").as_string().unwrap_or_default();
            let mut config = inner.borrow().session.preferences().decoder;
            let result = if key == "no-echo" && value.trim().is_empty() {
                config.no_echo.sentinel = None;
                Ok(())
            } else {
                config.apply(&key, &value)
            };
            match result {
                Ok(()) => {
                    say(&view, None);
                    changed(&inner, &view, config);
                }
                Err(e) => say(&view, Some(&e.to_string())),
            }
        })?);
    }
    let (inner, view2) = (inner.clone(), view.clone());
    l.push(Listener::new(&view.bad, "click", move |_| toggle_bad_list(&inner, &view2))?);
    Ok(())
}

/// Shows the settings in force, not what the browser restored into the form.
fn show(root: &Element, dialect: &HtmlSelectElement, units: &HtmlSelectElement, c: DecoderConfig) {
    dialect.set_value(c.dialect.name());
    units.set_value(c.units.name());
    let values = [
        c.no_echo.sentinel.map(shortest).unwrap_or_default(),
        shortest(c.no_echo.max_range_cm),
        shortest(c.angle.offset_deg),
        if c.angle.direction < 0.0 { "cw".into() } else { "ccw".into() },
        shortest(c.sweep_layout.start_deg),
        shortest(c.sweep_layout.step_deg),
        shortest(c.range.scale),
        shortest(c.range.offset_cm),
    ];
    for (id, v) in FIELDS.into_iter().zip(values) {
        if let Some(el) = dom::find_optional::<HtmlElement>(root, id) {
            let _ = js_sys::Reflect::set(&el, &"value".into(), &v.into());
        }
    }
}

/// New decoder settings: kept as the preference, and a file on show is decoded again at once.
fn changed(inner: &Shared, view: &View, config: DecoderConfig) {
    let file = {
        let mut i = inner.borrow_mut();
        i.session.set_decoder(config);
        i.file.clone()
    };
    if let Some((name, data)) = file {
        open_source(inner, view, &name, data);
    }
}

/// Shows or hides the bad records: a live rig's latest, raw; a file's first, with their lines.
fn toggle_bad_list(inner: &Shared, view: &View) {
    if !view.bad_list.hidden() {
        view.bad_list.set_hidden(true);
        return;
    }
    let text: String = {
        let i = inner.borrow();
        // A record is up to 4 KB of whatever the rig or file sent: an excerpt each (issue 17).
        let line = |b: &BadLine| format!("#{} {}: {}\n", b.line, b.reason, excerpt_bytes(&b.raw));
        if i.session.is_live() || i.session.is_rig() {
            let bad = &i.session.log().recent_bad;
            bad.iter().skip(bad.len().saturating_sub(LISTED_BAD)).map(line).collect()
        } else {
            // Up to the log's first 100.
            let bad = i.session.bad_lines();
            let more = i.session.log().stats.bad as usize - bad.len();
            let mut text: String = bad.iter().map(line).collect();
            if more > 0 {
                text.push_str(&format!("… and {more} more\n"));
            }
            text
        }
    };
    view.bad_list.set_text_content(Some(&text));
    view.bad_list.set_hidden(false);
}
