//! The Clusters table and the status line: the text alternative to the map.

use wasm_bindgen::JsCast;
use web_sys::{Document, Element, HtmlTableSectionElement};

use sonarmap_state::session::Session;

/// Most rows the Clusters table lists.
pub const MAX_ROWS: usize = 500;

/// Reads a number control's value from the session.
pub type NumberOf = fn(&Session) -> f64;
/// Reads a checkbox's value from the session.
pub type FlagOf = fn(&Session) -> bool;

/// The table body and status elements the session's results are written into.
pub struct ResultsView {
    pub body: HtmlTableSectionElement,
    pub status: Element,
    /// A polite live region that says how many clusters are found, only when that changes (the
    /// status line changes with every reading, too often to be read out).
    pub announce: Option<Element>,
    pub source: Option<Element>,
    /// The Method control, kept in step when opening a file changes the method (x,y → linkage).
    pub method: Option<web_sys::HtmlSelectElement>,
    /// The Timeline panel, kept in step with the session.
    pub timeline: Option<super::timeline::TimelineView>,
    /// The Sweeps (persistence) control, kept in step with the session.
    pub persistence: Option<web_sys::HtmlSelectElement>,
    /// Threshold and minimum-weight sliders and boxes, and the layer checkboxes, kept in step
    /// when a session file or a link changes them.
    pub numbers: Vec<(web_sys::HtmlInputElement, NumberOf)>,
    pub checks: Vec<(web_sys::HtmlInputElement, FlagOf)>,
}

impl ResultsView {
    /// Writes the shown clusters and the summary.
    pub fn update(&self, document: &Document, session: &Session) {
        // A row with the keyboard focus keeps it across the rebuild (its cluster's new row).
        let focused = document
            .active_element()
            .filter(|el| self.body.contains(Some(el)))
            .map(|el| (el.get_attribute("data-sweep"), el.get_attribute("data-cluster")));
        super::dom::clear(&self.body);
        let highlight = session.layers().highlight;
        let rows = session.rows();
        let total = rows.len();
        // A long session can show thousands of clusters: the table lists the first ones (the
        // exports have them all), so a redraw stays cheap.
        for row in rows.into_iter().take(MAX_ROWS) {
            let Ok(tr) = document.create_element("tr") else {
                continue;
            };
            let _ = tr.set_attribute("data-sweep", &row.sweep.to_string());
            let _ = tr.set_attribute("data-cluster", &row.cluster.to_string());
            // Reachable from the keyboard: Enter or Space finds the cluster on the map.
            let _ = tr.set_attribute("tabindex", "0");
            let refocus = focused.as_ref().is_some_and(|(s, c)| {
                s.as_deref() == Some(&row.sweep.to_string()) && c.as_deref() == Some(&row.cluster.to_string())
            });
            if highlight == Some((row.sweep, row.cluster)) {
                let _ = tr.set_attribute("class", "highlight");
                let _ = tr.set_attribute("aria-selected", "true");
            }
            let cells = [
                row.sweep.to_string(),
                row.cluster.to_string(),
                format!("{:.1}", row.x_cm),
                format!("{:.1}", row.y_cm),
                format!("{:.1}", row.range_cm),
                format!("{:.1}", row.bearing_deg),
                row.weight.to_string(),
                row.sweeps.to_string(),
                row.vantage_points.to_string(),
            ];
            for text in cells {
                if let Ok(td) = document.create_element("td") {
                    td.set_text_content(Some(&text));
                    let _ = tr.append_child(&td);
                }
            }
            let _ = self.body.append_child(&tr);
            if refocus {
                if let Some(tr) = tr.dyn_ref::<web_sys::HtmlElement>() {
                    let _ = tr.focus();
                }
            }
        }
        if total > MAX_ROWS {
            if let (Ok(tr), Ok(td)) = (document.create_element("tr"), document.create_element("td")) {
                td.set_text_content(Some(&format!(
                    "… and {} more clusters: export the CSV to see them all",
                    total - MAX_ROWS
                )));
                let _ = td.set_attribute("colspan", "9");
                let _ = tr.append_child(&td);
                let _ = self.body.append_child(&tr);
            }
        }
        self.status.set_text_content(Some(&session.status()));
        if let Some(announce) = &self.announce {
            let said = format!("{total} cluster{} found", if total == 1 { "" } else { "s" });
            if announce.text_content().as_deref() != Some(said.as_str()) {
                announce.set_text_content(Some(&said));
            }
        }
        for (input, value) in &self.numbers {
            let v = value(session);
            // Compare numbers, not text, so a box being typed into ("10.") is left alone.
            if input.value_as_number() != v {
                input.set_value_as_number(v);
            }
        }
        for (input, value) in &self.checks {
            let v = value(session);
            if input.checked() != v {
                input.set_checked(v);
            }
        }
        if let Some(p) = &self.persistence {
            let name = super::rig::persistence_name(session.layers().persistence);
            if p.value() != name {
                p.set_value(name);
            }
        }
        if let Some(t) = &self.timeline {
            t.update(session);
        }
        if let Some(m) = &self.method {
            let name = session.params().method().name();
            if m.value() != name {
                m.set_value(name);
            }
        }
        if let Some(source) = &self.source {
            // The name, the count, and why the data overrides a choice (x,y points: linkage).
            source.set_text_content(Some(&session.source_line()));
        }
    }
}
