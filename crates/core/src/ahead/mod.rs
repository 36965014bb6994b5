//! Sweeps clustered where a file is decoded (the page's worker), ahead of the page.
//!
//! A large file is decoded in a Web Worker; the page only appends the decoded readings. So that
//! the page does not cluster either, the worker runs a [`ClusterAhead`] beside its decoder: it
//! keeps a window of the readings from the sweep still open onwards (never the whole log, so
//! the worker's memory stays a slice's), splits and clusters the window exactly as
//! [`Analysis`] does sweep by sweep, and hands over each finished sweep whole — particles,
//! no-echo bearings, pose and clusters — as [`ClusteredSweeps`]. The page appends them to its
//! analysis instead of building them again ([`Analysis::append_ahead`], after checking that they
//! were made with its parameters and continue its sweeps), so it neither places particles nor
//! clusters while a file loads.
//!
//! Why the window gives the page's result: sweeps are split from the open sweep's first
//! reading on in both, with the same sweep marks and the pose in effect there, and a sweep's
//! clusters depend only on its own particles and pose.

mod wire;

pub use wire::{ClusteredSweeps, WireError};

use crate::analysis::{Analysis, Scope, SweepLabel};
use crate::batch::{Batch, BatchError};
use crate::cluster::Params;
use crate::decode::Format;
use crate::log::Log;

/// Clusters a file's sweeps as its batches are decoded; see the module docs.
#[derive(Debug)]
pub struct ClusterAhead {
    /// The readings from the open sweep's first reading on, with their marks and poses.
    window: Log,
    /// The log-wide index of the window's first sweep.
    first_sweep: usize,
    /// The log-wide index of the window's first reading.
    first_reading: usize,
    params: Params,
    ready: ClusteredSweeps,
}

impl ClusterAhead {
    /// Clusters with `params`.
    pub fn new(params: Params) -> Self {
        ClusterAhead {
            window: Log::default(),
            first_sweep: 0,
            first_reading: 0,
            params,
            ready: ClusteredSweeps { params, sweeps: Vec::new() },
        }
    }

    /// Adds an encoded batch (what the worker posts to the page, read the page's way: runs of
    /// readings appended whole) and clusters the sweeps it finished.
    pub fn absorb_encoded(&mut self, bytes: &[u8]) -> Result<(), BatchError> {
        self.window.absorb_encoded(&mut Batch::decoding(bytes)?)?;
        self.cluster(false);
        Ok(())
    }

    /// The file has ended: the open sweep is finished too.
    pub fn finish(&mut self) {
        self.cluster(true);
    }

    /// The sweeps clustered since the last call.
    pub fn take(&mut self) -> ClusteredSweeps {
        ClusteredSweeps { params: self.params, sweeps: std::mem::take(&mut self.ready.sweeps) }
    }

    fn cluster(&mut self, all: bool) {
        // Points (`x,y`) are clustered all together, by the page, once the file is in.
        if self.window.format == Some(Format::Cartesian) {
            self.window.points = Default::default();
            return;
        }
        // Parameters that cannot cluster these sweeps (none can fail per sweep) send nothing;
        // the page then clusters, and says why, as it would have anyway.
        let Ok(analysis) = Analysis::new(&self.window, Scope::PerSweep, self.params) else { return };
        let mut groups = analysis.into_groups();
        let open = if all { None } else { groups.pop() };
        let finished = groups.len();
        for (k, mut g) in groups.into_iter().enumerate() {
            // Numbered log-wide, as the page's own analysis numbers them.
            let sweep = self.first_sweep + k;
            g.sweep = SweepLabel::Index(sweep);
            g.first_reading += self.first_reading;
            for p in &mut g.particles {
                p.sweep = sweep as u32;
                p.reading += self.first_reading as u32;
            }
            self.ready.sweeps.push(g);
        }
        self.first_sweep += finished;
        match open {
            Some(g) => self.rebase(g.first_reading),
            None if all => self.rebase(self.window.readings.len()),
            None => {}
        }
    }

    /// Keeps only the readings from `at` on, with the marks after it and the pose in effect.
    fn rebase(&mut self, at: usize) {
        if at == 0 {
            return;
        }
        self.first_reading += at;
        let old = std::mem::take(&mut self.window);
        let mut w = Log::default();
        w.format = old.format;
        w.dialect = old.dialect;
        for i in at..old.readings.len() {
            w.readings.push(old.readings.get(i));
        }
        w.sweep_marks = old.sweep_marks.iter().filter(|&&m| m > at).map(|m| m - at).collect();
        if let Some(&(_, pose)) = old.poses.iter().rev().find(|(t, _)| *t <= at) {
            w.poses.push((0, pose));
        }
        w.poses.extend(old.poses.iter().filter(|(t, _)| *t > at).map(|&(t, p)| (t - at, p)));
        self.window = w;
    }

