//! What the page shows: one source, its analysis, and the values of the controls.
//!
//! Pure state with no browser types, so every rule of the page (what a slider does, what the
//! status line says, which rows the table lists) is tested natively and shared with the CLI.
//! The web shell only forwards events here and draws what this holds.

use std::fmt;

use tiny_skia::Pixmap;

use std::collections::VecDeque;

use sonarmap_core::analysis::{Analysis, AnalysisError, Scope};
use sonarmap_core::cluster::{Method, ParamError, Params};
use sonarmap_core::decode::{BadLine, Decoder, DecoderConfig, Dialect, Format};
use sonarmap_core::demo;
use sonarmap_core::export::ClusterRow;
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::recording::{Recording, RecordingError};
use sonarmap_render::{self as render, Layers, Persistence, View};

/// Why a session could not be opened or changed.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A control value out of range.
    Param(ParamError),
    /// A method that does not suit the data.
    Analysis(AnalysisError),
    /// The source held no reading or point.
    Empty { source: String, bad_lines: u64 },
    /// A sonarmap recording that cannot be read.
    Recording(RecordingError),
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SessionError::Param(e) => e.fmt(f),
            SessionError::Analysis(e) => e.fmt(f),
            SessionError::Empty { source, bad_lines: 0 } => {
                write!(
                    f,
                    "{source} holds no readings (expected lines like `90,42.5`: angle in degrees, distance in cm)"
                )
            }
            SessionError::Recording(e) => e.fmt(f),
            SessionError::Empty { source, bad_lines } => write!(
                f,
                "{source} holds no readings: all {bad_lines} data lines were bad \
                 (expected lines like `90,42.5`: angle in degrees, distance in cm)"
            ),
        }
    }
}

impl std::error::Error for SessionError {}

impl From<ParamError> for SessionError {
    fn from(e: ParamError) -> Self {
        SessionError::Param(e)
    }
}

impl From<AnalysisError> for SessionError {
    fn from(e: AnalysisError) -> Self {
        SessionError::Analysis(e)
    }
}

/// The Threshold control's range in the page, cm (the core accepts any positive threshold).
pub const THRESHOLD_CONTROL: (f64, f64) = (1.0, 100.0);
/// The Minimum weight control's range in the page.
pub const MIN_WEIGHT_CONTROL: (u64, u64) = (1, 50);

/// Checks a number typed into the Threshold control.
pub fn threshold_from_control(value: f64) -> Result<f64, String> {
    let (lo, hi) = THRESHOLD_CONTROL;
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(format!("Threshold: enter a distance from {lo} to {hi} cm"))
    }
}

/// Checks a number typed into the Minimum weight control.
pub fn min_weight_from_control(value: f64) -> Result<u64, String> {
    let (lo, hi) = MIN_WEIGHT_CONTROL;
    if value.is_finite() && value.fract() == 0.0 && (lo as f64..=hi as f64).contains(&value) {
        Ok(value as u64)
    } else {
        Err(format!("Minimum weight: enter a whole number from {lo} to {hi}"))
    }
}

/// A live rig's stream: the decoder's state, the recording, and arrival times for rates.
#[derive(Clone, Debug)]
struct Live {
    decoder: Decoder,
    /// Arrival times (ms) of the readings of the last few seconds.
    recent: VecDeque<f64>,
    /// When the last byte arrived (ms).
    last_byte_ms: Option<f64>,
}

/// How long the reading rate looks back, ms.
const RATE_WINDOW_MS: f64 = 3000.0;

/// What the page says about a connected rig (the shell adds the port and baud rate).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RigStatus {
    /// The dialect in use (`auto` while still detecting).
    pub dialect: &'static str,
    /// Readings decoded.
    pub readings: u64,
    /// Readings per second over the last few seconds.
    pub readings_per_s: f64,
    /// Sweeps seen.
    pub sweeps: usize,
    /// Bad records.
    pub bad: u64,
    /// Readings without an echo (ticks at the rim, never particles).
    pub no_echo: u64,
    /// Partial first records dropped (one per connection; not counted as bad).
    pub partial: u64,
    /// Bytes received.
    pub bytes: usize,
    /// The firmware's hello line.
    pub hello: Option<String>,
}

impl RigStatus {
    /// The status line, e.g. "Arduino (2341:0043) · 115200 baud · 9.8 readings/s · 3 sweeps ·
    /// format sonarmap". `state` is "connected", "disconnected", … as the shell knows it.
    pub fn summary(&self, port: &str, baud: u32, state: &str) -> String {
        let mut s = format!(
            "{port} · {baud} baud · {state} · {:.1} readings/s · {} reading{} ({} no echo) · {} sweep{}",
            self.readings_per_s,
            self.readings,
            if self.readings == 1 { "" } else { "s" },
            self.no_echo,
            self.sweeps,
            if self.sweeps == 1 { "" } else { "s" },
        );
        if self.partial > 0 {
            s.push_str(&format!(
                " · {} partial start record{} dropped",
                self.partial,
                if self.partial == 1 { "" } else { "s" }
            ));
        }
        s.push_str(&format!(" · format {}", self.dialect));
        s
    }
}

/// Above this many particles a file opens showing its last ten sweeps, not all of them (each
/// particle and its detection line are drawn on every frame).
pub const FILE_ALL_SWEEPS_PARTICLES: usize = 20_000;

/// The page's state. See the module docs.
#[derive(Clone, Debug)]
pub struct Session {
    source: String,
    log: Log,
    analysis: Analysis,
    layers: Layers,
    /// Every byte received (live), or the recording the source was (uploaded).
    recording: Option<Recording>,
    live: Option<Live>,
    /// Made by [`Self::live`]: a rig's session (streaming or not).
    from_rig: bool,
    /// The user's zoom and pan.
    adjust: render::ViewAdjust,
    /// A simulated scene's true objects (empty for real data).
    truth: Vec<sonarmap_core::truth::TrueObject>,
    /// Whether they are drawn.
    show_truth: bool,
}

