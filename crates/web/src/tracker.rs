//! The page's end of the objects worker (`www/objects.js`, which runs the state crate's
//! [`sonarmap_state::tracker::Tracker`] in the large-file worker's module, feature `objects`):
//! the object memory's update, checkpoints and exports run there, off the page's thread and
//! out of the page's module at load (issue 18's weight: see README "Objects in the page").
//!
//! The worker is started the first time the session has a message for it (a finished sweep:
//! the simulated rig's first after 5 s, a file's at its open), then kept. The session writes
//! the messages ([`Session::take_object_messages`](sonarmap_state::session::Session)); each is
//! posted here as a `Float64Array` (its buffer transferred), in the frame after the draw that
//! queued them. Its answers are the objects after
//! a sweep (then the page draws again, in the next frame) or an export's text
//! (offered as a download under the name the click chose).

use std::cell::RefCell;
use std::rc::{Rc, Weak};

use js_sys::Float64Array;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{MessageEvent, Worker, WorkerOptions, WorkerType};

use super::{js, Inner};

/// The worker, once started, and what it was asked to export.
pub struct ObjectsWorker {
    worker: Option<Worker>,
    on_message: Closure<dyn FnMut(MessageEvent)>,
    /// The export asked for last and not answered yet: the request's number, the file's name
    /// and type (a click before the answer replaces it).
    report: Option<(u32, String, &'static str)>,
    /// The scene's JSON the worker was asked to read last and has not answered yet, and whether
    /// a link or the settings gave it (a later choice replaces it: its answer is dropped).
    pub scene: Option<(String, bool)>,
    /// Scenes posted and not answered yet: the worker answers in order, so the answer that
    /// brings this to 0 is the last one asked for's (an earlier one's answer is dropped).
    scenes_pending: u32,
}

impl Drop for ObjectsWorker {
    fn drop(&mut self) {
        if let Some(w) = self.worker.take() {
            w.set_onmessage(None);
            w.terminate();
        }
    }
}

/// Gives `inner` its objects worker's handler (once, when the app is made; the worker itself
/// starts with the first message).
pub fn attach(inner: &Rc<RefCell<Inner>>) {
    let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
    let on_message = Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
        let Some(inner) = weak.upgrade() else { return };
        let data = e.data();
        // A scene read (`{ scene }`: its numbers, `{ sceneError }`: why not) starts the rig.
        let (numbers, error) = (js::get(&data, "scene"), js::get(&data, "sceneError").as_string());
        if numbers.is_instance_of::<Float64Array>() || error.is_some() {
            let asked = inner.borrow_mut().objects.as_mut().and_then(|o| {
                o.scenes_pending = o.scenes_pending.saturating_sub(1);
                if o.scenes_pending == 0 {
                    o.scene.take()
                } else {
                    None
                }
            });
            if let Some((choice, at_load)) = asked {
                let answer = error.map_or_else(|| Ok(Float64Array::from(numbers).to_vec()), Err);
                super::sim::scene_read(&inner, choice, at_load, answer);
            }
            return;
        }
        inner.borrow_mut().objects_answered(&data);
    });
    inner.borrow_mut().objects =
        Some(ObjectsWorker { worker: None, on_message, report: None, scene: None, scenes_pending: 0 });
}

impl ObjectsWorker {
    /// The worker, started if need be.
    fn started(&mut self) -> Option<&Worker> {
        if self.worker.is_none() {
            let options = WorkerOptions::new();
            options.set_type(WorkerType::Module);
            match Worker::new_with_options("objects.js", &options) {
                Ok(w) => {
                    w.set_onmessage(Some(self.on_message.as_ref().unchecked_ref()));
                    self.worker = Some(w);
                }
                Err(e) => web_sys::console::error_2(&"sonarmap: no objects worker:".into(), &e),
            }
        }
        self.worker.as_ref()
    }
}

impl Inner {
    /// Asks the objects worker to read the scene `text` (a scene's JSON; `at_load`: a link's or
    /// the settings'): `sim::scene_read` takes its answer.
    pub fn read_scene(&mut self, text: &str, at_load: bool) {
        let Some(o) = self.objects.as_mut() else { return };
        o.scene = Some((text.to_string(), at_load));
        if let Some(w) = o.started() {
            if w.post_message(&JsValue::from_str(text)).is_ok() {
                o.scenes_pending += 1;
            }
        }
    }

    /// Posts the session's messages for the objects worker, starting it if need be.
    pub fn post_objects(&mut self) {
        let messages = self.session.take_object_messages();
        let Some(o) = self.objects.as_mut().filter(|_| !messages.is_empty()) else { return };
        let Some(w) = o.started() else { return };
        for m in messages {
            let array = Float64Array::from(&m[..]);
            let _ = w.post_message_with_transfer(&array, &js_sys::Array::of1(&array.buffer()));
        }
    }

    /// Asks the worker for the objects' export, offered as `name` (`mime`) when it answers.
    pub fn request_objects_export(&mut self, json: bool, name: String, mime: &'static str) {
        let id = self.session.request_objects_report(json);
        if let Some(o) = self.objects.as_mut() {
            o.report = Some((id, name, mime));
        }
        self.post_objects();
    }

    /// The worker's answer `data`: objects (drawn in the next frame), an
    /// export's text (offered), or its error (on the console).
    fn objects_answered(&mut self, data: &JsValue) {
        if let Some(array) = data.dyn_ref::<Float64Array>() {
            match self.session.receive_objects(&array.to_vec()) {
                Ok(true) => self.redraw_for_objects(),
                Ok(false) => {}
                // A fixed text: the error's own message stays out of the page's module.
                Err(_) => {
                    web_sys::console::error_1(&"sonarmap: an answer of the objects worker could not be read".into())
                }
            }
        } else if let (Some(id), Some(text)) = (js::get(data, "report").as_f64(), js::get(data, "text").as_string()) {
            let asked = self.objects.as_mut().and_then(|o| o.report.take_if(|r| f64::from(r.0) == id));
            if let Some((_, name, mime)) = asked {
                let _ = super::exports::offer_text(&name, &text, mime);
            }
        } else {
            web_sys::console::error_2(&"sonarmap: the objects worker:".into(), &js::get(data, "error"));
        }
    }
}
