//! The Rig panel's elements, its message line and its status line.

use web_sys::{Element, HtmlButtonElement, HtmlElement, HtmlInputElement, HtmlSelectElement};

use super::Shared;
use crate::dom;
use crate::error::ShellError;
use crate::js;
use crate::serial;

/// The panel's elements that its parts share.
#[derive(Clone)]
pub(crate) struct View {
    pub connect: HtmlButtonElement,
    pub reconnect: HtmlButtonElement,
    pub disconnect: HtmlButtonElement,
    pub download: HtmlButtonElement,
    pub baud: HtmlSelectElement,
    pub all_ports: HtmlInputElement,
    pub status: HtmlElement,
    pub message: HtmlElement,
    pub bad: HtmlButtonElement,
    pub bad_list: HtmlElement,
    pub host_paced: HtmlInputElement,
    pub host_byte: HtmlInputElement,
    pub restore: HtmlElement,
    pub restore_text: HtmlElement,
}

impl View {
    /// The panel's elements under `root`.
    pub fn find(root: &Element) -> Result<View, ShellError> {
        Ok(View {
            connect: dom::find(root, "connect")?,
            reconnect: dom::find(root, "reconnect")?,
            disconnect: dom::find(root, "disconnect")?,
            download: dom::find(root, "download-recording")?,
            baud: dom::find(root, "baud")?,
            all_ports: dom::find(root, "all-ports")?,
            status: dom::find(root, "rig-status")?,
            message: dom::find(root, "rig-message")?,
            bad: dom::find(root, "bad-count")?,
            bad_list: dom::find(root, "bad-records")?,
            host_paced: dom::find(root, "host-paced")?,
            host_byte: dom::find(root, "host-byte")?,
            restore: dom::find(root, "restore")?,
            restore_text: dom::find(root, "restore-text")?,
        })
    }

    /// The panel as a page opens: nothing connected, nothing to list or restore yet.
    pub fn start(&self, inner: &Shared) {
        self.disconnect.set_disabled(true);
        self.reconnect.set_hidden(true);
        self.bad.set_hidden(true);
        self.bad_list.set_hidden(true);
        self.restore.set_hidden(true);
        refresh(inner, self);
        if serial::serial().is_none() {
            say(self, Some(&serial::SerialError::Unsupported.to_string()));
        }
    }
}

/// Shows `message` under the panel's buttons, or hides the line.
pub(super) fn say(view: &View, message: Option<&str>) {
    view.message.set_text_content(message);
    view.message.set_hidden(message.is_none());
}

/// The page's local storage, if the browser gives it.
pub(super) fn local_storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok().flatten()
}

/// Replaces a select's options with `(value, label)` pairs.
pub(super) fn fill_select(
    select: &HtmlSelectElement,
    options: impl Iterator<Item = (String, String)>,
) -> Result<(), ShellError> {
    let document = dom::document()?;
    dom::clear(select);
    for (value, label) in options {
        let o = document.create_element("option").map_err(|_| ShellError::new("could not make an option"))?;
        o.set_attribute("value", &value).map_err(|_| ShellError::new("could not set an option"))?;
        o.set_text_content(Some(&label));
        select.append_child(&o).map_err(|_| ShellError::new("could not add an option"))?;
    }
    Ok(())
}

/// The status line, the bad-record count and which buttons can be pressed.
pub(super) fn refresh(inner: &Shared, view: &View) {
    let i = inner.borrow();
    let r = &i.rig;
    let now = js::now_ms() - r.t0;
    let text = if i.sim.is_some() {
        i.session.rig_status(now).simulated()
    } else if r.connected || i.session.is_rig() {
        i.session.rig_status(now).summary(&r.label, r.baud, if r.connected { "connected" } else { r.state_text })
    } else if r.port.is_some() {
        format!("Not connected. {} was used before: Reconnect opens it without the chooser.", r.label)
    } else {
        "Not connected. Press Connect to choose the rig's port.".to_string()
    };
    view.status.set_text_content(Some(&text));
    view.connect.set_disabled(r.connected);
    view.disconnect.set_disabled(!r.connected);
    view.reconnect.set_hidden(r.connected || r.port.is_none());
    view.download.set_disabled(i.session.recording().is_none());
    let bad = i.session.log().stats.bad;
    view.bad.set_hidden(bad == 0);
    view.bad.set_text_content(Some(&format!("{bad} bad record{}", if bad == 1 { "" } else { "s" })));
}
