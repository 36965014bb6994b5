//! A panic hook that puts the message on the page and in the console, instead of a silent
//! "unreachable" trap that leaves a dead page.

use std::sync::Once;

/// Installs the hook once.
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let message =
                format!("sonarmap stopped on an internal error — please reload the page and report this: {info}");
            web_sys::console::error_1(&message.clone().into());
            if let Some(el) = web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id("error")) {
                el.set_text_content(Some(&message));
                let _ = el.remove_attribute("hidden");
            }
        }));
    });
}
