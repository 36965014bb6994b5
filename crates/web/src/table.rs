//! The Clusters table and the status line: the text alternative to the map.
//!
//! The table is virtual: it lists every shown cluster (thousands when every sweep of a long
//! session is on show) but writes only the rows its scroll box shows, with [`MARGIN`] more each
//! side, between two spacer rows as tall as the rows left out, so the browser lays out a few dozen
//! rows instead of thousands (a dragged slider on a 100,000-particle map spent most of its frame
//! laying out 500 rows). The rows written keep their elements and cells, and a redraw changes only
//! the cells whose text changed; a scroll of the box writes the rows it brings into view
//! ([`ResultsView::scrolled`]). Each row says its place among all of them (`aria-rowindex`, the
//! table its `aria-rowcount`), so a screen reader counts the whole table; a row keeps the keyboard
//! focus while the table is rewritten, and Tab walks through every row (a focused row is scrolled
//! into view, and the rows past it are written before the next Tab). A cluster picked on the map
//! scrolls its row into view.

use wasm_bindgen::JsCast;
use web_sys::{Document, Element, HtmlElement, HtmlTableSectionElement};

use sonarmap_core::export::ClusterRow;
use sonarmap_core::numfmt::floatfmt::fixed;
use sonarmap_state::session::Session;

/// Rows written beyond each end of what the scroll box shows.
const MARGIN: usize = 8;

/// The table's columns.
const COLUMNS: usize = 9;
/// Reads a number control's value from the session.
pub type NumberOf = fn(&Session) -> f64;
/// Reads a checkbox's value from the session.
pub type FlagOf = fn(&Session) -> bool;

/// The table's scroll box and the spacer cells above and below the rows written.
pub type Scroller = Option<(HtmlElement, HtmlElement, HtmlElement)>;

/// The table body and status elements the session's results are written into.
pub struct ResultsView {
    pub body: HtmlTableSectionElement,
    /// The table's scroll box and its spacer cells above and below the rows written (none: every
    /// row is written, as in a page without them).
    pub scroller: Scroller,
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
    /// The Objects table, beside this one.
    pub objects: Option<super::objects::ObjectsView>,
}

/// One row's texts as written: its cells (the first two name the cluster: `data-sweep` and
/// `data-cluster`), its place in the whole table and whether it is the highlighted cluster's.
#[derive(Clone, Debug, PartialEq)]
struct RowText {
    cells: [String; COLUMNS],
    index: usize,
    highlight: bool,
}