impl Session {
    /// The built-in demo sweep with default parameters.
    pub fn demo() -> Self {
        Session::open(demo::DEMO_NAME, demo::DEMO_SWEEP.as_bytes(), Params::default())
            .unwrap_or_else(|_| unreachable!("the embedded demo is tested to decode and cluster"))
    }

    /// Opens `bytes` (named `source`) with `params`: a text log in any dialect, or a sonarmap
    /// recording (replayed exactly). An `x,y` file switches to linkage, the only method that
    /// suits points without a reading order.
    pub fn open(source: &str, bytes: &[u8], params: Params) -> Result<Self, SessionError> {
        Self::open_with(source, bytes, params, DecoderConfig::default())
    }

    /// Like [`Self::open`] with decoder settings (ignored for a recording, which has its own).
    pub fn open_with(source: &str, bytes: &[u8], params: Params, config: DecoderConfig) -> Result<Self, SessionError> {
        let log = Log::from_source(bytes, config).map_err(SessionError::Recording)?;
        if log.is_empty() {
            return Err(SessionError::Empty { source: source.to_string(), bad_lines: log.stats.bad });
        }
        let recording = if Recording::is_recording(bytes) { Recording::parse(bytes).ok() } else { None };
        let params = if log.format == Some(Format::Cartesian) { params.with_method(Method::Linkage) } else { params };
        let analysis = Analysis::new(&log, Scope::PerSweep, params)?;
        Ok(Session {
            source: source.to_string(),
            log,
            analysis,
            layers: Layers::default(),
            recording,
            live: None,
            from_rig: false,
            adjust: render::ViewAdjust::default(),
            truth: Vec::new(),
            show_truth: true,
        })
    }

    /// An empty session for a file that is read elsewhere (the page's worker) and arrives in
    /// batches: see [`Self::absorb`] and [`Self::finish_loading`]. It ends up equal to
    /// [`Self::open_with`] on the whole file.
    pub fn loading(source: &str, params: Params) -> Self {
        let log = Log::default();
        let analysis = Analysis::new(&log, Scope::PerSweep, params)
            .unwrap_or_else(|_| unreachable!("an empty polar log suits every method"));
        Session {
            source: source.to_string(),
            log,
            analysis,
            layers: Layers::default(),
            recording: None,
            live: None,
            from_rig: false,
            adjust: render::ViewAdjust::default(),
            truth: Vec::new(),
            show_truth: true,
        }
    }

    /// Adds a batch of a file being loaded; returns the readings or points added. Sweeps are
    /// clustered as they complete, so the work is spread over the batches; `x,y` points,
    /// which linkage clusters all together, wait for [`Self::finish_loading`].
    ///
    /// `size_bytes`, the whole file's size, lets the first batch reserve room for all the
    /// readings at once (growing a vector of millions by doubling copies it, a long pause).
    pub fn absorb(&mut self, batch: sonarmap_core::batch::Batch, size_bytes: f64) -> usize {
        if self.log.readings.is_empty() && batch.bytes_read > 0 {
            let per_byte = batch.records.len() as f64 / batch.bytes_read as f64;
            let expected = (per_byte * size_bytes * 1.05) as usize;
            if batch.format != Some(Format::Cartesian) {
                // Only a hint: when that much memory is not to be had, the vector grows as usual.
                let _ = self.log.readings.try_reserve(expected);
            }
        }
        let added = self.log.absorb(batch);
        if added > 0 && self.log.format != Some(Format::Cartesian) {
            self.analysis.refresh(&self.log);
        }
        added
    }

    /// [`Self::absorb`] of an encoded batch, read straight into the log (what the page does);
    /// returns how many readings or points it added and how many bytes of the file are read.
    pub fn absorb_encoded(
        &mut self,
        bytes: &[u8],
        size_bytes: f64,
    ) -> Result<(usize, u64), sonarmap_core::batch::BatchError> {
        let mut decoding = sonarmap_core::batch::Batch::decoding(bytes)?;
        let header = &decoding.header;
        if self.log.readings.is_empty() && header.bytes_read > 0 && header.format != Some(Format::Cartesian) {
            let per_byte = decoding.count as f64 / header.bytes_read as f64;
            // Only a hint: when that much memory is not to be had, the vector grows as usual.
            let _ = self.log.readings.try_reserve((per_byte * size_bytes * 1.05) as usize);
        }
        let read = header.bytes_read;
        let added = self.log.absorb_encoded(&mut decoding)?;
        if added > 0 && self.log.format != Some(Format::Cartesian) {
            self.analysis.refresh(&self.log);
        }
        Ok((added, read))
    }

    /// The file being loaded has ended: the last sweep (or all points) is clustered. An empty
    /// file is the same error as [`Self::open_with`] gives.
    pub fn finish_loading(&mut self) -> Result<(), SessionError> {
        if self.log.is_empty() {
            return Err(SessionError::Empty { source: self.source.clone(), bad_lines: self.log.stats.bad });
        }
        self.analysis.refresh(&self.log);
        Ok(())
    }

    /// An empty session that a live rig will fill (see [`Self::push_bytes`]).
    pub fn live(source: &str, config: DecoderConfig, params: Params) -> Self {
        let config = DecoderConfig { live: true, ..config };
        let log = Log::default();
        let analysis = Analysis::new(&log, Scope::PerSweep, params)
            .unwrap_or_else(|_| unreachable!("an empty polar log suits every method"));
        let mut recording = Recording::new(config);
        recording.set_meta("source", source);
        Session {
            source: source.to_string(),
            log,
            analysis,
            layers: Layers { persistence: Persistence::Last(3), ..Layers::default() },
            recording: Some(recording),
            live: Some(Live { decoder: Decoder::new(config), recent: VecDeque::new(), last_byte_ms: None }),
            from_rig: true,
            adjust: render::ViewAdjust::default(),
            truth: Vec::new(),
            show_truth: true,
        }
    }

