//! The session's words: the status line, the inspect card and the comparison labels. Kept
//! apart from the data so the texts can be read (and changed) in one place.

use sonarmap_core::analysis::Analysis;
use sonarmap_core::cluster::Params;
use sonarmap_core::numfmt::floatfmt::fixed;
use sonarmap_render::{self as render, Layers};

use super::Session;

/// "1 sweep", "3 sweeps".
fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// How many clusters of the sweeps on show are shown (at least the minimum weight).
pub(super) fn shown_clusters(analysis: &Analysis, layers: &Layers) -> usize {
    let visible = render::visible_groups(analysis, layers);
    visible.iter().map(|(g, _)| g.clusters.iter().filter(|c| c.shown).count()).sum()
}

/// One map of a comparison: "10 cm · minimum weight 1 · sweep: 7 clusters".
pub(super) fn compare_label(p: &Params, clusters: usize) -> String {
    format!(
        "{} cm · minimum weight {} · {}: {}",
        sonarmap_core::numfmt::fmt_num(p.threshold_cm(), 2),
        p.min_weight(),
        p.method(),
        plural(clusters, "cluster", "clusters")
    )
}

impl Session {
    /// The one-line summary for the status line, e.g.
    /// "100 particles in 1 sweep · 7 clusters shown (of 9; 2 below minimum weight 3)".
    pub fn status(&self) -> String {
        // Counts of what is on the map (the sweeps the persistence and timeline show).
        let layers = self.layers();
        let visible = render::visible_groups(&self.analysis, &layers);
        let particles: usize = visible.iter().map(|(g, _)| g.particles.len()).sum();
        let clusters: usize = visible.iter().map(|(g, _)| g.clusters.len()).sum();
        let shown = shown_clusters(&self.analysis, &layers);
        let total = self.analysis.sweep_count();
        let sweeps = if self.analysis.scope().accumulates() {
            format!("{} together", plural(total, "sweep", "sweeps"))
        } else if visible.len() == total {
            plural(total, "sweep", "sweeps")
        } else {
            format!("{} of {total} sweeps", visible.len())
        };
        let mut s = format!(
            "{} in {sweeps} · {} shown",
            plural(particles, "particle", "particles"),
            plural(shown, "cluster", "clusters"),
        );
        let hidden = clusters - shown;
        if hidden > 0 {
            s.push_str(&format!(" (of {clusters}; {hidden} below minimum weight {})", self.params().min_weight()));
        }
        let bad = self.log().stats.bad as usize;
        if bad > 0 {
            s.push_str(&format!(" · {}", plural(bad, "bad line", "bad lines")));
        }
        s
    }

    /// The line naming the source: "points.csv · 4 readings", and why the data overrides a
    /// choice, if it does.
    pub fn source_line(&self) -> String {
        let s = self.log().stats;
        let line = format!("{} · {} readings", self.source(), s.readings + s.points);
        match self.overrides() {
            Some(o) => format!("{line} · {}", o.describe()),
            None => line,
        }
    }

    /// The highlighted cluster's numbers, for the inspect card.
    pub fn card(&self) -> Option<String> {
        let (label, id) = self.focus.highlight?;
        let g = self.analysis.groups().iter().find(|g| g.sweep == label)?;
        let c = g.clusters.iter().find(|c| c.id == id)?;
        Some(format!(
            "Cluster {id} (sweep {label}) · x {} cm, y {} cm · range {} cm, bearing {}° · weight {} · spread {} cm · {}, {}",
            fixed(c.centroid.x, 1),
            fixed(c.centroid.y, 1),
            fixed(c.range_cm, 1),
            fixed(c.bearing_deg, 1),
            c.weight,
            fixed(c.spread_cm, 1),
            plural(c.sweeps, "sweep", "sweeps"),
            plural(c.vantage_points, "vantage point", "vantage points"),
        ))
    }
}
