//! A scene as a flat list of numbers, for the page: its objects worker reads a scene's JSON
//! ([`Scene::from_json`]: the parser, the checks and their messages) and answers this list, which
//! [`from_numbers`] makes the scene again, so the page's module at load carries no scene parser
//! (issue 18's weight: the walks came into the page, the JSON reader went out to the worker).
//!
//! The list: the name (a text: `track::wire::push_text`), the objects (their count; each its kind
//! — 0 a wall, 1 a box, 2 a round object —, its label (0, or 1 and the text), then a wall's `a`
//! and `b`, a box's centre, width, depth and turn, a round object's centre and radius and its walk
//! (0, or its speed, its points' count and the points)), the poses (their count, then x, y and
//! heading each), what the rig announces (0 poses, 1 stops, 2 nothing) and the sensor's 14
//! settings. Every number goes as its own bits: the page's scene is the worker's.

use sonarmap_core::pose::Pose;
use sonarmap_core::track::wire::{push_text, read_text, Reader, WireError};

use crate::scene::{Announce, Object, Scene};

/// The sensor's settings in a list (see the module docs).
const SONAR_SETTINGS: usize = 14;

fn push_label(out: &mut Vec<f64>, label: &Option<String>) {
    match label {
        Some(l) => {
            out.push(1.0);
            push_text(out, l);
        }
        None => out.push(0.0),
    }
}

/// `scene` as numbers (the objects worker's answer to a scene's JSON).
pub fn to_numbers(scene: &Scene) -> Vec<f64> {
    let mut out = Vec::new();
    push_text(&mut out, &scene.name);
    out.push(scene.objects.len() as f64);
    for o in &scene.objects {
        match o {
            Object::Wall { a, b, label } => {
                out.push(0.0);
                push_label(&mut out, label);
                out.extend_from_slice(&[a[0], a[1], b[0], b[1]]);
            }
            Object::Box { centre, width, depth, angle_deg, label } => {
                out.push(1.0);
                push_label(&mut out, label);
                out.extend_from_slice(&[centre[0], centre[1], *width, *depth, *angle_deg]);
            }
            Object::Round { centre, radius, label, path } => {
                out.push(2.0);
                push_label(&mut out, label);
                out.extend_from_slice(&[centre[0], centre[1], *radius]);
                push_path(&mut out, path);
            }
        }
    }
    out.push(scene.poses.len() as f64);
    for p in &scene.poses {
        out.extend_from_slice(&[p.x, p.y, p.heading_deg]);
    }
    out.push(match scene.announce {
        Announce::Poses => 0.0,
        Announce::Stops => 1.0,
        Announce::Nothing => 2.0,
    });
    let mut sonar = scene.sonar;
    for i in 0..SONAR_SETTINGS {
        out.push(*sonar.field_mut(i));
    }
    out
}

#[cfg(feature = "paths")]
fn push_path(out: &mut Vec<f64>, path: &Option<crate::walk::Path>) {
    let Some(p) = path else {
        out.push(0.0);
        return;
    };
    out.extend_from_slice(&[1.0, p.speed_cm_s, p.points.len() as f64]);
    for q in &p.points {
        out.extend_from_slice(q);
    }
}

#[cfg(not(feature = "paths"))]
fn push_path(out: &mut Vec<f64>, _path: &Option<crate::walk::Path>) {
    out.push(0.0);
}

/// A walk read back (none in a build without feature `paths`: the list is refused).
#[cfg(feature = "paths")]
fn read_path(r: &mut Reader<'_>) -> Result<Option<crate::walk::Path>, WireError> {
    if r.f64()? == 0.0 {
        return Ok(None);
    }
    let speed_cm_s = r.f64()?;
    let mut points = Vec::new();
    for _ in 0..r.count(2)? {
        points.push([r.f64()?, r.f64()?]);
    }
    Ok(Some(crate::walk::Path { points, speed_cm_s }))
}

#[cfg(not(feature = "paths"))]
fn read_path(r: &mut Reader<'_>) -> Result<Option<crate::walk::Path>, WireError> {
    match r.f64()? {
        0.0 => Ok(None),
        _ => Err(WireError),
    }
}

fn read_label(r: &mut Reader<'_>) -> Result<Option<String>, WireError> {
    Ok(if r.f64()? == 0.0 { None } else { Some(read_text(r)?) })
}

/// The scene [`to_numbers`] wrote, or `WireError` for a list it did not write.
pub fn from_numbers(data: &[f64]) -> Result<Scene, WireError> {
    let mut r = Reader::new(data);
    let mut scene = Scene::new(&read_text(&mut r)?, Vec::new());
    for _ in 0..r.count(2)? {
        let kind = r.f64()?;
        let label = read_label(&mut r)?;
        let mut v = |n: usize| -> Result<Vec<f64>, WireError> { (0..n).map(|_| r.f64()).collect() };
        scene.objects.push(if kind == 0.0 {
            let p = v(4)?;
            Object::Wall { a: [p[0], p[1]], b: [p[2], p[3]], label }
        } else if kind == 1.0 {
            let p = v(5)?;
            Object::Box { centre: [p[0], p[1]], width: p[2], depth: p[3], angle_deg: p[4], label }
        } else {
            let p = v(3)?;
            Object::Round { centre: [p[0], p[1]], radius: p[2], label, path: read_path(&mut r)? }
        });
    }
    for _ in 0..r.count(3)? {
        scene.poses.push(Pose { x: r.f64()?, y: r.f64()?, heading_deg: r.f64()? });
    }
    scene.announce = [Announce::Poses, Announce::Stops, Announce::Nothing][r.usize()?.min(2)];
    for i in 0..SONAR_SETTINGS {
        *scene.sonar.field_mut(i) = r.f64()?;
    }
    if r.done() {
        Ok(scene)
    } else {
        Err(WireError)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_the_page_offers_and_a_tour_come_back_whole() {
        let mut names: Vec<&str> = crate::PRESETS.to_vec();
        names.extend(crate::MOVING_PRESETS);
        names.extend(crate::TOURS);
        for name in names {
            let mut scene = Scene::named(name).expect("named");
            // Every sensor setting its own value, each not a short decimal.
            for i in 0..SONAR_SETTINGS {
                *scene.sonar.field_mut(i) = 0.1 * (i + 1) as f64 + f64::EPSILON;
            }
            let numbers = to_numbers(&scene);
            assert_eq!(from_numbers(&numbers), Ok(scene.clone()), "{name}");
            assert_eq!(from_numbers(&numbers[..numbers.len() - 1]), Err(WireError), "{name}: cut short");
            let mut longer = numbers.clone();
            longer.push(0.0);
            assert_eq!(from_numbers(&longer), Err(WireError), "{name}: too long");
        }
    }
}
