//! The Objects table: the objects that persist across sweeps (the session's object memory), the
//! text alternative to their rings and ids on the map, beside the Clusters table.
//!
//! A room holds tens of objects, so every row is written (no virtual scrolling as the Clusters
//! table needs); a redraw changes only the cells whose text changed and adds or removes rows at
//! the end. Numbers go through the core's formatting (`numfmt`), as the exports' do. The
//! objects come from the objects worker (`tracker.rs`): the table carries the sweep they are
//! after (`data-sweep`, 1-based; until the worker's answer, the sweep of the previous one).

use web_sys::{Document, Element, HtmlTableSectionElement};

use sonarmap_core::numfmt::fmt_num;
use sonarmap_core::track::wire::ObjectView;

/// The table's columns.
const COLUMNS: usize = 10;

/// The cells of object `o`'s row.
fn cells(o: &ObjectView) -> [String; COLUMNS] {
    let p = o.pos;
    [
        o.id.to_string(),
        o.state.name().to_string(),
        fmt_num(o.certainty, 1),
        fmt_num(p.x, 1),
        fmt_num(p.y, 1),
        // A still object's speed is its filter's noise: shown as still.
        if o.moving { fmt_num(o.speed, 1) } else { "0".to_string() },
        o.sightings.to_string(),
        o.vantages.to_string(),
        (o.first_sweep + 1).to_string(),
        (o.last_sweep + 1).to_string(),
    ]
}

/// The Objects table's body, as written.
pub struct ObjectsView {
    pub body: HtmlTableSectionElement,
    rows: Vec<(Element, Vec<Element>, [String; COLUMNS])>,
}

impl ObjectsView {
    /// The table whose body is `body` (written empty).
    pub fn new(body: HtmlTableSectionElement) -> Self {
        ObjectsView { body, rows: Vec::new() }
    }

    /// Writes `objects` (after sweep `sweep`, 0-based), one row each by id.
    pub fn update(&mut self, document: &Document, sweep: usize, objects: &[ObjectView]) {
        if let Some(table) = self.body.parent_element() {
            let _ = table.set_attribute("data-sweep", &(sweep + 1).to_string());
        }
        // Plain loops: iterator adapters would cost the page's module more.
        for (k, o) in objects.iter().enumerate() {
            let text = cells(o);
            if k == self.rows.len() {
                let Ok(tr) = document.create_element("tr") else { return };
                let mut tds = Vec::with_capacity(COLUMNS);
                for _ in 0..COLUMNS {
                    let Ok(td) = document.create_element("td") else { return };
                    let _ = tr.append_child(&td);
                    tds.push(td);
                }
                let _ = self.body.append_child(&tr);
                self.rows.push((tr, tds, Default::default()));
            }
            let (tr, tds, shown) = &mut self.rows[k];
            if shown[1] != text[1] {
                // Styled by state (a fading object greyed).
                let _ = tr.set_attribute("data-state", &text[1]);
            }
            for (c, td) in tds.iter().enumerate() {
                if shown[c] != text[c] {
                    td.set_text_content(Some(&text[c]));
                }
            }
            *shown = text;
        }
        while self.rows.len() > objects.len() {
            if let Some((tr, _, _)) = self.rows.pop() {
                tr.remove();
            }
        }
    }
}
