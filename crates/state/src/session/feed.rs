//! Data arriving into the source on show: a live stream's bytes (a rig or the simulated rig),
//! and a large file's batches from the page's worker. The analysis follows as sweeps complete,
//! so the work is spread over the arrivals.

use sonarmap_core::ahead::ClusteredSweeps;
use sonarmap_core::batch::{Batch, BatchError};
use sonarmap_core::decode::{Dialect, Format};
use sonarmap_core::recording::Recording;

use super::{RigStatus, Session, SessionError};
use crate::source::Origin;

impl Session {
    /// Adds a batch of a file being loaded; returns the readings or points added. Sweeps are
    /// clustered as they complete, so the work is spread over the batches; `x,y` points,
    /// which linkage clusters all together, wait for [`Self::finish_loading`].
    ///
    /// `size_bytes`, the whole file's size, lets the first batch reserve room for all the
    /// readings at once.
    pub fn absorb(&mut self, batch: Batch, size_bytes: f64) -> usize {
        let added = self.source.absorb(batch, size_bytes);
        self.follow_loading(added);
        added
    }

    /// [`Self::absorb`] of an encoded batch, read straight into the log (what the page does);
    /// returns how many readings or points it added and how many bytes of the file are read.
    pub fn absorb_encoded(&mut self, bytes: &[u8], size_bytes: f64) -> Result<(usize, u64), BatchError> {
        let (added, read) = self.source.absorb_encoded(bytes, size_bytes)?;
        self.follow_loading(added);
        Ok((added, read))
    }

    /// [`Self::absorb_encoded`] with the sweeps the worker made ahead of this batch (the bytes
    /// of a [`ClusteredSweeps`]): the page appends them, particles and clusters, instead of
    /// making them ([`Analysis::append_ahead`](sonarmap_core::analysis::Analysis::append_ahead)),
    /// and leaves the sweep still open to the worker's next batch (the loading session is not
    /// on show). Sweeps it refuses it makes itself, as [`Self::absorb_encoded`] does.
    pub fn absorb_encoded_ahead(
        &mut self,
        bytes: &[u8],
        clustered: &[u8],
        size_bytes: f64,
    ) -> Result<(usize, u64), BatchError> {
        let ahead = ClusteredSweeps::decode(clustered).map_err(|e| BatchError { at: e.at, why: e.why })?;
        let (added, read) = self.source.absorb_encoded(bytes, size_bytes)?;
        if added > 0 && self.source.log().format != Some(Format::Cartesian) {
            if let Some(taken) = self.analysis.append_ahead(self.source.log(), ahead.params, ahead.sweeps) {
                self.ahead.0 += taken;
            } else {
                let before = self.analysis.groups().len().saturating_sub(1);
                self.analysis.refresh(self.source.log());
                self.ahead.1 += self.analysis.groups().len().saturating_sub(before);
            }
        }
        Ok((added, read))
    }

    /// Of a file loaded through [`Self::absorb_encoded_ahead`]: how many sweep clusterings the
    /// worker did, and how many the page did (the sweep still open at a batch is clustered
    /// again when more of it arrives).
    pub fn clustered_ahead(&self) -> (usize, usize) {
        self.ahead
    }

    fn follow_loading(&mut self, added: usize) {
        if added > 0 && self.source.log().format != Some(Format::Cartesian) {
            self.analysis.refresh(self.source.log());
        }
    }

    /// The file being loaded has ended: the last sweep (or all points) is clustered. An empty
    /// file is the same error as [`Self::open_with`] gives.
    pub fn finish_loading(&mut self) -> Result<(), SessionError> {
        self.source.finish_loading()?;
        self.analysis.refresh(self.source.log());
        Ok(())
    }

    /// True for a real rig's session, streaming or disconnected (a reconnect resumes it); not
    /// for the simulated rig.
    pub fn is_rig(&self) -> bool {
        self.source.origin() == Origin::Rig
    }

    /// True while this session takes bytes from a rig or the simulator.
    pub fn is_live(&self) -> bool {
        self.source.stream().is_some()
    }

    /// Takes bytes that arrived from the rig at `t_ms` (ms since the port opened): records them,
    /// decodes them and updates the map. Returns how many readings they completed.
    pub fn push_bytes(&mut self, bytes: &[u8], t_ms: f64) -> usize {
        let added = self.source.push_bytes(bytes, t_ms);
        if added > 0 {
            self.analysis.refresh(self.source.log());
            self.keep_window();
        }
        added
    }

    /// Forgets the sweeps older than a live source's window ([`crate::source::LIVE_SWEEPS`]),
    /// keeping the timeline's place on a sweep kept (a highlight on a sweep forgotten finds no
    /// cluster: no ring, no card).
    fn keep_window(&mut self) {
        // The object memory takes the finished sweeps before the window forgets them.
        self.sync_objects();
        self.source.keep_window(&mut self.analysis);
        let first = self.source.log().first_sweep();
        self.focus.cursor = self.focus.cursor.map(|c| c.max(first));
    }

    /// Tells a live source that its recording's chunks before chunk `chunks` are stored for
    /// good elsewhere (the page's IndexedDB): they are forgotten here and the counts stay
    /// whole; the whole recording is the stored lines and those not stored yet. A file's
    /// recording is not touched.
    pub fn forget_recorded(&mut self, chunks: usize) {
        self.source.forget_recorded(chunks);
    }

    /// The first sweep still in memory, 1-based: 1 unless a live source's window forgot the
    /// older ones, which are in the recording.
    pub fn first_kept_sweep(&self) -> usize {
        self.source.log().first_sweep() + 1
    }

    /// Ends the live stream (port closed or unplugged): keeps everything, stops the sweep line.
    /// The decoder is finished as replay finishes it, so the map equals the recording's.
    pub fn end_live(&mut self) {
        if self.source.end_stream() {
            self.analysis.refresh(self.source.log());
            self.keep_window();
        }
    }

    /// Resumes taking bytes after [`Self::end_live`] (a reconnect): the decoder starts afresh,
    /// as the board resets when the port opens, and the recording goes on.
    pub fn resume_live(&mut self, t_ms: f64) {
        self.source.resume_stream(t_ms);
    }

    /// The recording: every byte received, with times (live), or the uploaded recording.
    pub fn recording(&self) -> Option<&Recording> {
        self.source.recording()
    }

    /// Milliseconds since the last byte arrived, at `now_ms`, while live.
    pub fn quiet_for_ms(&self, now_ms: f64) -> Option<f64> {
        self.source.stream().map(|s| s.quiet_for_ms(now_ms))
    }

    /// The rig's numbers for the status line, at `now_ms`.
    pub fn rig_status(&self, now_ms: f64) -> RigStatus {
        let log = self.source.log();
        RigStatus {
            dialect: self.dialect().name(),
            readings: log.stats.readings,
            readings_per_s: self.source.stream().map_or(0.0, |s| s.readings_per_s(now_ms)),
            sweeps: self.analysis.sweep_count(),
            bad: log.stats.bad,
            no_echo: log.stats.no_echo,
            partial: log.stats.partial_start,
            bytes: self.recording().map_or(0, Recording::byte_count),
            hello: log.hello.clone(),
        }
    }

    /// A hint when the bytes look like a wrong baud rate: many bytes, no readings, mostly
    /// unprintable or rejected. Names the likely rates, the other common one first.
    pub fn baud_hint(&self, baud: u32) -> Option<String> {
        crate::stream::baud_hint(self.recording()?, self.source.log(), baud)
    }

    /// The dialect the source is read in.
    pub fn dialect(&self) -> Dialect {
        self.source.dialect()
    }
}
