//! The Clusters table and the status line: the text alternative to the map.
//!
//! The table is written in place: each row keeps its element and its cells, and a
//! redraw changes only the cells whose text changed (a dragged slider on a large map used to
//! rebuild five hundred rows, nine cells each, every frame, and the page then laid them all out
//! again). While the page redraws frame after frame (a drag, a held key) a draw may write only
//! the first rows that changed, [`ROWS_PER_BURST_DRAW`]; the frame queue writes the rest in the
//! first frame with nothing new to draw ([`ResultsView::finish_table`]), so the table always ends
//! on the last value, and the status line is exact at every draw.

use wasm_bindgen::JsCast;
use web_sys::{Document, Element, HtmlTableSectionElement, Node};

use sonarmap_core::export::ClusterRow;
use sonarmap_state::session::Session;

/// Most rows the Clusters table lists.
pub const MAX_ROWS: usize = 500;

/// Most changed rows a draw in the middle of a burst of redraws writes (more than a screen
/// shows); the rest wait for a frame with nothing new to draw.
pub const ROWS_PER_BURST_DRAW: usize = 40;

/// The table's columns.
const COLUMNS: usize = 9;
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
    /// The rows as written (start with the default: an empty body).
    pub written: Written,
}

/// One row's texts as written: its cells (the first two name the cluster: `data-sweep` and
/// `data-cluster`) and whether it is the highlighted cluster's.
#[derive(Clone, Debug, PartialEq)]
struct RowText {
    cells: [String; COLUMNS],
    highlight: bool,
}

impl RowText {
    fn of(row: &ClusterRow, highlighted: bool) -> RowText {
        RowText {
            cells: [
                row.sweep.to_string(),
                row.cluster.to_string(),
                format!("{:.1}", row.x_cm),
                format!("{:.1}", row.y_cm),
                format!("{:.1}", row.range_cm),
                format!("{:.1}", row.bearing_deg),
                row.weight.to_string(),
                row.sweeps.to_string(),
                row.vantage_points.to_string(),
            ],
            highlight: highlighted,
        }
    }
}

/// A row of the table body: its element, its cells and what they say.
struct Row {
    tr: Element,
    cells: Vec<Element>,
    shown: RowText,
}

impl Row {
    /// A new row with empty cells (not yet in the table).
    fn blank(document: &Document) -> Option<Row> {
        let tr = document.create_element("tr").ok()?;
        // Reachable from the keyboard: Enter or Space finds the cluster on the map.
        let _ = tr.set_attribute("tabindex", "0");
        let mut cells = Vec::with_capacity(COLUMNS);
        for _ in 0..COLUMNS {
            let td = document.create_element("td").ok()?;
            let _ = tr.append_child(&td);
            cells.push(td);
        }
        Some(Row { tr, cells, shown: RowText { cells: Default::default(), highlight: false } })
    }

    /// Makes the row say `text`, touching only what changed.
    fn set(&mut self, text: RowText) {
        if self.shown.cells[..2] != text.cells[..2] {
            // The attributes naming the row's cluster (read when a row is clicked).
            let _ = self.tr.set_attribute("data-sweep", &text.cells[0]);
            let _ = self.tr.set_attribute("data-cluster", &text.cells[1]);
        }
        if self.shown.highlight != text.highlight {
            for (name, value) in [("class", "highlight"), ("aria-selected", "true")] {
                let _ =
                    if text.highlight { self.tr.set_attribute(name, value) } else { self.tr.remove_attribute(name) };
            }
        }
        for ((td, old), new) in self.cells.iter().zip(&self.shown.cells).zip(&text.cells) {
            if old != new {
                td.set_text_content(Some(new));
            }
        }
        self.shown = text;
    }
}

/// The table body as written, so a redraw changes only what changed.
#[derive(Default)]
pub struct Written {
    rows: Vec<Row>,
    /// The last row, "… and N more clusters", while the table is cut short, and its N.
    more: Option<(Element, usize)>,
    /// The status line and the source line as written.
    status: String,
    source: String,
}