    /// Readings held in the window (a sweep and a batch at most).
    pub fn window_len(&self) -> usize {
        self.window.readings.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Group;
    use crate::loader::Loader;

    /// A log with uneven sweeps, no-echo readings, a sweep-end marker and poses mid-file.
    fn text(sweeps: usize) -> String {
        let mut t = String::new();
        for s in 0..sweeps {
            if s % 4 == 2 {
                t += &format!("#pose {},{},{}\n", s * 10, -(s as i64), s * 3);
            }
            let (from, to, step) = if s % 2 == 0 { (0, 180, 1) } else { (180, 0, -1) };
            let mut a: i64 = from;
            while a != to + step {
                let r = match a % 37 {
                    0..=3 => 0,
                    k => 40 + (k * 7 + s as i64) % 90,
                };
                t += &format!("{a},{r}\n");
                a += step;
            }
            if s == 5 {
                t += "#sweep\n";
            }
        }
        t
    }

    /// Clusters `bytes` ahead, sliced at `cuts`, and what the page's own analysis gives.
    fn both(bytes: &[u8], cuts: &[usize], params: Params) -> (Vec<Group>, Analysis) {
        let mut loader = Loader::new(Default::default());
        let mut ahead = ClusterAhead::new(params);
        let mut sweeps = Vec::new();
        let mut at = 0;
        for &cut in cuts.iter().chain([bytes.len()].iter()) {
            let cut = cut.clamp(at, bytes.len());
            loader.push(&bytes[at..cut]).expect("text");
            ahead.absorb_encoded(&loader.take_batch().encode()).expect("own batch");
            sweeps.extend(ahead.take().sweeps);
            at = cut;
        }
        loader.finish().expect("text");
        ahead.absorb_encoded(&loader.take_batch().encode()).expect("own batch");
        ahead.finish();
        sweeps.extend(ahead.take().sweeps);
        let whole = Analysis::new(&Log::from_bytes(bytes), Scope::PerSweep, params).expect("clusters");
        (sweeps, whole)
    }

    /// Every field of two groups, the same (a sweep crossed whole equals the page's own).
    fn same(a: &[Group], b: &[Group]) -> Result<(), String> {
        if a.len() != b.len() {
            return Err(format!("{} sweeps against {}", a.len(), b.len()));
        }
        for (g, h) in a.iter().zip(b) {
            let key = |g: &Group| (g.sweep, g.readings, g.first_reading, g.pose);
            if key(g) != key(h) || g.particles != h.particles || g.no_echo_bearings != h.no_echo_bearings {
                return Err(format!("sweep {:?}: {:?} against {:?}", g.sweep, key(g), key(h)));
            }
            if g.clusters != h.clusters {
                return Err(format!("sweep {:?}: other clusters", g.sweep));
            }
        }
        Ok(())
    }

    #[test]
    fn every_sweep_is_made_once_as_the_whole_log_makes_it() {
        let t = text(12);
        let params = Params::default().with_threshold(6.0).expect("valid");
        let (sweeps, whole) = both(t.as_bytes(), &[1000, 1001, 7000, 20_000], params);
        same(&sweeps, whole.groups()).expect("the whole log's sweeps");
    }

    /// The page's side: a log filled batch by batch, appending the worker's sweeps (refreshing
    /// itself where they are refused, and for its first `own` batches), then refreshed once
    /// as the load's end does.
    fn page(bytes: &[u8], slice: usize, page_params: Params, worker_params: Params, own: usize) -> (Analysis, usize) {
        let mut loader = Loader::new(Default::default());
        let mut ahead = ClusterAhead::new(worker_params);
        let mut log = Log::default();
        let mut analysis = Analysis::new(&log, Scope::PerSweep, page_params).expect("empty");
        let mut taken = 0;
        let parts: Vec<&[u8]> = bytes.chunks(slice).collect();
        for (i, part) in parts.iter().enumerate() {
            loader.push(part).expect("text");
            if i + 1 == parts.len() {
                loader.finish().expect("text");
            }
            let batch = loader.take_batch();
            ahead.absorb_encoded(&batch.encode()).expect("own batch");
            if i + 1 == parts.len() {
                ahead.finish();
            }
            log.absorb(batch);
            let sweeps = ahead.take();
            match (i >= own).then(|| analysis.append_ahead(&log, sweeps.params, sweeps.sweeps)).flatten() {
                Some(n) => taken += n,
                None => analysis.refresh(&log),
            }
        }
        analysis.refresh(&log);
        (analysis, taken)
    }

    #[test]
    fn the_page_takes_every_sweep_and_ends_with_its_own_result() {
        let t = text(30);
        let params = Params::default().with_threshold(6.0).expect("valid");
        let whole = Analysis::new(&Log::from_bytes(t.as_bytes()), Scope::PerSweep, params).expect("clusters");
        let (a, taken) = page(t.as_bytes(), 3000, params, params, 0);
        same(a.groups(), whole.groups()).expect("the page's sweeps");
        assert_eq!(taken, whole.groups().len(), "every sweep was the worker's");
        assert_eq!(
            (a.vantages(), a.reach_cm(), a.sweep_count()),
            (whole.vantages(), whole.reach_cm(), whole.sweep_count())
        );
        // The page refreshed itself first (its last sweep still open): the worker's finished
        // one replaces it.
        let (b, later) = page(t.as_bytes(), 3000, params, params, 3);
        same(b.groups(), whole.groups()).expect("the page's sweeps");
        assert!(later > 0 && later < taken, "{later}");
        // Sweeps made with other parameters are not taken: the page clusters itself.
        let other = params.with_threshold(9.0).expect("valid");
        let (c, none) = page(t.as_bytes(), 3000, params, other, 0);
        assert_eq!(none, 0);
        same(c.groups(), whole.groups()).expect("the page's own sweeps");
    }

    #[test]
    fn sweeps_that_do_not_continue_the_page_are_refused() {
        let t = text(10);
        let params = Params::default();
        let (sweeps, _) = both(t.as_bytes(), &[], params);
        let log = Log::from_bytes(t.as_bytes());
        let fresh = || Analysis::new(&Log::default(), Scope::PerSweep, params).expect("empty");
        let offer = |sweeps: Vec<Group>| fresh().append_ahead(&log, params, sweeps);
        assert_eq!(offer(sweeps.clone()), Some(sweeps.len()));
        assert_eq!(offer(sweeps[1..].to_vec()), None, "a sweep skipped");
        let mut moved = sweeps.clone();
        moved[3].particles[0].reading += 1000;
        assert_eq!(offer(moved), None, "a particle of another sweep's reading");
        let mut posed = sweeps.clone();
        posed[2].pose.x += 1.0;
        assert_eq!(offer(posed), None, "another pose");
        let mut members = sweeps.clone();
        members[0].clusters[0].members.pop();
        assert_eq!(offer(members), None, "a particle in no cluster");
        let short = Log::from_bytes(&t.as_bytes()[..t.len() / 2]);
        assert_eq!(fresh().append_ahead(&short, params, sweeps), None, "readings the page lacks");
    }

    #[test]
    fn the_window_holds_a_slice_not_the_file() {
        let t = text(40);
        let mut loader = Loader::new(Default::default());
        let mut ahead = ClusterAhead::new(Params::default());
        let mut most = 0;
        for part in t.as_bytes().chunks(4096) {
            loader.push(part).expect("text");
            ahead.absorb_encoded(&loader.take_batch().encode()).expect("own batch");
            most = most.max(ahead.window_len());
        }
        assert!(most < 181 + 4096 / 4, "{most} readings held");
    }

    #[test]
    fn points_are_left_to_the_page() {
        let (sweeps, _) =
            both(b"x,y\n1,2\n3,4\n", &[5], Params::default().with_method(crate::cluster::Method::Linkage));
        assert!(sweeps.is_empty());
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
            #[test]
            fn any_slicing_gives_the_whole_logs_clusters(mut cuts in proptest::collection::vec(0usize..30_000, 0..8),
                                                          linkage in any::<bool>()) {
                cuts.sort_unstable();
                let t = text(14);
                let mut params = Params::default().with_threshold(8.0).expect("valid");
                if linkage {
                    params = params.with_method(crate::cluster::Method::Linkage);
                }
                let (sweeps, whole) = both(t.as_bytes(), &cuts, params);
                prop_assert_eq!(same(&sweeps, whole.groups()), Ok(()));
            }
        }
    }
}
