//! Analysis of a decoded log: particles grouped by sweep (or all together), then clustered.
//!
//! Preparing the particle groups is separate from clustering them, so the page can re-cluster
//! at every slider movement without touching the log again. The CLI and the page both go
//! through [`Analysis`], which is what makes their results identical.

use std::fmt;

use crate::bearings::Bearings;
use crate::cluster::{self, Cluster, Method, Params, Seen};
use crate::decode::Format;
use crate::geometry::Point;
use crate::log::Log;
use crate::pose::{Pose, PoseSpan};
use crate::reading::Particle;

/// Which particles are clustered together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scope {
    /// Each sweep on its own (the paper's per-vantage view).
    #[default]
    PerSweep,
    /// Every particle of the log together, in the world frame (linkage only).
    All,
    /// The particles of sweeps `first..=last` (1-based) together, in the world frame.
    Range {
        /// First sweep, 1-based.
        first: usize,
        /// Last sweep, 1-based, inclusive.
        last: usize,
    },
}

impl Scope {
    /// True for the scopes that cluster several sweeps together.
    pub fn accumulates(self) -> bool {
        !matches!(self, Scope::PerSweep)
    }

    /// True for the scopes that can hold particles of more than one sweep, which only linkage
    /// can cluster (`--sweeps 5-5`, one sweep, is walked by the sweep method like any sweep).
    pub fn needs_linkage(self) -> bool {
        match self {
            Scope::PerSweep => false,
            Scope::All => true,
            Scope::Range { first, last } => first != last,
        }
    }
}

/// The sweep a group of clusters belongs to, as reported in exports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepLabel {
    /// The sweep with this 0-based index (shown 1-based).
    Index(usize),
    /// All sweeps together.
    All,
    /// Sweeps `first..=last` together (1-based, as shown).
    Range(usize, usize),
}

impl fmt::Display for SweepLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepLabel::Index(i) => write!(f, "{}", i + 1),
            SweepLabel::All => f.write_str("all"),
            SweepLabel::Range(a, b) => write!(f, "{a}-{b}"),
        }
    }
}

impl serde::Serialize for SweepLabel {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SweepLabel::Index(i) => s.serialize_u64(*i as u64 + 1),
            SweepLabel::All => s.serialize_str("all"),
            SweepLabel::Range(..) => s.serialize_str(&self.to_string()),
        }
    }
}

/// A combination of log, method and scope that cannot be analysed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AnalysisError {
    /// `--all` asks for order-free clustering of every sweep together.
    AllNeedsLinkage,
    /// Cartesian points carry no reading order for the sweep method to walk.
    CartesianNeedsLinkage,
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::AllNeedsLinkage => {
                f.write_str("clustering several sweeps together needs the linkage method (use --method linkage)")
            }
            AnalysisError::CartesianNeedsLinkage => f.write_str(
                "this file holds x,y points, which have no sweep order for the sweep method; \
                 use the linkage method (--method linkage)",
            ),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// One group of particles clustered together, and its clusters.
#[derive(Clone, Debug)]
pub struct Group {
    /// Which sweep(s) the group holds.
    pub sweep: SweepLabel,
    /// Readings in the group, with or without echo.
    pub readings: usize,
    /// The group's particles in reading order.
    pub particles: Vec<Particle>,
    /// World bearings (degrees, `f32`: enough to draw with) of the group's no-echo readings,
    /// drawn as ticks at the rim; stored as runs (a 100 MB log holds ten million).
    pub no_echo_bearings: Bearings,
    /// Where the rig stood (the first sweep's pose for an accumulated group).
    pub pose: Pose,
    /// Index of the group's first reading in the log (for incremental updates).
    pub first_reading: usize,
    /// The clusters, in id order (empty until clustered).
    pub clusters: Vec<Cluster>,
}

