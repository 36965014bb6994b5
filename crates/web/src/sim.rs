//! The simulated rig, live, and the scene editor.
//!
//! The core's [`Simulator`] plays the rig: a timer asks it for the readings that are due (its
//! servo's settle time per step) as the bytes of our firmware's dialect, and they go into a
//! simulated source through [`Session::push_bytes`], the path a real rig's bytes take. The page
//! starts it on first open, so a classroom's map moves at once; opening a file or connecting a
//! rig stops it. The editor changes the scene (the rules are the core's [`sonarmap_sim::edit`])
//! and restarts the rig on the new scene with one sweep drawn at once, so the map and the
//! Clusters table follow every change; a deletion instead changes the scene under the running
//! rig, so the Objects table sees the object go as it would in a room. A new scene, or the demo when the scene is turned off,
//! replaces the source like a file does ([`Inner::replace_source`]): the user's parameters,
//! layers, Sweeps, ground-truth toggle and zoom all stay.

use std::cell::RefCell;
use std::rc::{Rc, Weak};

use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use web_sys::{Element, HtmlButtonElement, HtmlElement, HtmlInputElement, HtmlSelectElement};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::js;
use super::Inner;
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::excerpt::excerpt;
use sonarmap_sim::{NewObject, Scene, Simulator, MOVING_PRESETS, PRESETS};
use sonarmap_state::session::Session;
use sonarmap_state::source::Source;

/// How often the timer runs, ms.
const TICK_MS: i32 = 50;
/// Most readings emitted in one tick (after the tab was in the background).
const MOST_PER_TICK: usize = 400;
/// Readings of one whole sweep (0–180° in 1° steps), drawn at once when a scene starts.
const FIRST_BURST: usize = 181;
/// The scene choice meaning "no simulator: the recorded demo sweep".
pub const OFF: &str = "off";
/// The default scene.
pub const DEFAULT: &str = "demo";

type Shared = Rc<RefCell<Inner>>;

/// The running simulator. Dropping it stops the timer.
pub struct SimRig {
    sim: Simulator,
    paused: bool,
    t0: f64,
    emitted_ms: f64,
    timer: i32,
    _tick: Closure<dyn FnMut()>,
}

impl Drop for SimRig {
    fn drop(&mut self) {
        if let Some(w) = web_sys::window() {
            w.clear_interval_with_handle(self.timer);
        }
    }
}

/// Starts the rig on a scene choice: a preset at once, a scene's JSON once the objects worker has
/// read it (its parser and checks stay out of the page's module: [`scene_read`] starts it, or
/// says why not: under the Scene panel, or with `at_load` (a link's or the settings' scene) on the
/// page's error line). Returns why a preset's name is no preset.
pub fn choose(inner: &Shared, choice: &str, at_load: bool) -> Result<(), ShellError> {
    if choice.trim_start().starts_with('{') {
        inner.borrow_mut().read_scene(choice, at_load);
        return Ok(());
    }
    let scene = Scene::offered(choice).ok_or_else(|| {
        ShellError::new(format!(
            "No scene called `{}`: the presets are {}, {}.",
            excerpt(choice),
            PRESETS.join(", "),
            MOVING_PRESETS.join(", ")
        ))
    })?;
    start(inner, scene, choice)
}

/// The objects worker's answer about the scene `choice` it was asked to read (`at_load`: a
/// link's or the settings' scene): its numbers ([`sonarmap_sim::wire`]), or why not.
pub fn scene_read(inner: &Shared, choice: String, at_load: bool, answer: Result<Vec<f64>, String>) {
    let scene = answer.and_then(|n| sonarmap_sim::wire::from_numbers(&n).map_err(|e| e.to_string()));
    let Ok(root) = dom::document().map(|d| d.document_element()) else { return };
    let started = scene.map_err(ShellError::new).and_then(|s| start(inner, s, &choice));
    let shown = match started {
        Ok(()) => choice,
        Err(e) if at_load => {
            if let Some(el) = root.as_ref().and_then(|r| dom::find_optional::<HtmlElement>(r, "error")) {
                el.set_text_content(Some(&format!("Link setting skipped: {e}")));
                el.set_hidden(false);
            }
            inner.borrow_mut().scene_choice = OFF.into();
            OFF.into()
        }
        Err(e) => {
            say_in_panel(Some(&e.to_string()));
            return;
        }
    };
    if let Some(root) = root {
        let _ = fill_presets(&root, &shown);
    }
    if shown != OFF {
        say_in_panel(None);
    }
}