    /// True for a rig's session, streaming or disconnected (a reconnect resumes it).
    pub fn is_rig(&self) -> bool {
        self.from_rig
    }

    /// True while this session takes bytes from a rig.
    pub fn is_live(&self) -> bool {
        self.live.is_some()
    }

    /// Takes bytes that arrived from the rig at `t_ms` (ms since the port opened): records them,
    /// decodes them and updates the map. Returns how many readings they completed.
    pub fn push_bytes(&mut self, bytes: &[u8], t_ms: f64) -> usize {
        let (Some(live), Some(rec)) = (self.live.as_mut(), self.recording.as_mut()) else { return 0 };
        rec.push(t_ms, bytes);
        live.last_byte_ms = Some(t_ms);
        let added = self.log.push(&mut live.decoder, bytes, Some(t_ms));
        for _ in 0..added {
            live.recent.push_back(t_ms);
        }
        while live.recent.front().is_some_and(|&t| t < t_ms - RATE_WINDOW_MS) {
            live.recent.pop_front();
        }
        if let Some(hello) = self.log.hello.clone() {
            rec.set_meta("hello", &hello);
        }
        if added > 0 {
            self.analysis.refresh(&self.log);
            self.layers.sweep_angle = self.log.readings.last().map(|r| r.angle_deg);
        }
        added
    }

    /// Ends the live stream (port closed or unplugged): keeps everything, stops the sweep line.
    /// The decoder is finished as replay finishes it, so the map equals the recording's.
    pub fn end_live(&mut self) {
        if let Some(mut live) = self.live.take() {
            self.log.finish(&mut live.decoder);
            self.analysis.refresh(&self.log);
        }
        self.layers.sweep_angle = None;
    }

    /// Resumes taking bytes after [`Self::end_live`] (a reconnect): the decoder starts afresh,
    /// as the board resets when the port opens, and the recording goes on.
    pub fn resume_live(&mut self, t_ms: f64) {
        let config = self.recording.as_ref().map_or(DecoderConfig { live: true, ..Default::default() }, |r| r.config);
        let config = config.continued(self.log.dialect);
        self.live = Some(Live { decoder: Decoder::new(config), recent: VecDeque::new(), last_byte_ms: Some(t_ms) });
        self.log.restart();
        if let Some(rec) = self.recording.as_mut() {
            rec.push_restart(t_ms);
        }
    }

    /// The recording: every byte received, with times (live), or the uploaded recording.
    pub fn recording(&self) -> Option<&Recording> {
        self.recording.as_ref()
    }

    /// Milliseconds since the last byte arrived, at `now_ms`, while live.
    pub fn quiet_for_ms(&self, now_ms: f64) -> Option<f64> {
        let live = self.live.as_ref()?;
        Some(now_ms - live.last_byte_ms.unwrap_or(0.0))
    }

    /// The rig's numbers for the status line, at `now_ms`.
    pub fn rig_status(&self, now_ms: f64) -> RigStatus {
        let recent =
            self.live.as_ref().map_or(0, |l| l.recent.iter().filter(|&&t| t >= now_ms - RATE_WINDOW_MS).count());
        let dialect = self.live.as_ref().map_or(self.log.dialect, |l| l.decoder.dialect());
        RigStatus {
            dialect: dialect.name(),
            readings: self.log.stats.readings,
            readings_per_s: recent as f64 / (RATE_WINDOW_MS / 1000.0),
            sweeps: self.analysis.groups().len(),
            bad: self.log.stats.bad,
            no_echo: self.log.stats.no_echo,
            partial: self.log.stats.partial_start,
            bytes: self.recording.as_ref().map_or(0, Recording::byte_count),
            hello: self.log.hello.clone(),
        }
    }

    /// A hint when the bytes look like a wrong baud rate: many bytes, no readings, mostly
    /// unprintable or rejected. Names the likely rates, the other common one first.
    pub fn baud_hint(&self, baud: u32) -> Option<String> {
        let rec = self.recording.as_ref()?;
        let bytes = rec.byte_count();
        if bytes < 64 || self.log.stats.readings > 0 {
            return None;
        }
        let sample: Vec<u8> = rec.bytes().into_iter().take(4096).collect();
        let odd =
            sample.iter().filter(|&&b| !(b == b'\n' || b == b'\r' || b == b'\t' || (0x20..0x7f).contains(&b))).count();
        if odd * 5 < sample.len() && self.log.stats.bad < 3 {
            return None;
        }
        let rates = if baud == 115_200 {
            "9600 (the common radar sketch) or 115200"
        } else {
            "115200 (sonarmap firmware) or 9600 (the common radar sketch)"
        };
        Some(format!(
            "The rig sends bytes, but they look garbled at {baud} baud: the rig probably uses another rate. Try {rates}."
        ))
    }

    /// The Sweeps choice a file opens with when the user made none: every sweep, unless that
    /// is more particles than a frame draws quickly; then the last ten.
    pub fn file_persistence(&self) -> Persistence {
        if !self.log.has_more_particles_than(FILE_ALL_SWEEPS_PARTICLES) {
            Persistence::All
        } else {
            Persistence::Last(10)
        }
    }

    /// Sets which sweeps the map and table show.
    pub fn set_persistence(&mut self, persistence: Persistence) {
        self.layers.persistence = persistence;
    }

    /// How many sweeps the log holds.
    pub fn sweep_count(&self) -> usize {
        // Kept by the analysis: the timeline asks on every frame.
        self.analysis.sweep_count()
    }

    /// Puts the timeline at sweep `sweep` (1-based; `None` follows the newest), clamped.
    pub fn set_cursor(&mut self, sweep: Option<usize>) {
        self.layers.cursor = sweep.map(|s| s.clamp(1, self.sweep_count().max(1)) - 1);
    }