/// Sets `el`'s text to `text` unless `written` says it already is.
fn set_text(el: &Element, written: &mut String, text: String) {
    if *written != text {
        el.set_text_content(Some(&text));
        *written = text;
    }
}

impl Written {
    /// Writes the session's rows (the first [`MAX_ROWS`]) into `body`, changing at most
    /// `budget` rows; returns whether the table now says all of them, and how many there are.
    fn write(
        &mut self,
        document: &Document,
        body: &HtmlTableSectionElement,
        session: &Session,
        budget: usize,
    ) -> (bool, usize) {
        let rows = session.rows();
        let highlight = session.layers().highlight;
        // A row with the keyboard focus: the focus follows its cluster to its new row.
        let focused = document
            .active_element()
            .filter(|el| body.contains(Some(el)))
            .map(|el| (el.get_attribute("data-sweep"), el.get_attribute("data-cluster")));
        let mut left = budget;
        let mut done = true;
        for (i, row) in rows.iter().take(MAX_ROWS).enumerate() {
            let text = RowText::of(row, highlight == Some((row.sweep, row.cluster)));
            if self.rows.get(i).is_some_and(|r| r.shown == text) {
                continue;
            }
            if left == 0 {
                done = false;
                break;
            }
            left -= 1;
            if i == self.rows.len() {
                let Some(r) = Row::blank(document) else { break };
                let before: Option<Node> = self.more.as_ref().map(|(el, _)| el.clone().into());
                let _ = body.insert_before(&r.tr, before.as_ref());
                self.rows.push(r);
            }
            self.rows[i].set(text);
        }
        if done {
            let kept = rows.len().min(MAX_ROWS);
            for r in self.rows.drain(kept.min(self.rows.len())..) {
                r.tr.remove();
            }
            self.write_more(document, body, rows.len().saturating_sub(MAX_ROWS));
        }
        if let Some((Some(s), Some(c))) = focused {
            let target = self.rows.iter().find(|r| r.shown.cells[0] == s && r.shown.cells[1] == c);
            if let Some(tr) = target.and_then(|r| r.tr.dyn_ref::<web_sys::HtmlElement>()) {
                if document.active_element().as_ref() != Some(tr.as_ref()) {
                    let _ = tr.focus();
                }
            }
        }
        (done, rows.len())
    }

    /// The last row saying how many more clusters there are (`more` of them), or none.
    fn write_more(&mut self, document: &Document, body: &HtmlTableSectionElement, more: usize) {
        if self.more.as_ref().map(|(_, n)| *n) == Some(more) {
            return;
        }
        if let Some((el, _)) = self.more.take() {
            el.remove();
        }
        if more == 0 {
            return;
        }
        if let (Ok(tr), Ok(td)) = (document.create_element("tr"), document.create_element("td")) {
            td.set_text_content(Some(&format!("… and {more} more clusters: export the CSV to see them all")));
            let _ = td.set_attribute("colspan", "9");
            let _ = tr.append_child(&td);
            let _ = body.append_child(&tr);
            self.more = Some((tr, more));
        }
    }
}

impl ResultsView {
    /// Writes the shown clusters and the summary: every row, or with `budget` at most that many
    /// changed rows (the rest by [`Self::finish_table`]). Returns whether the table is complete.
    pub fn update(&mut self, document: &Document, session: &Session, budget: Option<usize>) -> bool {
        // A long session can show thousands of clusters: the table lists the first ones (the
        // exports have them all), so a redraw stays cheap.
        let (complete, total) = self.written.write(document, &self.body, session, budget.unwrap_or(usize::MAX));
        set_text(&self.status, &mut self.written.status, session.status());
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
            set_text(source, &mut self.written.source, session.source_line());
        }
        complete
    }

    /// Writes the rows a draw in a burst left out ([`Self::update`] with a budget).
    pub fn finish_table(&mut self, document: &Document, session: &Session) {
        self.written.write(document, &self.body, session, usize::MAX);
    }
}