/// A Load scene file's text, if it is a scene's JSON; else the message why not (quoting only its
/// start).
fn scene_from_file(name: &str, text: &str) -> Result<(), String> {
    if text.trim_start().starts_with('{') {
        return Ok(());
    }
    Err(format!(
        "{} is not a scene file (Save scene writes one: a JSON object); it begins `{}`.",
        excerpt(name),
        excerpt(text)
    ))
}

/// Starts the simulated rig on `scene` (stopping one already running), remembered as `choice`.
pub fn start(inner: &Shared, scene: Scene, choice: &str) -> Result<(), ShellError> {
    let window = web_sys::window().ok_or(ShellError::new("no window"))?;
    let mut sim = Simulator::new(scene.clone(), 1);
    let burst = sim.bytes_for(Dialect::Sonarmap, FIRST_BURST).map_err(|e| ShellError::new(e.to_string()))?;
    let emitted_ms = sim.settle_ms() * FIRST_BURST as f64;
    {
        let mut i = inner.borrow_mut();
        // The simulator speaks our firmware's dialect in cm, whatever the decoder preferences.
        let config = DecoderConfig { dialect: Dialect::Sonarmap, ..DecoderConfig::default() };
        let title = if scene.name.is_empty() { "custom scene".to_string() } else { scene.name.clone() };
        let source = Source::simulated(&format!("simulated rig · {title}"), config, scene.true_objects());
        i.replace_source(source, None).map_err(ShellError::new)?;
        i.session.push_bytes(&burst, 0.0);
        i.scene_choice = choice.to_string();
        // A scene the objects worker is still reading is superseded.
        if let Some(o) = i.objects.as_mut() {
            o.scene = None;
        }
    }
    let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
    let tick = Closure::<dyn FnMut()>::new(move || {
        if let Some(inner) = weak.upgrade() {
            step(&inner);
        }
    });
    let timer = window
        .set_interval_with_callback_and_timeout_and_arguments_0(tick.as_ref().unchecked_ref(), TICK_MS)
        .map_err(|_| ShellError::new("could not start the simulator's timer"))?;
    // The simulated time runs from where the first sweep ended.
    let t0 = js::now_ms() - emitted_ms;
    // Someone who asked their system for less motion gets the first sweep still: Resume plays it.
    let paused = prefers_reduced_motion();
    inner.borrow_mut().sim = Some(SimRig { sim, paused, t0, emitted_ms, timer, _tick: tick });
    if let Ok(doc) = dom::document() {
        if let Some(b) = doc.get_element_by_id("sim-pause") {
            b.set_text_content(Some(if paused { "Resume" } else { "Pause" }));
        }
    }
    inner.borrow_mut().redraw_next_frame();
    Ok(())
}

/// True when the user's system asks for reduced motion (`prefers-reduced-motion: reduce`).
pub fn prefers_reduced_motion() -> bool {
    // Through `js` rather than web-sys's MediaQueryList (one call; no extra binding feature).
    let Some(window) = web_sys::window() else { return false };
    js::call(&window, "matchMedia", &[JsValue::from_str("(prefers-reduced-motion: reduce)")])
        .is_ok_and(|m| js::get(&m, "matches").as_bool() == Some(true))
}