    /// The timeline's sweep, 1-based (`None`: the newest).
    pub fn cursor(&self) -> Option<usize> {
        self.layers.cursor.map(|c| c + 1)
    }

    /// When sweep `sweep` (1-based) began, ms since the stream began, if the log has times.
    pub fn sweep_time_ms(&self, sweep: usize) -> Option<f64> {
        let ranges = sonarmap_core::sweep::split_sweeps_marked(&self.log.readings, &self.log.sweep_marks);
        let r = ranges.get(sweep.checked_sub(1)?)?;
        self.log.readings.get(r.start)?.t_ms()
    }

    /// Clusters sweeps `first..=last` (1-based) together in the world frame (`None`: sweep by
    /// sweep again). Accumulating needs linkage, so the method switches to it.
    pub fn set_accumulate(&mut self, range: Option<(usize, usize)>) -> Result<(), SessionError> {
        let scope = match range {
            None => Scope::PerSweep,
            Some((first, last)) => {
                let n = self.sweep_count().max(1);
                let (first, last) = (first.clamp(1, n), last.clamp(1, n));
                Scope::Range { first: first.min(last), last: first.max(last) }
            }
        };
        let mut params = self.params();
        if scope.accumulates() {
            params = params.with_method(Method::Linkage);
            self.layers.cursor = None;
        }
        self.analysis = Analysis::with_poses(&self.log, scope, params, self.analysis.spans().to_vec())?;
        Ok(())
    }

    /// Sets a pose for a range of sweeps (replacing any set for exactly that range).
    pub fn set_pose(&mut self, span: sonarmap_core::pose::PoseSpan) -> Result<(), SessionError> {
        let mut spans: Vec<sonarmap_core::pose::PoseSpan> =
            self.analysis.spans().iter().filter(|s| (s.first, s.last) != (span.first, span.last)).copied().collect();
        spans.push(span);
        self.analysis = Analysis::with_poses(&self.log, self.analysis.scope(), self.params(), spans)?;
        Ok(())
    }

    /// Forgets the poses set by hand (the log's own pose records stay).
    pub fn clear_poses(&mut self) -> Result<(), SessionError> {
        self.analysis = Analysis::with_poses(&self.log, self.analysis.scope(), self.params(), Vec::new())?;
        Ok(())
    }

    /// The page's settings as they stand (decoder choices come from the shell).
    pub fn settings(&self, decoder: &DecoderConfig) -> crate::settings::Settings {
        crate::settings::Settings {
            params: self.params(),
            particles: self.layers.particles,
            lines: self.layers.lines,
            persistence: self.layers.persistence,
            dialect: decoder.dialect,
            units: decoder.units,
            scene: None,
        }
    }

    /// Applies settings (parameters and layers); a method that does not suit the data is skipped.
    pub fn apply_settings(&mut self, s: &crate::settings::Settings) -> Result<(), SessionError> {
        self.layers.particles = s.particles;
        self.layers.lines = s.lines;
        self.layers.persistence = s.persistence;
        Ok(self.analysis.recluster(s.params)?)
    }

    /// Sets linkage's density rule and re-clusters.
    pub fn set_min_neighbours(&mut self, n: u64) -> Result<(), SessionError> {
        let p = self.params().with_min_neighbours(n)?;
        Ok(self.analysis.recluster(p)?)
    }

    /// The dialect the source is read in.
    pub fn dialect(&self) -> Dialect {
        self.live.as_ref().map_or(self.log.dialect, |l| l.decoder.dialect())
    }

    /// Sets the threshold (cm) and re-clusters.
    pub fn set_threshold(&mut self, threshold_cm: f64) -> Result<(), SessionError> {
        let p = self.params().with_threshold(threshold_cm)?;
        Ok(self.analysis.recluster(p)?)
    }

    /// Sets the minimum weight and re-flags the clusters.
    pub fn set_min_weight(&mut self, min_weight: u64) -> Result<(), SessionError> {
        let p = self.params().with_min_weight(min_weight)?;
        Ok(self.analysis.recluster(p)?)
    }

    /// Sets the method and re-clusters.
    pub fn set_method(&mut self, method: Method) -> Result<(), SessionError> {
        let p = self.params().with_method(method);
        Ok(self.analysis.recluster(p)?)
    }

    /// Explain mode: shows the sweep on show clustered up to `step` (clamped to its particles),
    /// or ends it (`None`). Returns the step shown.
    pub fn set_explain(&mut self, step: Option<usize>) -> Option<usize> {
        let n = self.explained_particles().len();
        self.layers.explain = step.filter(|_| n > 0).map(|s| s.min(n - 1));
        self.layers.explain
    }

    /// The particles explain mode steps through: the newest sweep on show.
    fn explained_particles(&self) -> &[sonarmap_core::reading::Particle] {
        render::visible_groups(&self.analysis, &self.layers).last().map_or(&[], |(g, _)| &g.particles[..])
    }

    /// Explain mode's words for the step shown, and "step k of n".
    pub fn explain_text(&self) -> Option<(String, String)> {
        let step = self.layers.explain?;
        let ps = self.explained_particles();
        let t = self.params().threshold_cm();
        let steps = sonarmap_core::explain::steps(ps, t);
        let s = steps.get(step)?;
        Some((sonarmap_core::explain::describe(s, ps, t), format!("Step {} of {}", step + 1, steps.len())))
    }

    /// Sets where each cluster's object is placed and re-estimates.
    pub fn set_estimator(&mut self, estimator: sonarmap_core::cluster::Estimator) -> Result<(), SessionError> {
        let p = self.params().with_estimator(estimator);
        Ok(self.analysis.recluster(p)?)
    }

    /// Chooses the optional layers (particles, lines).
    pub fn set_layers(&mut self, particles: bool, lines: bool) {
        self.layers.particles = particles;
        self.layers.lines = lines;
    }

    /// The current layers.
    pub fn layers(&self) -> Layers {
        self.layers
    }