/// A log prepared for clustering, with the latest clustering result.
#[derive(Clone, Debug)]
pub struct Analysis {
    format: Option<Format>,
    scope: Scope,
    params: Params,
    groups: Vec<Group>,
    /// Poses set by hand for ranges of sweeps; they win over the log's pose records.
    spans: Vec<PoseSpan>,
    /// The distinct poses seen, in order ([`Self::vantage_of`] indexes this).
    vantages: Vec<Pose>,
    /// Where each vantage point stood (the positions of `vantages`).
    origins: Vec<Point>,
    /// The vantage point of each sweep, by sweep index.
    sweep_vantage: Vec<u32>,
    /// Sweeps in the log (before any accumulation merged them).
    sweeps: usize,
    /// The farthest particle's distance from the origin, cm (kept: maps fit it every frame).
    reach_cm: f64,
    /// The box of every particle with the origin, cm, `None` without particles (kept: a map
    /// fits it, and a 100 MB log's seven million particles took a long task to measure).
    bounds: Option<(Point, Point)>,
}

impl Analysis {
    /// Groups `log`'s particles by sweep (or all together) and clusters them with `params`.
    pub fn new(log: &Log, scope: Scope, params: Params) -> Result<Self, AnalysisError> {
        Self::with_poses(log, scope, params, Vec::new())
    }

    /// Like [`Self::new`], with poses set by hand for ranges of sweeps.
    pub fn with_poses(log: &Log, scope: Scope, params: Params, spans: Vec<PoseSpan>) -> Result<Self, AnalysisError> {
        let mut a = Self::prepared(log, scope, params, spans)?;
        a.recluster(params)?;
        Ok(a)
    }

    /// Like [`Self::with_poses`], but not clustered yet (every group's clusters are empty until
    /// [`Self::recluster`]): the groups hold their own particles, so a caller with a large log
    /// can let go of its readings before the clustering's working memory is taken (the CLI).
    pub fn prepared(log: &Log, scope: Scope, params: Params, spans: Vec<PoseSpan>) -> Result<Self, AnalysisError> {
        let mut a = Analysis {
            format: log.format,
            scope,
            params,
            groups: Vec::new(),
            spans,
            vantages: Vec::new(),
            origins: Vec::new(),
            sweep_vantage: Vec::new(),
            sweeps: 0,
            reach_cm: 0.0,
            bounds: None,
        };
        a.check(params)?;
        (a.groups, a.sweeps) = prepare(log, scope, &a.spans, &mut a.vantages, &mut a.sweep_vantage);
        a.origins = origins(&a.vantages);
        a.reach_cm = reach(&a.groups);
        a.bounds = widen(None, &a.groups);
        Ok(a)
    }

    /// The farthest particle's distance from the origin, cm (0 without particles).
    pub fn reach_cm(&self) -> f64 {
        self.reach_cm
    }

    /// The box holding every particle and the origin, cm; `None` without particles.
    pub fn bounds(&self) -> Option<(Point, Point)> {
        self.bounds
    }

    /// Sweeps in the log (however many are clustered together).
    pub fn sweep_count(&self) -> usize {
        self.sweeps
    }

    /// The poses set by hand.
    pub fn spans(&self) -> &[PoseSpan] {
        &self.spans
    }

    /// The distinct poses (vantage points) seen, indexed by [`Self::vantage_of`].
    pub fn vantages(&self) -> &[Pose] {
        &self.vantages
    }

    /// Which vantage point (an index of [`Self::vantages`]) particle `p` was seen from.
    pub fn vantage_of(&self, p: &Particle) -> u32 {
        self.seen().vantage(p)
    }

