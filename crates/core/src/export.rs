//! Exports of an analysis: the clusters as CSV and as JSON.
//!
//! The CLI prints these and the page offers them as downloads, so both always write the same
//! bytes for the same analysis.

use crate::analysis::{Analysis, Group, SweepLabel};
use crate::log::Log;

/// One shown cluster as it is exported and listed: the CSV columns, by name.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ClusterRow {
    /// Sweep number (1-based) or `all`.
    pub sweep: SweepLabel,
    /// Cluster id within its sweep (1-based).
    pub cluster: u32,
    /// Centroid x, cm.
    pub x_cm: f64,
    /// Centroid y, cm.
    pub y_cm: f64,
    /// Centroid range, cm.
    pub range_cm: f64,
    /// Centroid bearing, degrees.
    pub bearing_deg: f64,
    /// Particle count.
    pub weight: usize,
    /// Largest member distance from the centroid, cm.
    pub spread_cm: f64,
    /// Distinct sweeps its particles come from.
    pub sweeps: usize,
    /// Distinct vantage points (poses) that saw it.
    pub vantage_points: usize,
}

/// The shown clusters of `analysis`, in export order.
pub fn rows(analysis: &Analysis) -> Vec<ClusterRow> {
    rows_of(analysis.groups().iter())
}

/// The shown clusters of these groups, in their order.
pub fn rows_of<'a>(groups: impl Iterator<Item = &'a Group>) -> Vec<ClusterRow> {
    groups
        .flat_map(|g| g.clusters.iter().filter(|c| c.shown).map(move |c| (g, c)))
        .map(|(g, c)| ClusterRow {
            sweep: g.sweep,
            cluster: c.id,
            x_cm: c.centroid.x,
            y_cm: c.centroid.y,
            range_cm: c.range_cm,
            bearing_deg: c.bearing_deg,
            weight: c.weight,
            spread_cm: c.spread_cm,
            sweeps: c.sweeps,
            vantage_points: c.vantage_points,
        })
        .collect()
}

/// The CSV header line, fixed by the CLI's contract.
pub const CSV_HEADER: &str = "sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm";

pub use crate::numfmt::fmt_num;

/// The shown clusters as CSV: [`CSV_HEADER`], then one row per cluster, numbers to 3 decimals.
/// No comment line: the header comes first, so any CSV reader opens it with no options (the
/// parameters and the source are in the JSON export, [`clusters_json`]).
pub fn clusters_csv(analysis: &Analysis) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows(analysis) {
        let row = [
            r.sweep.to_string(),
            r.cluster.to_string(),
            fmt_num(r.x_cm, 3),
            fmt_num(r.y_cm, 3),
            fmt_num(r.range_cm, 3),
            fmt_num(r.bearing_deg, 3),
            r.weight.to_string(),
            fmt_num(r.spread_cm, 3),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The shown clusters as a JSON document with the parameters, the source and its bad lines
/// (serialize it with `serde_json`; its fields are written in the order below).
pub fn clusters_json<'a>(analysis: &'a Analysis, log: &'a Log, source: &'a str) -> ClustersJson<'a> {
    let p = analysis.params();
    let counts = analysis.counts();
    ClustersJson {
        generator: concat!("sonarmap ", env!("CARGO_PKG_VERSION")),
        source,
        parameters: JsonParameters {
            threshold_cm: p.threshold_cm(),
            min_weight: p.min_weight(),
            method: p.method(),
            scope: analysis.scope(),
            min_neighbours: p.min_neighbours(),
            estimate: p.estimator(),
            threshold_rule: p.rule(),
            bridge: p.bridge(),
            beam_width_deg: p.beam_width_deg(),
        },
        range_calibration: None,
        vantage_points: analysis.vantages(),
        input: JsonInput {
            format: analysis.format().map(|f| f.to_string()),
            dialect: log.dialect.name(),
            lines: log.stats.lines,
            readings: log.stats.readings,
            no_echo: log.stats.no_echo,
            points: log.stats.points,
            bad_lines: log.stats.bad,
            sweeps: counts.sweeps,
            particles: counts.particles,
        },
        clusters_total: counts.clusters,
        clusters_shown: counts.shown,
        clusters: rows(analysis),
        bad_lines: log
            .bad_lines
            .iter()
            .map(|b| JsonBadLine { line: b.line, reason: b.reason.to_string(), raw: b.escaped() })
            .collect(),
    }
}