    /// The current parameters.
    pub fn params(&self) -> Params {
        self.analysis.params()
    }

    /// The source's name.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The analysis behind the map.
    pub fn analysis(&self) -> &Analysis {
        &self.analysis
    }

    /// The decoded source.
    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The bad lines kept from the source (up to [`sonarmap_core::log::KEPT_BAD_LINES`]).
    pub fn bad_lines(&self) -> &[BadLine] {
        &self.log.bad_lines
    }

    /// The shown clusters of the sweeps on the map, as the table lists them.
    pub fn rows(&self) -> Vec<ClusterRow> {
        sonarmap_core::export::rows_of(render::visible_groups(&self.analysis, &self.layers).into_iter().map(|(g, _)| g))
    }

    /// The view for a canvas of this size, with the user's zoom and pan.
    pub fn view(&self, width: u32, height: u32, dpr: f32) -> View {
        self.adjust.apply(&render::fit_view(&self.analysis, width, height, dpr))
    }

    /// Zooms by `factor` about the canvas pixel `(x, y)` (a wheel turn or a pinch).
    pub fn zoom_at(&mut self, width: u32, height: u32, dpr: f32, factor: f64, x: f32, y: f32) {
        let base = render::fit_view(&self.analysis, width, height, dpr);
        self.adjust.zoom_at(&base, factor, x, y);
    }

    /// Moves the map by a drag of `(dx, dy)` canvas pixels.
    pub fn pan_by(&mut self, width: u32, height: u32, dpr: f32, dx: f32, dy: f32) {
        let base = render::fit_view(&self.analysis, width, height, dpr);
        self.adjust.pan_by(&base, dx, dy);
    }

    /// Back to the fitted view.
    pub fn reset_view(&mut self) {
        self.adjust = render::ViewAdjust::default();
    }

    /// The current zoom (1 = fitted).
    pub fn zoom(&self) -> f64 {
        self.adjust.zoom
    }

    /// The shown cluster whose centroid disc is under the canvas pixel `(x, y)` of `view`, if any
    /// (the nearest, with a few pixels of slack for fingers).
    pub fn hit(&self, view: &View, x: f32, y: f32) -> Option<(sonarmap_core::analysis::SweepLabel, u32)> {
        let mut best: Option<(f32, sonarmap_core::analysis::SweepLabel, u32)> = None;
        for (g, _) in render::visible_groups(&self.analysis, &self.layers) {
            for c in g.clusters.iter().filter(|c| c.shown) {
                let (cx, cy) = view.to_px(c.centroid);
                let d = ((cx - x).powi(2) + (cy - y).powi(2)).sqrt();
                let reach = render::style::centroid_radius(c.weight) * view.dpr + 6.0 * view.dpr;
                if d <= reach && best.map_or(true, |(bd, _, _)| d < bd) {
                    best = Some((d, g.sweep, c.id));
                }
            }
        }
        best.map(|(_, s, id)| (s, id))
    }

    /// The beam view on or off.
    pub fn set_beam_cone(&mut self, on: bool) {
        self.layers.beam_cone = on;
        if !on {
            self.layers.beam = None;
        }
    }

    /// Shows the beam cone a particle near canvas pixel `(x, y)` came from (within 8 px), or
    /// none; returns whether the drawing changed.
    pub fn hover_beam(&mut self, view: &View, x: f32, y: f32) -> bool {
        let before = self.layers.beam;
        self.layers.beam = None;
        if self.layers.beam_cone {
            let mut best: Option<(f32, render::Beam)> = None;
            let vantages = self.analysis.vantages();
            for (g, _) in render::visible_groups(&self.analysis, &self.layers) {
                for p in &g.particles {
                    let (px, py) = view.to_px(p.pos);
                    let d = ((px - x).powi(2) + (py - y).powi(2)).sqrt();
                    if d <= 8.0 * view.dpr && best.map_or(true, |(bd, _)| d < bd) {
                        let pose = vantages.get(p.vantage as usize).copied().unwrap_or_default();
                        let origin = Point::new(pose.x, pose.y);
                        let bearing_deg = (p.pos.y - origin.y).atan2(p.pos.x - origin.x).to_degrees();
                        best = Some((d, render::Beam { origin, bearing_deg, width_deg: render::BEAM_WIDTH_DEG }));
                    }
                }
            }
            self.layers.beam = best.map(|(_, b)| b);
        }
        self.layers.beam != before
    }

    /// Highlights a cluster (its particles ringed on the map), or none.
    pub fn set_highlight(&mut self, target: Option<(sonarmap_core::analysis::SweepLabel, u32)>) {
        self.layers.highlight = target;
    }

    /// The highlighted cluster's numbers, for the inspect card.
    pub fn card(&self) -> Option<String> {
        let (label, id) = self.layers.highlight?;
        let g = self.analysis.groups().iter().find(|g| g.sweep == label)?;
        let c = g.clusters.iter().find(|c| c.id == id)?;
        Some(format!(
            "Cluster {id} (sweep {label}) · x {:.1} cm, y {:.1} cm · range {:.1} cm, bearing {:.1}° · weight {} · spread {:.1} cm · {} sweep{}, {} vantage point{}",
            c.centroid.x,
            c.centroid.y,
            c.range_cm,
            c.bearing_deg,
            c.weight,
            c.spread_cm,
            c.sweeps,
            if c.sweeps == 1 { "" } else { "s" },
            c.vantage_points,
            if c.vantage_points == 1 { "" } else { "s" },
        ))
    }

    /// Draws the map into `pixmap` at pixel ratio `dpr`.
    pub fn render(&self, pixmap: &mut Pixmap, dpr: f32) -> View {
        let view = self.view(pixmap.width(), pixmap.height(), dpr);
        let underlay = if self.show_truth { render::truth_marks(&view, &self.truth) } else { Vec::new() };
        render::rasterize(pixmap, &render::marks_over(&self.analysis, &view, self.layers, underlay));
        view
    }

