//! The timeline over the source's sweeps (its place, accumulating a range of sweeps in the
//! world frame, poses set by hand) and explain mode's steps through one sweep. All of it names
//! this source's sweeps, so it goes with the source when another replaces it.

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::pose::PoseSpan;
use sonarmap_core::reading::Particle;
use sonarmap_render as render;

use super::{Session, SessionError};

impl Session {
    /// How many sweeps the source has had (a live source's window forgot the first ones:
    /// [`Self::first_kept_sweep`]).
    pub fn sweep_count(&self) -> usize {
        // Kept by the analysis: the timeline asks on every frame.
        self.analysis.sweep_count()
    }

    /// Puts the timeline at sweep `sweep` (1-based; `None` follows the newest), clamped to
    /// the sweeps kept.
    pub fn set_cursor(&mut self, sweep: Option<usize>) {
        let first = self.first_kept_sweep();
        self.focus.cursor = sweep.map(|s| s.min(self.sweep_count()).max(first) - 1);
    }

    /// The timeline's sweep, 1-based (`None`: the newest).
    pub fn cursor(&self) -> Option<usize> {
        self.focus.cursor.map(|c| c + 1)
    }

    /// When sweep `sweep` (1-based) began, ms since the stream began, if the log has times.
    pub fn sweep_time_ms(&self, sweep: usize) -> Option<f64> {
        let log = self.source.log();
        let r = log.sweeps_from(0).into_iter().nth(sweep.checked_sub(1 + log.first_sweep())?)?;
        log.readings.get(r.start).t_ms()
    }

    /// Re-analyses with `scope` and `spans`, with the parameters the preferences give for them.
    pub(super) fn reanalyse(&mut self, scope: Scope, spans: Vec<PoseSpan>) -> Result<(), SessionError> {
        let params = self.prefs.effective(self.source.log().format, scope, self.source.default_persistence()).params;
        self.analysis = Analysis::with_poses(self.source.log(), scope, params, spans)?;
        Ok(())
    }

    /// Clusters sweeps `first..=last` (1-based) together in the world frame (`None`: sweep by
    /// sweep again). Only linkage clusters across sweeps: it is used meanwhile, and the chosen
    /// method returns with sweep by sweep ([`Self::overrides`]).
    pub fn set_accumulate(&mut self, range: Option<(usize, usize)>) -> Result<(), SessionError> {
        let scope = match range {
            None => Scope::PerSweep,
            Some((first, last)) => {
                let n = self.sweep_count().max(1);
                let (first, last) = (first.clamp(1, n), last.clamp(1, n));
                Scope::Range { first: first.min(last), last: first.max(last) }
            }
        };
        self.reanalyse(scope, self.analysis.spans().to_vec())?;
        if scope.accumulates() {
            self.focus.cursor = None;
        }
        Ok(())
    }

    /// Sets a pose for a range of sweeps (replacing any set for exactly that range).
    pub fn set_pose(&mut self, span: PoseSpan) -> Result<(), SessionError> {
        let mut spans: Vec<PoseSpan> =
            self.analysis.spans().iter().filter(|s| (s.first, s.last) != (span.first, span.last)).copied().collect();
        spans.push(span);
        self.reanalyse(self.analysis.scope(), spans)
    }

    /// Forgets the poses set by hand (the log's own pose records stay).
    pub fn clear_poses(&mut self) -> Result<(), SessionError> {
        self.reanalyse(self.analysis.scope(), Vec::new())
    }

    /// Explain mode: shows the sweep on show clustered up to `step` (clamped to its particles),
    /// or ends it (`None`). Returns the step shown.
    pub fn set_explain(&mut self, step: Option<usize>) -> Option<usize> {
        let n = self.explained_particles().len();
        self.focus.explain = step.filter(|_| n > 0).map(|s| s.min(n - 1));
        self.focus.explain
    }

    /// The particles explain mode steps through: the newest sweep on show.
    fn explained_particles(&self) -> &[Particle] {
        let layers = self.layers();
        render::visible_groups(&self.analysis, &layers).last().map_or(&[], |(g, _)| &g.particles[..])
    }

    /// Explain mode's words for the step shown, and "step k of n".
    pub fn explain_text(&self) -> Option<(String, String)> {
        let step = self.focus.explain?;
        let ps = self.explained_particles();
        let params = self.analysis.params();
        let steps = sonarmap_core::explain::steps(ps, &params, self.analysis.seen());
        let s = steps.get(step)?;
        Some((
            sonarmap_core::explain::describe(s, self.source.log(), ps),
            format!("Step {} of {}", step + 1, steps.len()),
        ))
    }
}