/// One tick: the readings due since the last, into the session.
fn step(inner: &Shared) {
    let mut i = inner.borrow_mut();
    let Some(rig) = i.sim.as_mut().filter(|r| !r.paused) else { return };
    let now = js::now_ms() - rig.t0;
    let settle = rig.sim.settle_ms();
    let due = (((now - rig.emitted_ms) / settle).floor().max(0.0) as usize).min(MOST_PER_TICK);
    if due == 0 {
        return;
    }
    let Ok(bytes) = rig.sim.bytes_for(Dialect::Sonarmap, due) else { return };
    rig.emitted_ms = rig.emitted_ms.max(now - settle * MOST_PER_TICK as f64) + settle * due as f64;
    let t = rig.emitted_ms;
    i.session.push_bytes(&bytes, t);
    i.redraw_next_frame();
}

/// The scene the simulator plays, if it runs.
fn running_scene(inner: &Shared) -> Option<Scene> {
    inner.borrow().sim.as_ref().map(|r| r.sim.scene().clone())
}

/// Names an edited preset "custom scene" (it is no longer the preset).
fn renamed(scene: &mut Scene) {
    let name = scene.name.as_str();
    if name.is_empty() || PRESETS.contains(&name) || MOVING_PRESETS.contains(&name) {
        scene.name = "custom scene".into();
    }
}

/// Applies an edit to the running scene and restarts the rig on the result.
fn edit(inner: &Shared, change: impl FnOnce(&mut Scene)) -> Result<(), ShellError> {
    let Some(mut scene) = running_scene(inner) else { return Ok(()) };
    change(&mut scene);
    renamed(&mut scene);
    let choice = scene.to_json();
    start(inner, scene, &choice)?;
    if let Some(root) = dom::document()?.document_element() {
        fill_presets(&root, &choice)?;
    }
    Ok(())
}

/// Changes the scene the rig plays without restarting it (a deletion): the simulator keeps its
/// servo and clock and the session its sweeps, so the object memory sees the object go (missed
/// sweep after sweep, then gone) as it would in a real room.
fn edit_in_place(inner: &Shared, change: impl FnOnce(&mut Scene)) -> Result<(), ShellError> {
    let Some(mut scene) = running_scene(inner) else { return Ok(()) };
    change(&mut scene);
    renamed(&mut scene);
    let choice = scene.to_json();
    {
        let mut i = inner.borrow_mut();
        let truth = scene.true_objects();
        if let Some(rig) = i.sim.as_mut() {
            rig.sim.set_scene(scene);
        }
        i.session.set_truth(truth);
        i.scene_choice = choice.clone();
        i.redraw_next_frame();
    }
    if let Some(root) = dom::document()?.document_element() {
        fill_presets(&root, &choice)?;
    }
    Ok(())
}

/// Writes the ground-truth panel: each true object's fate and errors, and the counts.
pub fn update_truth(root: &Element, session: &Session) {
    let (Some(panel), Some(body), Some(summary)) = (
        dom::find_optional::<HtmlElement>(root, "truth-panel"),
        dom::find_optional::<HtmlElement>(root, "truth-body"),
        dom::find_optional::<HtmlElement>(root, "truth-summary"),
    ) else {
        return;
    };
    let Some([chosen, mean, arc]) = session.truth_reports() else {
        panel.set_hidden(true);
        return;
    };
    panel.set_hidden(false);
    let Ok(doc) = dom::document() else { return };
    dom::clear(&body);
    let cm = |e: Option<f64>| e.map_or("—".to_string(), |v| sonarmap_core::numfmt::floatfmt::fixed(v, 1));
    // The tracking's measures (the objects worker's, as of its last answer): a line, and the
    // tracks that followed each true object, by its index among the scene's objects.
    let measures = session.tracking_measures();
    if let Some(line) = dom::find_optional::<HtmlElement>(root, "truth-tracking") {
        line.set_text_content(measures.first().map(String::as_str));
        line.set_hidden(measures.is_empty());
    }
    let things = session.truth().iter().enumerate().filter(|(_, o)| !o.is_wall());
    for ((k, o), (index, _)) in chosen.objects.iter().enumerate().zip(things) {
        let tracked = measures.get(1 + index).cloned().unwrap_or_else(|| "—".into());
        let cells = [o.label.clone(), o.fate(), cm(mean.objects[k].error_cm), cm(arc.objects[k].error_cm), tracked];
        let Ok(tr) = doc.create_element("tr") else { return };
        for c in cells {
            if let Ok(td) = doc.create_element("td") {
                td.set_text_content(Some(&c));
                let _ = tr.append_child(&td);
            }
        }
        let _ = body.append_child(&tr);
    }
    summary.set_text_content(Some(&chosen.summary(&mean, &arc)));
}

