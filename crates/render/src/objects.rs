//! The objects that persist across sweeps (as the page gets them from its objects worker:
//! [`ObjectView`]s) on the map: a ring at
//! each one's position with its id beside it, and for a moving one its trail and a heading line
//! as long as a second of its motion (never shorter than the ring, so a slow walker's heading
//! shows).
//!
//! Drawn over the clusters, in a colour no cluster uses, and only when there are objects: a ring
//! and a label each and one mark of lines, nothing against the 100k-particle
//! frame. An object missing or gone is drawn faintly, as it fades from the memory.

use sonarmap_core::geometry::Point;
use sonarmap_core::track::wire::ObjectView;
use sonarmap_core::track::ObjectState;

use crate::font::Anchor;
use crate::style;
use crate::view::View;
use crate::Mark;

/// The ring's radius and the label's cap height, CSS px.
const RING_PX: f32 = 9.0;
const LABEL_PX: f32 = 9.0;

/// The marks of `objects` in `view` (none without objects).
pub fn object_marks(view: &View, objects: &[ObjectView]) -> Vec<Mark> {
    if objects.is_empty() {
        return Vec::new();
    }
    let d = view.dpr;
    // A ring and a label per object (tens of them), the trails and headings first, under
    // them: plain code, which the page's module carries.
    let (mut out, mut paths) = (Vec::with_capacity(2 * objects.len() + 1), Vec::new());
    for o in objects {
        let p = o.pos;
        let at = view.to_px(p);
        let alpha = if matches!(o.state, ObjectState::Missing | ObjectState::Gone) { 0.45 } else { 1.0 };
        if o.moving {
            if o.trail.len() >= 2 {
                let mut trail = Vec::with_capacity(o.trail.len());
                for q in &o.trail {
                    trail.push(view.to_px(*q));
                }
                paths.push(trail);
            }
            // Where a second of its velocity takes it.
            let ahead = view.to_px(Point::new(p.x + o.velocity.x, p.y + o.velocity.y));
            let (vx, vy) = (ahead.0 - at.0, ahead.1 - at.1);
            let len = (vx * vx + vy * vy).sqrt();
            let k = if len > 0.0 { (2.0 * RING_PX * d).max(len) / len } else { 0.0 };
            paths.push(vec![at, (at.0 + k * vx, at.1 + k * vy)]);
        }
        out.push(Mark::Discs {
            centres: vec![at],
            radius: RING_PX * d,
            colour: style::OBJECT,
            alpha,
            filled: false,
            outline: Some((style::OBJECT, 1.5 * d)),
        });
        out.push(Mark::Text {
            at: (at.0 + RING_PX * d, at.1 - RING_PX * d),
            text: o.id.to_string(),
            size: LABEL_PX * d,
            anchor: Anchor::Start,
            colour: style::OBJECT,
            alpha,
        });
    }
    if !paths.is_empty() {
        out.insert(0, Mark::Lines { paths, colour: style::OBJECT, alpha: 0.8, width: 1.5 * d });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::track::{Detection, ObjectMemory, SweepInput, TrackParams};

    /// The objects after `sweeps` sweeps that each see one cluster at `at(k)`, 5.4 s apart.
    fn objects(sweeps: usize, at: impl Fn(usize) -> Point) -> Vec<ObjectView> {
        let mut m = ObjectMemory::new(TrackParams::default());
        for k in 0..sweeps {
            let t_s = 5.4 * k as f64;
            let detections = vec![Detection { pos: at(k), weight: 9, t_s, cluster: 1 }];
            m.update(&SweepInput {
                index: k,
                vantage: 0,
                origin: Point::new(0.0, 0.0),
                t_s,
                detections,
                rays: Vec::new(),
            });
        }
        m.objects().iter().map(ObjectView::of).collect()
    }

    fn texts(marks: &[Mark]) -> Vec<&str> {
        marks.iter().filter_map(|m| if let Mark::Text { text, .. } = m { Some(text.as_str()) } else { None }).collect()
    }

    #[test]
    fn no_objects_no_marks() {
        assert!(object_marks(&View::fit(800, 600, 1.0, 400.0), &[]).is_empty());
    }

    #[test]
    fn a_still_object_is_a_ring_and_its_id_and_a_walker_has_a_trail_and_a_heading() {
        let view = View::fit(800, 600, 2.0, 400.0);
        let still = object_marks(&view, &objects(3, |_| Point::new(50.0, 100.0)));
        assert_eq!(texts(&still), ["1"]);
        assert!(still.iter().any(|m| matches!(m, Mark::Discs { centres, .. } if centres.len() == 1)));
        assert!(!still.iter().any(|m| matches!(m, Mark::Lines { .. })), "no trail for a still one");
        let walker = objects(5, |k| Point::new(-200.0 + 25.0 * 5.4 * k as f64, 150.0));
        assert!(walker[0].moving, "{:?}", walker[0]);
        let marks = object_marks(&view, &walker);
        let Some(Mark::Lines { paths, .. }) = marks.iter().find(|m| matches!(m, Mark::Lines { .. })) else {
            panic!("a trail: {marks:?}")
        };
        assert_eq!(paths.len(), 2, "the trail and the heading");
        assert_eq!(paths[0].len(), 5);
        // The heading points along +x (the walk's direction) from the object.
        let (from, to) = (paths[1][0], paths[1][1]);
        assert!(to.0 - from.0 > 2.0 * RING_PX && (to.1 - from.1).abs() < 1.0, "{from:?} → {to:?}");
    }
}