    /// Sets a simulated scene's true objects (drawn when [`Self::set_show_truth`] is on).
    pub fn set_truth(&mut self, objects: Vec<sonarmap_core::truth::TrueObject>) {
        self.truth = objects;
    }

    /// The true objects, if the data is simulated.
    pub fn truth(&self) -> &[sonarmap_core::truth::TrueObject] {
        &self.truth
    }

    /// Draws the true objects faintly, or not.
    pub fn set_show_truth(&mut self, on: bool) {
        self.show_truth = on;
    }

    /// The clusters on show against the true objects, with the chosen estimate, the mean and
    /// the arc estimate (for the ground-truth panel); `None` without a scene.
    pub fn truth_reports(&self) -> Option<[sonarmap_core::truth::TruthReport; 3]> {
        if self.truth.is_empty() {
            return None;
        }
        let visible = render::visible_groups(&self.analysis, &self.layers);
        // The newest sweep on show: the per-vantage view the panel describes; while a rig
        // streams, the newest complete one (the last is still being swept).
        let following = self.live.is_some() && self.layers.cursor.is_none() && visible.len() >= 2;
        let (g, _) = if following { visible.get(visible.len() - 2)? } else { visible.last()? };
        let shown: Vec<&sonarmap_core::cluster::Cluster> = g.clusters.iter().filter(|c| c.shown).collect();
        let report = |f: &dyn Fn(&sonarmap_core::cluster::Cluster) -> Point| {
            sonarmap_core::truth::compare(&self.truth, &shown.iter().map(|c| f(c)).collect::<Vec<_>>())
        };
        Some([report(&|c| c.centroid), report(&|c| c.mean), report(&|c| c.arc)])
    }

    /// Draws the two maps of a comparison at the same scale and centre, and says what each is:
    /// the raw particles against the clustered map (the paper's figures 4 and 6), or the clusters
    /// with the current parameters against those with `other`.
    pub fn render_compare(
        &self,
        other: Option<Params>,
        a: &mut Pixmap,
        b: &mut Pixmap,
        dpr: f32,
    ) -> Result<(String, String), SessionError> {
        let view = self.view(a.width(), a.height(), dpr);
        let view_b = View { width: b.width(), height: b.height(), ..view };
        let shown = |an: &Analysis| {
            let visible = render::visible_groups(an, &self.layers);
            visible.iter().map(|(g, _)| g.clusters.iter().filter(|c| c.shown).count()).sum::<usize>()
        };
        let describe = |p: &Params, n: usize| {
            format!(
                "{} cm · minimum weight {} · {}: {n} cluster{}",
                sonarmap_core::numfmt::fmt_num(p.threshold_cm(), 2),
                p.min_weight(),
                p.method(),
                if n == 1 { "" } else { "s" }
            )
        };
        match other {
            None => {
                let raw = Layers { raw: true, ..self.layers };
                render::render(a, &self.analysis, &view, raw);
                render::render(b, &self.analysis, &view_b, self.layers);
                let particles: usize =
                    render::visible_groups(&self.analysis, &self.layers).iter().map(|(g, _)| g.particles.len()).sum();
                Ok((
                    format!("Before: {particles} raw particles"),
                    format!("After: {}", describe(&self.params(), shown(&self.analysis))),
                ))
            }
            Some(p) => {
                let mut second = self.analysis.clone();
                second.recluster(p)?;
                render::render(a, &self.analysis, &view, self.layers);
                render::render(b, &second, &view_b, self.layers);
                Ok((
                    format!("A: {}", describe(&self.params(), shown(&self.analysis))),
                    format!("B: {}", describe(&p, shown(&second))),
                ))
            }
        }
    }