/// The JSON export's document, made by [`clusters_json`]. A plain struct, not a JSON value
/// built at run time: its fields keep their order without an ordered map, and the page's module
/// carries no JSON value type.
///
/// `V` is what `vantage_points` holds: the distinct poses (`&[Pose]`), or, when the poses were
/// estimated from the sweeps, each stop's estimate ([`ClustersJson::with_vantage_points`]).
#[derive(Debug, serde::Serialize)]
pub struct ClustersJson<'a, V = &'a [crate::pose::Pose]> {
    /// The tool and its version.
    pub generator: &'static str,
    /// The source's name.
    pub source: &'a str,
    /// Every parameter of the clustering.
    pub parameters: JsonParameters,
    /// The decoder's range calibration, when one was in force (the caller sets it: the
    /// analysis does not know how its source was decoded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_calibration: Option<crate::decode::RangeCalibration>,
    /// Where each vantage point stood.
    pub vantage_points: V,
    /// What the source held.
    pub input: JsonInput<'a>,
    /// Clusters found, shown or not.
    pub clusters_total: usize,
    /// Clusters at or above the minimum weight.
    pub clusters_shown: usize,
    /// The shown clusters.
    pub clusters: Vec<ClusterRow>,
    /// The source's bad lines, with their bytes escaped.
    pub bad_lines: Vec<JsonBadLine>,
}

impl<'a, V> ClustersJson<'a, V> {
    /// The same document with other `vantage_points`.
    pub fn with_vantage_points<W>(self, vantage_points: W) -> ClustersJson<'a, W> {
        ClustersJson {
            generator: self.generator,
            source: self.source,
            parameters: self.parameters,
            range_calibration: self.range_calibration,
            vantage_points,
            input: self.input,
            clusters_total: self.clusters_total,
            clusters_shown: self.clusters_shown,
            clusters: self.clusters,
            bad_lines: self.bad_lines,
        }
    }
}

/// The `parameters` of [`ClustersJson`].
#[derive(Debug, serde::Serialize)]
pub struct JsonParameters {
    /// The join threshold, cm.
    pub threshold_cm: f64,
    /// The minimum weight of a shown cluster.
    pub min_weight: u32,
    /// The clustering method.
    pub method: crate::cluster::Method,
    /// Which sweeps were clustered together.
    pub scope: crate::analysis::Scope,
    /// Linkage's density rule (1 = plain single linkage).
    pub min_neighbours: u32,
    /// Where each cluster's object is placed.
    pub estimate: crate::cluster::Estimator,
    /// Which threshold joined neighbours (the sweep method's).
    pub threshold_rule: crate::cluster::ThresholdRule,
    /// How many particles breaking a chain the sweep method could set aside.
    pub bridge: u32,
    /// The beam width the beam estimate assumed, degrees.
    pub beam_width_deg: f64,
}

/// The `input` of [`ClustersJson`]: the decoder's counts.
#[derive(Debug, serde::Serialize)]
pub struct JsonInput<'a> {
    /// Polar readings or Cartesian points (none for an empty source).
    pub format: Option<String>,
    /// The dialect decoded (the one detected, under `auto`).
    pub dialect: &'a str,
    /// Records (lines) read.
    pub lines: u64,
    /// Polar readings, with or without an echo.
    pub readings: u64,
    /// Polar readings without an echo.
    pub no_echo: u64,
    /// Cartesian points.
    pub points: u64,
    /// Rejected records.
    pub bad_lines: u64,
    /// Sweeps analysed.
    pub sweeps: usize,
    /// Particles (readings with an echo, and points) clustered.
    pub particles: usize,
}

/// One of [`ClustersJson`]'s bad lines.
#[derive(Debug, serde::Serialize)]
pub struct JsonBadLine {
    /// Its 1-based line number.
    pub line: u64,
    /// Why it was rejected.
    pub reason: String,
    /// Its bytes, escaped as text.
    pub raw: String,
}

/// One line saying what produced an export: the tool, the source and every parameter.
pub fn provenance(analysis: &Analysis, source: &str) -> String {
    provenance_with(analysis, source, crate::decode::RangeCalibration::default())
}

/// Like [`provenance`], with the decoder's range calibration (named when one is in force), and
/// the sweep method's threshold rule, bridge and beam width when they are not the paper's.
pub fn provenance_with(analysis: &Analysis, source: &str, range: crate::decode::RangeCalibration) -> String {
    let p = analysis.params();
    let scope = match analysis.scope() {
        crate::analysis::Scope::PerSweep => "per sweep".to_string(),
        crate::analysis::Scope::All => "all sweeps together".to_string(),
        crate::analysis::Scope::Range { first, last } => format!("sweeps {first}-{last} together"),
    };
    let mut line = format!(
        "sonarmap {} · source: {} · threshold {} cm · minimum weight {} · method {} · minimum neighbours {} · estimate {} · {scope}",
        env!("CARGO_PKG_VERSION"),
        source.replace(['\n', '\r'], " "),
        fmt_num(p.threshold_cm(), 3),
        p.min_weight(),
        p.method(),
        p.min_neighbours(),
        p.estimator()
    );
    if p.rule() != crate::cluster::ThresholdRule::Fixed {
        line.push_str(&format!(" · threshold rule {}", p.rule()));
    }
    if p.bridge() > 0 {
        line.push_str(&format!(" · bridge {}", p.bridge()));
    }
    if p.estimator() == crate::cluster::Estimator::Beam {
        line.push_str(&format!(" · beam width {}°", fmt_num(p.beam_width_deg(), 3)));
    }
    if !range.is_identity() {
        line.push_str(&format!(" · range scale {} offset {} cm", fmt_num(range.scale, 6), fmt_num(range.offset_cm, 3)));
    }
    line
}