    /// Where the particles were seen from, for the clustering's estimates.
    pub fn seen(&self) -> Seen<'_> {
        Seen { by_sweep: &self.sweep_vantage, origins: &self.origins }
    }

    /// Brings the analysis up to date with `log`, which has grown since (a live rig): only the
    /// last sweep and the new ones are rebuilt and re-clustered; finished sweeps are kept.
    pub fn refresh(&mut self, log: &Log) {
        self.format = log.format;
        // Points without a reading order (a live x,y stream) can only be clustered by linkage.
        if self.format == Some(Format::Cartesian) && self.params.method() == Method::Sweep {
            self.params = self.params.with_method(Method::Linkage);
        }
        let incremental = self.scope == Scope::PerSweep && log.format != Some(Format::Cartesian);
        let Some(last) = self.groups.pop().filter(|_| incremental) else {
            self.vantages.clear();
            self.sweep_vantage.clear();
            (self.groups, self.sweeps) =
                prepare(log, self.scope, &self.spans, &mut self.vantages, &mut self.sweep_vantage);
            self.origins = origins(&self.vantages);
            self.reach_cm = reach(&self.groups);
            self.bounds = widen(None, &self.groups);
            let seen = Seen { by_sweep: &self.sweep_vantage, origins: &self.origins };
            for g in &mut self.groups {
                g.clusters = cluster::cluster_seen_from(&g.particles, &self.params, seen);
            }
            return;
        };
        let first_sweep = match last.sweep {
            SweepLabel::Index(i) => i,
            SweepLabel::All | SweepLabel::Range(..) => 0,
        };
        self.sweep_vantage.truncate(first_sweep);
        let fresh = polar_groups(
            log,
            last.first_reading,
            first_sweep,
            &self.spans,
            &mut self.vantages,
            &mut self.sweep_vantage,
        );
        self.origins = origins(&self.vantages);
        // The rebuilt last sweep holds every particle it held before, so the reach only grows.
        self.reach_cm = self.reach_cm.max(reach(&fresh));
        self.bounds = widen(self.bounds, &fresh);
        let seen = Seen { by_sweep: &self.sweep_vantage, origins: &self.origins };
        self.sweeps = first_sweep + fresh.len();
        for mut g in fresh {
            g.clusters = cluster::cluster_seen_from(&g.particles, &self.params, seen);
            self.groups.push(g);
        }
    }

    /// Forgets every sweep but the last `n` (at least one): a live source's window. Their
    /// particles and clusters go; the sweeps kept keep their labels, cluster ids and first
    /// readings, and [`Self::sweep_count`] and [`Self::reach_cm`] are still the whole stream's. Returns the first
    /// reading kept and its sweep, for the log to forget the rest
    /// ([`Log::forget_before`](crate::log::Log::forget_before)); `None` when nothing went (or
    /// for groups that are not one sweep each: accumulated, or `x,y` points).
    pub fn keep_last(&mut self, n: usize) -> Option<(usize, usize)> {
        let gone = self.groups.len().checked_sub(n.max(1)).filter(|&k| k > 0)?;
        if self.scope != Scope::PerSweep || self.format == Some(Format::Cartesian) {
            return None;
        }
        // The reach stays the farthest seen: the map keeps its scale as old sweeps go. (Turned
        // round and cut, not drained: less code in the page, for a few dozen groups a sweep.)
        self.groups.reverse();
        self.groups.truncate(self.groups.len() - gone);
        self.groups.reverse();
        let g = &self.groups[0];
        match g.sweep {
            SweepLabel::Index(sweep) => Some((g.first_reading, sweep)),
            SweepLabel::All | SweepLabel::Range(..) => None,
        }
    }

    /// The sweep (0-based, over the whole stream) of the first group: 0 unless
    /// [`Self::keep_last`] forgot some.
    pub fn first_sweep(&self) -> usize {
        match self.groups.first().map(|g| g.sweep) {
            Some(SweepLabel::Index(i)) => i,
            _ => 0,
        }
    }

    /// Appends sweeps made ahead with `params` (the page's worker, `crate::ahead`: particles,
    /// bearings, pose and clusters) to the analysis of a log being loaded, instead of building and clustering
    /// them again. They are taken only if made with these parameters, one sweep at a time with
    /// no hand-set poses, and they continue this analysis where `log` stands: each the next
    /// sweep, from the reading after the last one's (the page's own last sweep, still open when
    /// it was made, is replaced by the worker's finished one), with its pose, its particles its
    /// own readings' and its clusters fitting them. Returns how many were taken, or `None` (and
    /// nothing changed) when they do not fit: the caller then refreshes as it would have.
    pub fn append_ahead(&mut self, log: &Log, params: Params, sweeps: Vec<Group>) -> Option<usize> {
        if params != self.params
            || self.scope != Scope::PerSweep
            || !self.spans.is_empty()
            || log.format == Some(Format::Cartesian)
        {
            return None;
        }
        let Some(first) = sweeps.first() else { return Some(0) };
        let replaces = self.groups.last().is_some_and(|g| {
            g.sweep == SweepLabel::Index(self.groups.len() - 1)
                && g.sweep == first.sweep
                && g.first_reading == first.first_reading
        });
        let base = self.groups.len() - usize::from(replaces);
        let mut next =
            if replaces { first.first_reading } else { self.groups.last().map_or(0, |g| g.first_reading + g.readings) };
        for (k, g) in sweeps.iter().enumerate() {
            let sweep = base + k;
            let readings = next..next.checked_add(g.readings)?;
            let fits = g.sweep == SweepLabel::Index(sweep)
                && g.first_reading == next
                && readings.end <= log.readings.len()
                && g.pose == pose_in(log, next)
                && g.particles.len() <= g.readings
                && g.particles.iter().all(|p| readings.contains(&(p.reading as usize)) && p.sweep as usize == sweep)
                && g.clusters.iter().map(|c| c.members.len()).sum::<usize>() == g.particles.len()
                && g.clusters.iter().all(|c| c.weight == c.members.len())
                && g.clusters.iter().flat_map(|c| &c.members).all(|&m| (m as usize) < g.particles.len());
            if !fits {
                return None;
            }
            next = readings.end;
        }
        if replaces {
            self.groups.pop();
        }
        self.format = log.format;
        self.sweep_vantage.truncate(base);
        let known = self.vantages.len();
        for g in &sweeps {
            self.sweep_vantage.push(vantage_of(&mut self.vantages, g.pose));
        }
        if self.vantages.len() != known {
            self.origins = origins(&self.vantages);
        }
        self.reach_cm = self.reach_cm.max(reach(&sweeps));
        self.bounds = widen(self.bounds, &sweeps);
        let taken = sweeps.len();
        self.groups.extend(sweeps);
        self.sweeps = self.groups.len();
        Some(taken)
    }

    /// The groups, given up (a worker hands their clusters on).
    pub fn into_groups(self) -> Vec<Group> {
        self.groups
    }

    /// Re-clusters every group with new parameters. On error the previous result stays.
    pub fn recluster(&mut self, params: Params) -> Result<(), AnalysisError> {
        self.check(params)?;
        self.params = params;
        let seen = Seen { by_sweep: &self.sweep_vantage, origins: &self.origins };
        for g in &mut self.groups {
            g.clusters = cluster::cluster_seen_from(&g.particles, &params, seen);
        }
        Ok(())
    }

    fn check(&self, params: Params) -> Result<(), AnalysisError> {
        if params.method() == Method::Sweep {
            if self.scope.needs_linkage() {
                return Err(AnalysisError::AllNeedsLinkage);
            }
            if self.format == Some(Format::Cartesian) {
                return Err(AnalysisError::CartesianNeedsLinkage);
            }
        }
        Ok(())
    }

    /// The parameters of the current result.
    pub fn params(&self) -> Params {
        self.params
    }

    /// The scope the groups were made with.
    pub fn scope(&self) -> Scope {
        self.scope
    }

    /// The log's format.
    pub fn format(&self) -> Option<Format> {
        self.format
    }

    /// The groups with their clusters.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// Summary counts for status lines.
    pub fn counts(&self) -> Counts {
        let mut c = Counts { sweeps: 0, particles: 0, clusters: 0, shown: 0, shown_particles: 0 };
        c.sweeps = self.sweeps;
        for g in &self.groups {
            c.particles += g.particles.len();
            c.clusters += g.clusters.len();
            for cl in g.clusters.iter().filter(|cl| cl.shown) {
                c.shown += 1;
                c.shown_particles += cl.weight;
            }
        }
        c
    }
}