/// Moves object `object` of the running scene by `(dx, dy)` cm (the editor's drag, from the
/// map's pointer handlers).
pub fn drag(inner: &Shared, object: usize, dx: f64, dy: f64) {
    let _ = edit(inner, |s| s.move_object(object, dx, dy));
}

/// Gives object `object` of the running scene a walk to `to` (cm) at `speed_cm_s` ("Walk to…",
/// then a click on the map) and restarts the rig: it walks from where it stands. Why not (not a
/// round object, a point beyond the scene's limits) goes under the Scene panel.
pub fn walk(inner: &Shared, object: usize, to: sonarmap_core::geometry::Point, speed_cm_s: f64) {
    let why = std::cell::Cell::new(None);
    let _ = edit(inner, |s| why.set(s.set_walk(object, Some(to), speed_cm_s).err()));
    say_in_panel(why.get());
}

/// Shows `message` (or nothing) under the Scene panel.
fn say_in_panel(message: Option<&str>) {
    let el = dom::document().ok().and_then(|d| d.get_element_by_id("scene-message"));
    let Some(el) = el.and_then(|e| e.dyn_into::<HtmlElement>().ok()) else { return };
    el.set_text_content(message);
    el.set_hidden(message.is_none());
}

/// Resizes object `object` of the running scene by `factor` (the editor's wheel).
pub fn scale(inner: &Shared, object: usize, factor: f64) {
    let _ = edit(inner, |s| s.scale_object(object, factor));
}

/// The object of the running scene at `p` (cm) within `within_cm`, while editing.
pub fn pick(inner: &Shared, p: sonarmap_core::geometry::Point, within_cm: f64) -> Option<usize> {
    let i = inner.borrow();
    if !i.editing {
        return None;
    }
    i.sim.as_ref()?.sim.scene().object_at(p, within_cm)
}

/// Keeps the scene panel's listeners alive.
pub struct SceneWiring {
    _listeners: Vec<Listener>,
}