/// The particles CSV header.
pub const PARTICLES_HEADER: &str = "sweep,particle,x_cm,y_cm,range_cm,bearing_deg,line,vantage,cluster,shown";

/// Every particle with its cluster id (and whether that cluster is shown): [`PARTICLES_HEADER`]
/// first, so pandas, R's `read.csv` and a spreadsheet open it with no options (the parameters
/// and the source are in the JSON export, [`clusters_json`]).
pub fn particles_csv(analysis: &Analysis, log: &Log) -> String {
    let mut out = format!("{PARTICLES_HEADER}\n");
    // Particles are numbered from 1 across the groups, in reading order.
    let mut number = 0usize;
    for g in analysis.groups() {
        let mut cluster_of = vec![(0u32, false); g.particles.len()];
        for c in &g.clusters {
            for &m in &c.members {
                cluster_of[m as usize] = (c.id, c.shown);
            }
        }
        for (p, (id, shown)) in g.particles.iter().zip(cluster_of) {
            number += 1;
            let from = log.source_of(p);
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{id},{}\n",
                g.sweep,
                number,
                fmt_num(p.pos().x, 3),
                fmt_num(p.pos().y, 3),
                fmt_num(from.range_cm, 3),
                fmt_num(from.bearing_deg, 3),
                from.line,
                analysis.vantage_of(p) + 1,
                u8::from(shown)
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Scope;
    use crate::cluster::Params;

    #[test]
    fn csv_has_the_contract_header_and_rows() {
        let log = Log::from_bytes(b"0,50\n1,50\n2,50\n90,20\n");
        let a =
            Analysis::new(&log, Scope::PerSweep, Params::default().with_min_weight(2).expect("valid")).expect("valid");
        let csv = clusters_csv(&a);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(lines.len(), 2, "{csv}");
        assert!(lines[1].starts_with("1,1,49.987,0.873,49.995,1,"), "{}", lines[1]);
        assert!(lines[1].ends_with(",3,0.873"), "{}", lines[1]);
    }

    #[test]
    fn particles_csv_lists_every_particle_with_its_cluster() {
        let log = Log::from_bytes(b"0,50\n1,50\n2,0\n90,20\n");
        let a =
            Analysis::new(&log, Scope::PerSweep, Params::default().with_min_weight(2).expect("valid")).expect("valid");
        let csv = particles_csv(&a, &log);
        let lines: Vec<&str> = csv.lines().collect();
        // The header first (issue 17: a `#` provenance line was read as the header by pandas
        // and csv.DictReader; the provenance is in the JSON export).
        assert_eq!(lines[0], PARTICLES_HEADER);
        assert_eq!(lines.len(), 4);
        assert!(lines[1].ends_with(",1,1,1"), "{}", lines[1]);
        assert!(lines[3].ends_with(",4,1,2,0"), "{}", lines[3]);
        assert!(lines.iter().all(|l| !l.starts_with('#')));
    }

    #[test]
    fn json_records_parameters_and_bad_lines() {
        let log = Log::from_bytes(b"0,50\nbad\n1,50\n");
        let a = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid");
        let text = serde_json::to_string_pretty(&clusters_json(&a, &log, "x.txt")).expect("serializes");
        // The page writes it with core::pretty: the same bytes.
        assert_eq!(crate::pretty::to_string_pretty(&clusters_json(&a, &log, "x.txt")).as_deref(), Some(&*text));
        let demo = Log::from_bytes(crate::demo::DEMO_SWEEP.as_bytes());
        let d = Analysis::new(&demo, Scope::PerSweep, Params::default()).expect("valid");
        let mut doc = clusters_json(&d, &demo, "demo");
        doc.range_calibration = Some(crate::decode::RangeCalibration { scale: 1.02, offset_cm: -0.5 });
        assert_eq!(crate::pretty::to_string_pretty(&doc), serde_json::to_string_pretty(&doc).ok());
        let j: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        // The fields in the documented order.
        let at = |key: &str| text.find(&format!("\"{key}\"")).expect(key);
        let order = ["generator", "source", "parameters", "vantage_points", "input", "clusters_total"];
        assert!(order.windows(2).all(|w| at(w[0]) < at(w[1])), "{text}");
        let list = |key: &str| text.find(&format!("\"{key}\": [")).expect(key);
        assert!(at("clusters_shown") < list("clusters") && list("clusters") < list("bad_lines"), "{text}");
        assert_eq!(j["parameters"]["method"], "sweep");
        assert_eq!(j["parameters"]["threshold_cm"], 10.0);
        assert_eq!(j["source"], "x.txt");
        assert_eq!(j["bad_lines"][0]["line"], 2);
        assert_eq!(j["clusters"][0]["weight"], 2);
        assert_eq!(j["clusters"][0]["sweep"], 1);
    }
}