/// How much an analysis holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// Sweeps in the log.
    pub sweeps: usize,
    /// Particles in all groups.
    pub particles: usize,
    /// Clusters, shown or not.
    pub clusters: usize,
    /// Clusters at or above the minimum weight.
    pub shown: usize,
    /// Particles in shown clusters.
    pub shown_particles: usize,
}

/// Where each vantage point stood.
fn origins(vantages: &[Pose]) -> Vec<Point> {
    vantages.iter().map(|v| Point::new(v.x, v.y)).collect()
}

/// The farthest particle's distance from the origin among `groups`, cm.
fn reach(groups: &[Group]) -> f64 {
    // The root of the largest square (the root is monotone): one root, not one per particle.
    // A plain loop and comparison (a NaN never wins it): a flattened iterator folded with
    // `f64::max` took 45 instructions a particle.
    let mut far = 0.0f64;
    for g in groups {
        for p in &g.particles {
            let d = p.pos().x * p.pos().x + p.pos().y * p.pos().y;
            if d > far {
                far = d;
            }
        }
    }
    if far.is_finite() {
        far.sqrt()
    } else {
        groups.iter().flat_map(|g| g.particles.iter().map(|p| p.pos().range())).fold(0.0, f64::max)
    }
}

/// `bounds` widened by the particles of `groups` (from the origin when `None`): a plain
/// comparison, so a NaN never widens it.
fn widen(bounds: Option<(Point, Point)>, groups: &[Group]) -> Option<(Point, Point)> {
    if groups.iter().all(|g| g.particles.is_empty()) {
        return bounds;
    }
    let origin = Point::new(0.0, 0.0);
    let mut bx = bounds.unwrap_or((origin, origin));
    for p in groups.iter().flat_map(|g| &g.particles) {
        crate::geometry::widen_box(&mut bx, p.pos());
    }
    Some(bx)
}