    /// The one-line summary for the status line, e.g.
    /// "100 particles in 1 sweep · 7 clusters shown (of 9; 2 below minimum weight 3)".
    pub fn status(&self) -> String {
        // Counts of what is on the map (the sweeps the persistence and timeline show).
        let visible = render::visible_groups(&self.analysis, &self.layers);
        let particles: usize = visible.iter().map(|(g, _)| g.particles.len()).sum();
        let clusters: usize = visible.iter().map(|(g, _)| g.clusters.len()).sum();
        let shown: usize = visible.iter().map(|(g, _)| g.clusters.iter().filter(|c| c.shown).count()).sum();
        let total = self.analysis.counts().sweeps;
        let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let sweeps = if self.analysis.scope().accumulates() {
            format!("{} together", plural(total, "sweep", "sweeps"))
        } else if visible.len() == self.analysis.groups().len() {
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
        if self.log.stats.bad > 0 {
            s.push_str(&format!(" · {}", plural(self.log.stats.bad as usize, "bad line", "bad lines")));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file loaded in slices through the worker's path equals the file opened whole.
    #[test]
    fn a_file_loaded_in_batches_equals_it_opened_whole() {
        let mut text = String::from("# many sweeps, a bad line, a no-echo\n");
        for sweep in 0..40 {
            let angles: Vec<i32> = if sweep % 2 == 0 { (0..=180).collect() } else { (0..=180).rev().collect() };
            for a in angles {
                let r = if (a / 20) % 2 == 0 { format!("{}", 60 + (a / 20) * 7 + sweep % 3) } else { "0".into() };
                text.push_str(&format!("{a},{r}\n"));
            }
            if sweep == 7 {
                text.push_str("garbage\n");
            }
        }
        let xy = "x,y\n1,1\n2,2\n50,50\n51,51\n";
        for (name, bytes) in [("polar.txt", text.as_bytes()), ("points.csv", xy.as_bytes())] {
            let params = Params::default();
            let whole = Session::open_with(name, bytes, params, DecoderConfig::default()).expect("opens");
            // Batches as records, and as the page takes them: encoded, read straight in.
            for encoded in [false, true] {
                let mut s = Session::loading(name, params);
                let mut loader = sonarmap_core::loader::Loader::new(DecoderConfig::default());
                let mut read = 0;
                let mut take = |s: &mut Session, batch: sonarmap_core::batch::Batch| {
                    if encoded {
                        let (_, r) = s.absorb_encoded(&batch.encode(), bytes.len() as f64).expect("a good batch");
                        read = r;
                    } else {
                        s.absorb(batch, bytes.len() as f64);
                    }
                };
                for slice in bytes.chunks(997) {
                    loader.push(slice).expect("text");
                    take(&mut s, loader.take_batch());
                }
                loader.finish().expect("text");
                take(&mut s, loader.take_batch());
                s.finish_loading().expect("not empty");
                if encoded {
                    assert_eq!(read, bytes.len() as u64);
                }
                assert_eq!(s.sweep_count(), whole.sweep_count(), "{name}");
                assert_eq!(
                    sonarmap_core::export::particles_csv(s.analysis(), name),
                    sonarmap_core::export::particles_csv(whole.analysis(), name),
                    "{name}"
                );
                assert_eq!(
                    sonarmap_core::export::clusters_csv(s.analysis()),
                    sonarmap_core::export::clusters_csv(whole.analysis())
                );
                assert_eq!(s.log().stats, whole.log().stats);
                assert_eq!(s.log().bad_lines, whole.log().bad_lines);
            }
        }
        // A damaged batch is an error, never a panic.
        let mut loader = sonarmap_core::loader::Loader::new(DecoderConfig::default());
        loader.push(text.as_bytes()).expect("text");
        let good = loader.take_batch().encode();
        for cut in [0, 3, 40, good.len() / 2, good.len() - 1] {
            let mut s = Session::loading("cut.txt", Params::default());
            assert!(s.absorb_encoded(&good[..cut], 1e6).is_err(), "cut at {cut}");
        }
        let mut longer = good.clone();
        longer.push(0);
        assert!(Session::loading("long.txt", Params::default()).absorb_encoded(&longer, 1e6).is_err());
        let mut empty = Session::loading("empty.txt", Params::default());
        assert!(matches!(empty.finish_loading(), Err(SessionError::Empty { .. })));
    }

    #[test]
    fn demo_opens_with_defaults_and_clusters() {
        let s = Session::demo();
        assert_eq!(s.params(), Params::default());
        assert!(s.rows().len() >= 5, "{:?}", s.rows());
        assert!(s.status().starts_with(&format!("{} particles in 1 sweep", s.log().particle_count())));
    }

    #[test]
    fn controls_change_the_clusters() {
        let mut s = Session::demo();
        let at10 = s.rows().len();
        s.set_threshold(1.0).expect("valid");
        let at1 = s.rows().len();
        s.set_threshold(100.0).expect("valid");
        let at100 = s.rows().len();
        assert!(at1 > at10 && at10 > at100, "{at1} {at10} {at100}");
        s.set_min_weight(50).expect("valid");
        assert!(s.rows().iter().all(|r| r.weight >= 50));
        assert!(s.status().contains("below minimum weight 50"), "{}", s.status());
        assert!(s.set_threshold(0.0).is_err());
        assert_eq!(s.params().threshold_cm(), 100.0);
        s.set_method(Method::Linkage).expect("valid");
        assert_eq!(s.params().method(), Method::Linkage);
    }

    #[test]
    fn xy_files_open_with_linkage() {
        let s = Session::open("pts.csv", b"x,y\n0,0\n1,0\n", Params::default()).expect("opens");
        assert_eq!(s.params().method(), Method::Linkage);
        assert_eq!(s.rows().len(), 1);
    }

    #[test]
    fn empty_and_all_bad_sources_explain_themselves() {
        let e = Session::open("a.txt", b"", Params::default()).unwrap_err();
        assert!(e.to_string().contains("holds no readings"));
        let e = Session::open("b.txt", b"90,x\n91,y\n", Params::default()).unwrap_err();
        assert!(e.to_string().contains("all 2 data lines were bad"), "{e}");
    }

    #[test]
    fn control_ranges() {
        assert_eq!(threshold_from_control(12.5), Ok(12.5));
        for bad in [0.5, 101.0, f64::NAN] {
            assert!(threshold_from_control(bad).unwrap_err().contains("from 1 to 100 cm"));
        }
        assert_eq!(min_weight_from_control(3.0), Ok(3));
        for bad in [0.0, 2.5, 51.0, f64::NAN] {
            assert!(min_weight_from_control(bad).is_err());
        }
    }

    #[test]
    fn a_live_session_fills_as_bytes_arrive_and_records_them() {
        let mut s = Session::live("fake port", DecoderConfig::default(), Params::default());
        assert!(s.rows().is_empty());
        let stream = b"12.3\n#sonarmap-rig,1.0\n0,50\n1,50.2\n2,50.1\n3,-\n4,80\n5,80.5\n#sweep,1\n5,80\n4,80.2\n";
        let mut t = 0.0;
        for chunk in stream.chunks(5) {
            s.push_bytes(chunk, t);
            t += 100.0;
        }
        assert_eq!(s.log().stats.partial_start, 1);
        assert_eq!(s.dialect(), Dialect::Sonarmap);
        let st = s.rig_status(t);
        assert_eq!(st.readings, 8);
        assert!(st.readings_per_s > 0.0);
        assert_eq!(st.sweeps, 2);
        assert_eq!(st.hello.as_deref(), Some("#sonarmap-rig,1.0"));
        // Persistence Last(3) shows both sweeps; Current only the second.
        assert_eq!(s.rows().len(), 3);
        s.set_persistence(Persistence::Current);
        assert_eq!(s.rows().len(), 1);
        assert_eq!(s.layers().sweep_angle, Some(4.0));
        // The recording replays to the same readings.
        let text = s.recording().expect("recording").to_text();
        let back = Session::open("rec", text.as_bytes(), Params::default()).expect("opens");
        assert_eq!(back.log().readings, s.log().readings);
        assert_eq!(back.recording().map(|r| r.byte_count()), Some(stream.len()));
        s.end_live();
        assert!(!s.is_live());
        assert_eq!(s.push_bytes(b"9,9\n", 1.0), 0);
        // Reconnect: a new stream (its first record dropped as partial), the recording goes on.
        s.resume_live(2000.0);
        s.push_bytes(b"0,5\n3,60\n4,60\n", 2100.0);
        assert_eq!(s.log().stats.partial_start, 2);
        assert_eq!(s.log().stats.readings, 10);
        let text = s.recording().expect("recording").to_text();
        assert!(text.contains("!2000 restart\n"));
        let back = Session::open("rec", text.as_bytes(), Params::default()).expect("opens");
        assert_eq!(back.log().readings, s.log().readings);
        assert_eq!(back.log().stats, s.log().stats);
    }

    #[test]
    fn garbled_bytes_suggest_another_baud_rate() {
        let mut s = Session::live("p", DecoderConfig::default(), Params::default());
        let noise: Vec<u8> = (0..200u32).map(|i| (i * 37 % 256) as u8 | 0x80).collect();
        s.push_bytes(&noise, 0.0);
        let hint = s.baud_hint(9600).expect("a hint");
        assert!(hint.contains("115200"), "{hint}");
        let mut ok = Session::live("p", DecoderConfig::default(), Params::default());
        ok.push_bytes(&b"90,50\n".repeat(20), 0.0);
        assert_eq!(ok.baud_hint(9600), None);
    }

    #[test]
    fn timeline_accumulation_and_poses() {
        let mut text = String::new();
        for k in 0..4 {
            let angles: Vec<i32> = if k % 2 == 0 { (0..=20).collect() } else { (0..=20).rev().collect() };
            for a in angles {
                text.push_str(&format!("{a},{}\n", if a < 10 { 50 } else { 0 }));
            }
        }
        let mut s = Session::open("t", text.as_bytes(), Params::default()).expect("opens");
        assert_eq!(s.sweep_count(), 4);
        s.set_persistence(Persistence::Current);
        s.set_cursor(Some(2));
        assert_eq!(s.cursor(), Some(2));
        assert_eq!(s.rows().iter().map(|r| r.sweep.to_string()).collect::<Vec<_>>(), vec!["2"]);
        s.set_cursor(Some(99));
        assert_eq!(s.cursor(), Some(4));
        s.set_accumulate(Some((1, 3))).expect("ok");
        assert_eq!(s.params().method(), Method::Linkage);
        let rows = s.rows();
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0].sweep.to_string().as_str(), rows[0].sweeps, rows[0].vantage_points), ("1-3", 3, 1));
        s.set_pose(sonarmap_core::pose::PoseSpan {
            first: 2,
            last: 2,
            pose: sonarmap_core::pose::Pose { x: 500.0, y: 0.0, heading_deg: 0.0 },
        })
        .expect("ok");
        let rows = s.rows();
        assert_eq!(rows.len(), 2, "sweep 2 moved away: two clusters");
        s.clear_poses().expect("ok");
        assert_eq!(s.rows().len(), 1);
        s.set_accumulate(None).expect("ok");
        assert_eq!(s.analysis().groups().len(), 4);
        assert!(s.set_min_neighbours(0).is_err());
    }