impl SceneWiring {
    /// Binds the Scene panel under `root`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<SceneWiring, ShellError> {
        let preset: HtmlSelectElement = dom::find(root, "scene-preset")?;
        let message: HtmlElement = dom::find(root, "scene-message")?;
        let say = {
            let message = message.clone();
            move |m: Option<&str>| {
                message.set_text_content(m);
                message.set_hidden(m.is_none());
            }
        };
        let mut l = Vec::new();
        {
            let (inner, select, say) = (inner.clone(), preset.clone(), say.clone());
            l.push(Listener::new(&preset, "change", move |_| {
                let choice = select.value();
                if choice == OFF {
                    let mut i = inner.borrow_mut();
                    let shown = i.replace_source(Source::demo(), None);
                    i.scene_choice = OFF.into();
                    let _ = i.redraw();
                    say(shown.err().as_deref());
                    return;
                }
                match choose(&inner, &choice, false) {
                    Ok(()) => say(None),
                    Err(e) => say(Some(&e.to_string())),
                }
            })?);
        }
        {
            let button: HtmlButtonElement = dom::find(root, "sim-pause")?;
            let (inner2, b) = (inner.clone(), button.clone());
            l.push(Listener::new(&button, "click", move |_| {
                let mut i = inner2.borrow_mut();
                let Some(rig) = i.sim.as_mut() else { return };
                rig.paused = !rig.paused;
                if !rig.paused {
                    // Resume where it stopped: no burst of the readings "missed" while paused.
                    rig.t0 = js::now_ms() - rig.emitted_ms;
                }
                b.set_text_content(Some(if rig.paused { "Resume" } else { "Pause" }));
            })?);
        }
        for kind in ["can", "person", "box", "wall"] {
            let button: HtmlButtonElement = dom::find(root, &format!("add-{kind}"))?;
            let (inner, say) = (inner.clone(), say.clone());
            l.push(Listener::new(&button, "click", move |_| {
                let Some(new) = NewObject::parse(kind) else { return };
                if running_scene(&inner).is_none() {
                    say(Some("Choose a simulated scene first (Scene, above)."));
                    return;
                }
                // Somewhere free ahead of the rig, a little to one side each time.
                let n = running_scene(&inner).map_or(0, |s| {
                    s.objects.iter().filter(|o| !matches!(o, sonarmap_sim::Object::Wall { .. })).count()
                });
                let at = sonarmap_core::geometry::Point::from_polar(
                    70.0 + 10.0 * (n % 5) as f64,
                    60.0 + 13.0 * (n % 5) as f64,
                );
                let added = std::cell::Cell::new(None);
                let _ = edit(&inner, |s| added.set(s.add_object(new, at)));
                inner.borrow_mut().selected = added.get();
                say(None);
            })?);
        }
        {
            let inner2 = inner.clone();
            let button: HtmlButtonElement = dom::find(root, "scene-delete")?;
            let say = say.clone();
            l.push(Listener::new(&button, "click", move |_| {
                let selected = inner2.borrow_mut().selected.take();
                match selected {
                    Some(k) => {
                        let _ = edit_in_place(&inner2, |s| s.remove_object(k));
                    }
                    None => say(Some("Pick an object first: tick Edit the scene, then click one on the map.")),
                }
            })?);
        }
        l.extend(bind_walk(root, inner, say.clone())?);
        for (id, factor) in [("scene-bigger", 1.25), ("scene-smaller", 0.8)] {
            let button: HtmlButtonElement = dom::find(root, id)?;
            let inner2 = inner.clone();
            l.push(Listener::new(&button, "click", move |_| {
                let selected = inner2.borrow().selected;
                if let Some(k) = selected {
                    let _ = edit(&inner2, |s| s.scale_object(k, factor));
                }
            })?);
        }
        {
            let edit_box: HtmlInputElement = dom::find(root, "edit-scene")?;
            let (inner2, b) = (inner.clone(), edit_box.clone());
            l.push(Listener::new(&edit_box, "change", move |_| {
                let mut i = inner2.borrow_mut();
                i.editing = b.checked();
                if !i.editing {
                    i.selected = None;
                }
            })?);
        }
        {
            let truth: HtmlInputElement = dom::find(root, "show-truth")?;
            let (inner2, b) = (inner.clone(), truth.clone());
            l.push(Listener::new(&truth, "change", move |_| {
                let mut i = inner2.borrow_mut();
                i.session.set_show_truth(b.checked());
                let _ = i.redraw();
            })?);
        }
        {
            let button: HtmlButtonElement = dom::find(root, "scene-save")?;
            let (inner2, say) = (inner.clone(), say.clone());
            l.push(Listener::new(&button, "click", move |_| match running_scene(&inner2) {
                Some(scene) => {
                    let name = if scene.name.is_empty() { "scene".to_string() } else { scene.name.replace(' ', "-") };
                    let _ = super::exports::offer_text(&format!("{name}.json"), &scene.to_json(), "application/json");
                }
                None => say(Some("No simulated scene is running.")),
            })?);
        }
        {
            let input: HtmlInputElement = dom::find(root, "scene-file")?;
            let (inner2, say, field) = (inner.clone(), say.clone(), input.clone());
            l.push(Listener::new(&input, "change", move |_| {
                let Some(file) = field.files().and_then(|f| f.get(0)) else { return };
                let (inner3, say) = (inner2.clone(), say.clone());
                wasm_bindgen_futures::spawn_local(async move {
                    let text = js::resolve(file.text().into()).await.ok().and_then(|t| t.as_string());
                    let result = text
                        .ok_or_else(|| format!("Could not read {}.", excerpt(&file.name())))
                        .and_then(|t| scene_from_file(&file.name(), &t).map(|()| t));
                    match result {
                        // Read by the objects worker: the rig starts, or the panel says why not.
                        Ok(t) => inner3.borrow_mut().read_scene(&t, false),
                        Err(e) => say(Some(&e)),
                    }
                });
            })?);
        }
        Ok(SceneWiring { _listeners: l })
    }
}