fn prepare(
    log: &Log,
    scope: Scope,
    spans: &[PoseSpan],
    vantages: &mut Vec<Pose>,
    sweep_vantage: &mut Vec<u32>,
) -> (Vec<Group>, usize) {
    let mut groups: Vec<Group> = if log.format == Some(Format::Cartesian) {
        if vantages.is_empty() {
            vantages.push(Pose::ORIGIN);
        }
        sweep_vantage.push(0);
        let particles: Vec<Particle> = (0..log.points.len()).map(|i| Particle::new(log.points.get(i), i, 0)).collect();
        if particles.is_empty() {
            Vec::new()
        } else {
            vec![Group {
                sweep: SweepLabel::Index(0),
                readings: particles.len(),
                particles,
                no_echo_bearings: Bearings::new(),
                pose: Pose::ORIGIN,
                first_reading: 0,
                clusters: Vec::new(),
            }]
        }
    } else {
        polar_groups(log, log.readings.first(), log.first_sweep(), spans, vantages, sweep_vantage)
    };
    // Counted over the whole stream: a live source's window forgot the first ones.
    let sweeps = log.first_sweep() + groups.len();
    let (label, range) = match scope {
        Scope::PerSweep => return (groups, sweeps),
        Scope::All => (SweepLabel::All, 1..=usize::MAX),
        Scope::Range { first, last } => (SweepLabel::Range(first, last), first..=last),
    };
    let chosen: Vec<Group> =
        groups.drain(..).filter(|g| matches!(g.sweep, SweepLabel::Index(i) if range.contains(&(i + 1)))).collect();
    if chosen.is_empty() {
        return (Vec::new(), sweeps);
    }
    let readings = chosen.iter().map(|g| g.readings).sum();
    let no_echo_bearings = chosen.iter().flat_map(|g| g.no_echo_bearings.iter()).collect();
    let (pose, first_reading) = (chosen[0].pose, chosen[0].first_reading);
    // Moved, not copied, when there is one group (a point file); else appended at one size.
    let mut chosen = chosen.into_iter();
    let mut particles = chosen.next().map(|g| g.particles).unwrap_or_default();
    particles.reserve_exact(chosen.as_slice().iter().map(|g| g.particles.len()).sum());
    for g in chosen {
        particles.extend_from_slice(&g.particles);
    }
    (
        vec![Group { sweep: label, readings, particles, no_echo_bearings, pose, first_reading, clusters: Vec::new() }],
        sweeps,
    )
}