impl RowText {
    fn of(row: &ClusterRow, index: usize, highlighted: bool) -> RowText {
        RowText {
            cells: [
                row.sweep.to_string(),
                row.cluster.to_string(),
                fixed(row.x_cm, 1),
                fixed(row.y_cm, 1),
                fixed(row.range_cm, 1),
                fixed(row.bearing_deg, 1),
                row.weight.to_string(),
                row.sweeps.to_string(),
                row.vantage_points.to_string(),
            ],
            index,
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
        Some(Row { tr, cells, shown: RowText { cells: Default::default(), index: 0, highlight: false } })
    }

    /// Makes the row say `text`, touching only what changed.
    fn set(&mut self, text: RowText) {
        if self.shown.cells[..2] != text.cells[..2] {
            // The attributes naming the row's cluster (read when a row is clicked).
            let _ = self.tr.set_attribute("data-sweep", &text.cells[0]);
            let _ = self.tr.set_attribute("data-cluster", &text.cells[1]);
        }
        if self.shown.index != text.index {
            // The header is row 1.
            let _ = self.tr.set_attribute("aria-rowindex", &(text.index + 2).to_string());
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

/// The table body as written, so a redraw changes only what changed, and the scroll box's
/// place: the first row it shows, how many it holds and a row's height (px).
#[derive(Default)]
pub struct Written {
    rows: Vec<Row>,
    /// The status line and the source line as written.
    status: String,
    source: String,
    top: usize,
    fits: usize,
    row_px: f64,
    /// The spacers' heights and the row count as written (px, px, rows).
    spacers: (i32, i32, usize),
    /// The highlighted cluster as written.
    highlight: Option<(sonarmap_core::analysis::SweepLabel, u32)>,
    /// Each number box's session value at the last update (`ResultsView::numbers`' order).
    numbers: Vec<f64>,
}

/// Sets `el`'s text to `text` unless `written` says it already is.
fn set_text(el: &Element, written: &mut String, text: String) {
    if *written != text {
        el.set_text_content(Some(&text));
        *written = text;
    }
}

impl Written {
    /// Writes the rows of `rows` (the session's) that the scroll box shows into `body`.
    fn write(
        &mut self,
        document: &Document,
        body: &HtmlTableSectionElement,
        scroller: &Scroller,
        rows: &[ClusterRow],
        session: &Session,
    ) {
        let highlight = session.layers().highlight;
        // A row with the keyboard focus: the focus follows its cluster to its new row.
        let focused = document
            .active_element()
            .filter(|el| body.contains(Some(el)))
            .map(|el| (el.get_attribute("data-sweep"), el.get_attribute("data-cluster")));
        // A cluster newly highlighted (picked on the map) is scrolled into view.
        let mut scroll_to = None;
        if highlight != std::mem::replace(&mut self.highlight, highlight) {
            let at = rows.iter().position(|r| Some((r.sweep, r.cluster)) == highlight);
            if let Some(i) = at.filter(|&i| i < self.top || i >= self.top + self.fits.max(MARGIN)) {
                self.top = i.saturating_sub(self.fits / 2);
                scroll_to = Some((self.top as f64 * self.row_px) as i32);
            }
        }
        // The rows written: all of them without a scroll box, else those it shows and a margin.
        let total = rows.len();
        let (first, end) = match scroller {
            None => (0, total),
            Some(_) => {
                let span = self.fits.max(24) + 2 * MARGIN;
                let first = self.top.saturating_sub(MARGIN).min(total.saturating_sub(span));
                (first, (first + span).min(total))
            }
        };
        for (k, row) in rows[first..end].iter().enumerate() {
            let text = RowText::of(row, first + k, highlight == Some((row.sweep, row.cluster)));
            if self.rows.get(k).is_some_and(|r| r.shown == text) {
                continue;
            }
            if k == self.rows.len() {
                let Some(r) = Row::blank(document) else { break };
                let _ = body.append_child(&r.tr);
                self.rows.push(r);
            }
            self.rows[k].set(text);
        }
        for r in self.rows.drain((end - first).min(self.rows.len())..) {
            r.tr.remove();
        }
        if let Some((_, above, below)) = scroller {
            // Rows of one height (their cells never wrap): the first measure of them, once laid
            // out, is kept (a scroll measures again).
            if self.row_px <= 0.0 && !self.rows.is_empty() {
                self.row_px = f64::from(body.offset_height()) / self.rows.len() as f64;
            }
            let px = |n: usize| (n as f64 * self.row_px.max(1.0)) as i32;
            let spacers = (px(first), px(total - end), total);
            if spacers != self.spacers {
                let _ = above.style().set_property("height", &format!("{}px", spacers.0));
                let _ = below.style().set_property("height", &format!("{}px", spacers.1));
                if let Some(table) = body.parent_element() {
                    let _ = table.set_attribute("aria-rowcount", &(total + 1).to_string());
                }
                self.spacers = spacers;
            }
            if let (Some(y), Some((scroll, _, _))) = (scroll_to, scroller) {
                scroll.set_scroll_top(y);
            }
        }
        if let Some((Some(s), Some(c))) = focused {
            let target = self.rows.iter().find(|r| r.shown.cells[0] == s && r.shown.cells[1] == c);
            if let Some(tr) = target.and_then(|r| r.tr.dyn_ref::<HtmlElement>()) {
                if document.active_element().as_ref() != Some(tr.as_ref()) {
                    let _ = tr.focus();
                }
            }
        }
    }
}

impl ResultsView {
    /// Writes `rows`, the session's shown clusters, and the summary.
    pub fn update(&mut self, document: &Document, session: &Session, rows: &[ClusterRow]) {
        self.written.write(document, &self.body, &self.scroller, rows, session);
        if let Some(o) = &mut self.objects {
            session.with_objects(|sweep, objects| o.update(document, sweep, objects));
        }
        let total = rows.len();
        set_text(&self.status, &mut self.written.status, session.status());
        if let Some(announce) = &self.announce {
            let said = format!("{total} cluster{} found", if total == 1 { "" } else { "s" });
            if announce.text_content().as_deref() != Some(said.as_str()) {
                announce.set_text_content(Some(&said));
            }
        }
        self.written.numbers.resize(self.numbers.len(), f64::NAN);
        for ((input, value), last) in self.numbers.iter().zip(&mut self.written.numbers) {
            let v = value(session);
            let shown = input.value_as_number();
            // Compare numbers, not text, so a box being typed into ("10.") is left alone. So is
            // a box with the focus that shows other than the value of the last update: typed,
            // not yet committed (the bridge, beam-width and neighbours boxes commit on `change`,
            // at Enter or on leaving the box), and a frame in between (a rig's reading, the
            // simulator, a worker's answer) must not put the old value back. A value that comes
            // from elsewhere (a session file, a link) still replaces a focused box's last one.
            let typing = shown != *last && input.matches(":focus").unwrap_or(false);
            if shown != v && !typing {
                input.set_value_as_number(v);
            }
            *last = v;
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
    }

    /// The scroll box moved or was resized: measures it and writes the rows it now shows
    /// (`rows`, the session's, as last written).
    pub fn scrolled(&mut self, document: &Document, session: &Session, rows: &[ClusterRow]) {
        let Some((scroll, _, _)) = &self.scroller else { return };
        let w = &mut self.written;
        if !w.rows.is_empty() {
            w.row_px = f64::from(self.body.offset_height()) / w.rows.len() as f64;
        }
        let px = w.row_px.max(1.0);
        (w.top, w.fits) =
            ((f64::from(scroll.scroll_top()) / px) as usize, (f64::from(scroll.client_height()) / px) as usize + 2);
        w.write(document, &self.body, &self.scroller, rows, session);
    }
}
