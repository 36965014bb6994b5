//! # sonarmap-state
//!
//! What the page shows and what the user chose, kept apart from the browser so that it is pure
//! and tested natively: the [`session`] (a source, its analysis, the controls' values), the
//! [`settings`] written to and read from a query string ([`settings_query`]: reloads, share
//! links), and [`session_file`]s (data + settings + poses in one file that reopens to the same
//! view). The web shell (`sonarmap-web`) holds one session and drives it from the DOM.

pub mod session;
pub mod session_file;
pub mod settings;
pub mod settings_query;