/// The pose of sweep `sweep` (0-based) starting at reading `first_reading`: a hand-set span
/// wins, else the last pose record before the sweep, else the origin.
fn pose_of(log: &Log, spans: &[PoseSpan], sweep: usize, first_reading: usize) -> Pose {
    if let Some(s) = spans.iter().rev().find(|s| (s.first..=s.last).contains(&(sweep + 1))) {
        return s.pose;
    }
    log.poses.iter().rev().find(|(at, _)| *at <= first_reading).map_or(Pose::ORIGIN, |(_, p)| *p)
}

/// The pose of a sweep starting at reading `first_reading` without hand-set poses: the last pose
/// record before it (a binary search: records are in reading order), else the origin.
fn pose_in(log: &Log, first_reading: usize) -> Pose {
    let before = log.poses.partition_point(|(at, _)| *at <= first_reading);
    before.checked_sub(1).map_or(Pose::ORIGIN, |k| log.poses[k].1)
}

/// The index of `pose` among the distinct poses, adding it when new.
fn vantage_of(vantages: &mut Vec<Pose>, pose: Pose) -> u32 {
    match vantages.iter().position(|v| *v == pose) {
        Some(i) => i as u32,
        None => {
            vantages.push(pose);
            (vantages.len() - 1) as u32
        }
    }
}

