//! # sonarmap-state
//!
//! What the page shows and what the user chose, kept apart from the browser so that it is pure
//! and tested natively. The [`session`] holds one [`source::Source`] (what is loaded or
//! streaming) and the user's [`preferences::Preferences`] (parameters, layers, Sweeps, truth,
//! zoom and pan, decoder settings), and analyses the one with the other; the source is replaced
//! in one way only, which keeps every preference. The [`settings`] are written to and read from
//! a query string ([`settings_query`]: reloads, share links), and [`session_file`]s hold data,
//! settings and poses in one file that reopens to the same view. The web shell
//! (`sonarmap-web`) holds one session and drives it from the DOM.
//!
//! Modules import one way: [`controls`], [`percent`], [`error`], [`rig_status`] at the bottom;
//! [`stream`] → [`source`]; [`preferences`]; [`settings`] → [`settings_query`]; [`tracker`]
//! (the objects worker's half of the object memory); [`session`] over all of those;
//! [`session_file`] on top.

pub mod controls;
pub mod error;
pub mod percent;
pub mod preferences;
pub mod rig_status;
pub mod session;
pub mod session_file;
pub mod settings;
pub mod settings_query;
pub mod source;
pub mod stream;
pub mod tracker;