    #[test]
    fn inspect_hits_centroids_and_zoom_moves_them() {
        let mut s = Session::demo();
        let view = s.view(800, 500, 1.0);
        let row = s.rows().into_iter().max_by_key(|r| r.weight).expect("a cluster");
        let (x, y) = view.to_px(sonarmap_core::geometry::Point::new(row.x_cm, row.y_cm));
        let hit = s.hit(&view, x + 2.0, y - 2.0).expect("hit");
        assert_eq!(hit, (row.sweep, row.cluster));
        assert_eq!(s.hit(&view, 1.0, 1.0), None);
        s.set_highlight(Some(hit));
        let card = s.card().expect("card");
        assert!(card.contains(&format!("weight {}", row.weight)), "{card}");
        s.zoom_at(800, 500, 1.0, 2.0, x, y);
        let zoomed = s.view(800, 500, 1.0);
        let (zx, zy) = zoomed.to_px(sonarmap_core::geometry::Point::new(row.x_cm, row.y_cm));
        assert!((zx - x).abs() < 0.01 && (zy - y).abs() < 0.01, "the point under the cursor stays");
        s.reset_view();
        assert_eq!(s.view(800, 500, 1.0), view);
    }

    #[test]
    fn comparisons_draw_both_maps_at_the_same_scale() {
        let s = Session::demo();
        let (mut a, mut b) = (Pixmap::new(400, 300).expect("size"), Pixmap::new(400, 300).expect("size"));
        let (la, lb) = s.render_compare(None, &mut a, &mut b, 1.0).expect("ok");
        assert!(la.starts_with("Before: ") && lb.starts_with("After: 10 cm"), "{la} / {lb}");
        assert_ne!(a.data(), b.data());
        let other = Params::new(20.0, 10, Method::Sweep).expect("valid");
        let (la, lb) = s.render_compare(Some(other), &mut a, &mut b, 1.0).expect("ok");
        assert!(la.starts_with("A: 10 cm · minimum weight 1"), "{la}");
        assert!(lb.starts_with("B: 20 cm · minimum weight 10"), "{lb}");
        let n = |l: &str| l.rsplit(": ").next().and_then(|t| t.split(' ').next()).and_then(|t| t.parse::<usize>().ok());
        assert!(n(&lb) < n(&la), "{la} / {lb}");
    }

    #[test]
    fn render_fills_the_pixmap() {
        let s = Session::demo();
        let mut pm = Pixmap::new(300, 200).expect("size");
        let v = s.render(&mut pm, 1.0);
        assert_eq!(v.max_range_cm, 200.0);
        assert!(pm.pixels().iter().all(|p| p.alpha() == 255));
    }
}