/// The sweeps of `log.readings[from..]`, numbered from `first_sweep`, placed in the world frame
/// by their poses; each sweep's vantage point is pushed onto `sweep_vantage`.
fn polar_groups(
    log: &Log,
    from: usize,
    first_sweep: usize,
    spans: &[PoseSpan],
    vantages: &mut Vec<Pose>,
    sweep_vantage: &mut Vec<u32>,
) -> Vec<Group> {
    let store = &log.readings;
    let mut no_echo = Vec::new();
    // Indexed by sweep over the whole stream: a live source's window forgot the first ones,
    // whose vantage points nothing asks for.
    sweep_vantage.resize(first_sweep, 0);
    log.sweeps_from(from)
        .into_iter()
        .enumerate()
        .map(|(k, readings)| {
            let sweep = first_sweep + k;
            let first_reading = readings.start;
            let pose = pose_of(log, spans, sweep, first_reading);
            sweep_vantage.push(vantage_of(vantages, pose));
            no_echo.clear();
            // Sized at once (readings with an echo): grown by doubling, a 100 MB log's 90,000
            // sweeps spent a tenth of their loading time reallocating.
            let mut particles = Vec::with_capacity(readings.clone().filter(|&i| store.has_echo(i)).count());
            // Angle and range only (a whole reading would look its line up too).
            for i in readings.clone() {
                let angle = store.angle_deg(i);
                match store.range_cm(i) {
                    Some(r) => particles.push(Particle::new(pose.to_world(Point::from_polar(r, angle)), i, sweep)),
                    None => no_echo.push((angle + pose.heading_deg) as f32),
                }
            }
            let mut no_echo_bearings = Bearings::new();
            no_echo_bearings.extend_from_slice(&no_echo);
            no_echo_bearings.shrink_to_fit();
            Group {
                sweep: SweepLabel::Index(sweep),
                readings: readings.len(),
                particles,
                no_echo_bearings,
                pose,
                first_reading,
                clusters: Vec::new(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const THERE_AND_BACK: &[u8] = b"angle,distance\n0,50\n1,50.5\n2,0\n3,50\n2,50\n1,20\n0,0\n";

    #[test]
    fn per_sweep_groups_follow_direction_changes() {
        let log = Log::from_bytes(THERE_AND_BACK);
        let a = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid");
        let g = a.groups();
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].readings, g[0].particles.len()), (4, 3));
        assert_eq!((g[1].readings, g[1].particles.len()), (3, 2));
        assert_eq!(g[1].sweep.to_string(), "2");
        assert_eq!(g[1].particles[0].reading, 4);
        assert_eq!(a.counts().sweeps, 2);
    }

    #[test]
    fn all_scope_needs_linkage_and_merges_sweeps() {
        let log = Log::from_bytes(THERE_AND_BACK);
        assert_eq!(Analysis::new(&log, Scope::All, Params::default()).unwrap_err(), AnalysisError::AllNeedsLinkage);
        let p = Params::default().with_method(Method::Linkage);
        let a = Analysis::new(&log, Scope::All, p).expect("valid");
        assert_eq!(a.groups().len(), 1);
        assert_eq!(a.groups()[0].sweep.to_string(), "all");
        assert_eq!(a.counts().particles, 5);
        assert_eq!(a.counts().sweeps, 2);
    }

    #[test]
    fn a_range_of_one_sweep_is_walked_by_the_sweep_method() {
        // Issue 17: `--sweeps 2-2` with the sweep method was refused as "several sweeps".
        let log = Log::from_bytes(THERE_AND_BACK);
        let one = Analysis::new(&log, Scope::Range { first: 2, last: 2 }, Params::default()).expect("one sweep");
        let each = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid");
        let centroids = |g: &Group| g.clusters.iter().map(|c| (c.centroid, c.weight)).collect::<Vec<_>>();
        assert_eq!(centroids(&one.groups()[0]), centroids(&each.groups()[1]));
        let two = Analysis::new(&log, Scope::Range { first: 1, last: 2 }, Params::default());
        assert_eq!(two.unwrap_err(), AnalysisError::AllNeedsLinkage);
        assert!(!Scope::PerSweep.needs_linkage() && Scope::All.needs_linkage());
    }

    #[test]
    fn cartesian_needs_linkage() {
        let log = Log::from_bytes(b"x,y\n0,0\n1,1\n50,50\n");
        assert_eq!(
            Analysis::new(&log, Scope::PerSweep, Params::default()).unwrap_err(),
            AnalysisError::CartesianNeedsLinkage
        );
        let a = Analysis::new(&log, Scope::PerSweep, Params::default().with_method(Method::Linkage)).expect("valid");
        assert_eq!(a.counts().clusters, 2);
    }

    /// Growing a log reading by reading and refreshing gives the same as analysing it whole.
    #[test]
    fn refresh_equals_a_full_analysis() {
        let text =
            b"#sonarmap-rig,1.0\n0,50\n1,50.5\n2,-\n3,50\n#sweep,1\n3,50\n2,50\n1,20\n0,0\n#sweep,2\n0,60\n1,61\n";
        let whole = Analysis::new(&Log::from_bytes(text), Scope::PerSweep, Params::default()).expect("valid");
        let mut decoder = crate::decode::Decoder::default();
        let mut log = Log::default();
        let mut live = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid");
        for chunk in text.chunks(3) {
            log.push(&mut decoder, chunk, None);
            live.refresh(&log);
        }
        log.finish(&mut decoder);
        live.refresh(&log);
        assert_eq!(live.groups().len(), 3);
        assert_eq!((live.bounds(), live.reach_cm()), (whole.bounds(), whole.reach_cm()));
        for (a, b) in live.groups().iter().zip(whole.groups()) {
            assert_eq!(a.particles, b.particles);
            assert_eq!(a.clusters, b.clusters);
            assert_eq!(a.no_echo_bearings, b.no_echo_bearings);
            assert_eq!(a.first_reading, b.first_reading);
        }
        assert_eq!(whole.groups()[0].no_echo_bearings.iter().collect::<Vec<_>>(), vec![2.0f32]);
    }

    /// Two vantage points see the same two objects: accumulated in the world frame, each object
    /// is one cluster seen from both poses, in the right place.
    #[test]
    fn poses_fuse_sweeps_into_one_world_frame() {
        use crate::geometry::Point;
        // World objects at (0, 100) and (60, 100). Rig A at the origin facing the world's way;
        // rig B at (100, 0) turned 90° (its 0° axis points along world +y).
        let objects = [Point::new(0.0, 100.0), Point::new(60.0, 100.0)];
        let mut text = String::from("#pose,0,0,0\n");
        let sweep = |text: &mut String, pose: Pose, up: bool| {
            let mut angles: Vec<i32> = (0..=180).collect();
            if !up {
                angles.reverse();
            }
            for a in angles {
                // The nearest object within 1° of the beam, in the rig frame.
                let (s, c) = crate::geometry::sin_cos_deg(-pose.heading_deg);
                let mut d = 0.0;
                for o in objects {
                    let (dx, dy) = (o.x - pose.x, o.y - pose.y);
                    let local = Point::new(c * dx - s * dy, s * dx + c * dy);
                    if (local.bearing_deg() - a as f64).abs() < 1.0 {
                        d = (local.range() * 10.0).round() / 10.0;
                    }
                }
                text.push_str(&format!("{a},{d}\n"));
            }
        };
        sweep(&mut text, Pose::ORIGIN, true);
        let b = Pose { x: 100.0, y: 0.0, heading_deg: 90.0 };
        text.push_str("#pose,100,0,90\n");
        sweep(&mut text, b, false);
        let log = Log::from_bytes(text.as_bytes());
        assert_eq!(log.poses.len(), 2);
        let p = Params::new(5.0, 1, Method::Linkage).expect("valid");
        let a = Analysis::new(&log, Scope::All, p).expect("valid");
        assert_eq!(a.vantages().len(), 2);
        let cl = &a.groups()[0].clusters;
        assert_eq!(cl.len(), 2, "{cl:?}");
        for c in cl {
            assert_eq!((c.sweeps, c.vantage_points), (2, 2));
            assert!(objects.iter().any(|o| o.distance(c.centroid) < 2.0), "{:?}", c.centroid);
        }
        // A hand-set pose wins: put sweep 2 at the origin and the objects no longer coincide.
        let spans = vec![PoseSpan { first: 2, last: 2, pose: Pose::ORIGIN }];
        let wrong = Analysis::with_poses(&log, Scope::All, p, spans).expect("valid");
        assert!(wrong.groups()[0].clusters.iter().all(|c| c.vantage_points == 1));
        // A range of one sweep is that sweep alone.
        let one = Analysis::new(&log, Scope::Range { first: 2, last: 2 }, p).expect("valid");
        assert_eq!(one.groups()[0].sweep.to_string(), "2-2");
        assert!(one.groups()[0].clusters.iter().all(|c| c.sweeps == 1));
    }

    #[test]
    fn recluster_keeps_previous_result_on_error() {
        let log = Log::from_bytes(THERE_AND_BACK);
        let mut a = Analysis::new(&log, Scope::All, Params::default().with_method(Method::Linkage)).expect("valid");
        let before = a.counts();
        assert!(a.recluster(Params::default()).is_err());
        assert_eq!(a.counts(), before);
        assert_eq!(a.params().method(), Method::Linkage);
    }
}