/// Binds "Walk to…" (the picked round object walks to the map's next click, at the speed in the
/// box) and "Stand still" (its walk taken away).
fn bind_walk(
    root: &Element,
    inner: &Shared,
    say: impl Fn(Option<&str>) + Clone + 'static,
) -> Result<Vec<Listener>, ShellError> {
    let mut l = Vec::new();
    {
        // "Walk to…": the picked round object walks to the map's next click, at the speed
        // in the box; "Stand still" takes its walk away.
        let button: HtmlButtonElement = dom::find(root, "scene-walk")?;
        let speed: HtmlInputElement = dom::find(root, "scene-speed")?;
        let (inner2, say) = (inner.clone(), say.clone());
        l.push(Listener::new(&button, "click", move |_| {
            let v = speed.value_as_number();
            let picked = inner2.borrow().selected;
            let round = picked.filter(|&k| {
                running_scene(&inner2)
                    .is_some_and(|s| matches!(s.objects.get(k), Some(sonarmap_sim::Object::Round { .. })))
            });
            let message = match round {
                None => "Pick a can or a person first: tick Edit the scene, then click one on the map.",
                Some(_) if !(v > 0.0 && v <= sonarmap_sim::walk::MAX_SPEED_CM_S) => {
                    "The speed must be above 0 and at most 1000 cm/s."
                }
                Some(k) => {
                    inner2.borrow_mut().walk_to = Some((k, v));
                    "Now click the map where it should walk to."
                }
            };
            say(Some(message));
        })?);
    }
    {
        let button: HtmlButtonElement = dom::find(root, "scene-stand")?;
        let inner2 = inner.clone();
        l.push(Listener::new(&button, "click", move |_| {
            let picked = inner2.borrow_mut().selected;
            inner2.borrow_mut().walk_to = None;
            if let Some(k) = picked {
                let _ = edit(&inner2, |s| {
                    let _ = s.set_walk(k, None, 0.0);
                });
            }
        })?);
    }
    Ok(l)
}

/// Fills the preset select (the recorded demo sweep last) and shows `choice`.
pub fn fill_presets(root: &Element, choice: &str) -> Result<(), ShellError> {
    let select: HtmlSelectElement = dom::find(root, "scene-preset")?;
    let doc = dom::document()?;
    dom::clear(&select);
    let custom = choice.trim_start().starts_with('{');
    let offered = PRESETS.iter().chain(MOVING_PRESETS);
    let mut options: Vec<(String, String)> = offered.map(|p| (p.to_string(), p.replace('-', " "))).collect();
    if custom {
        options.insert(0, (choice.to_string(), "custom scene (from a link or file)".into()));
    }
    options.push((OFF.into(), "off: the recorded demo sweep".into()));
    for (value, label) in options {
        let o = doc.create_element("option").map_err(|_| ShellError::new("could not make an option"))?;
        let _ = o.set_attribute("value", &value);
        o.set_text_content(Some(&label));
        let _ = select.append_child(&o);
    }
    select.set_value(choice);
    Ok(())
}
