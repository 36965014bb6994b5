//! A scene's surfaces as plain lines, for the firmware-in-the-loop harness.
//!
//! `firmware/emulator/rig.c` runs the real firmware in simavr and plays the HC-SR04 to it; it
//! must hear the same room as the page's simulated rig, so that the two rigs can be compared on
//! one scene. C cannot read the scene's JSON easily, and hand-copying the presets into C would
//! let them drift apart, so the CLI prints what the sensor model casts its rays at (`sonarmap
//! simulate --scene PRESET --print-shapes`), one surface per line, numbers in Rust's
//! shortest round-trip form (C's `strtod` reads back the same `f64`):
//!
//! ```text
//! # sonarmap shapes v1
//! name three-cans
//! pose 0 0 0                 the rig's pose for the first sweep: x, y (cm), heading (deg)
//! beam 7.5 0.5               the main lobe's half width and the ray spacing (deg)
//! range 2 400                no echo nearer or farther than this (cm)
//! specular 37.5              flat faces echo within this angle of their normal (deg)
//! circle 56.6 56.6 3.3       a round object: centre x, y and radius (cm)
//! segment -150 120 150 120   a flat face (a wall, or one of a box's four): two ends (cm)
//! ```
//!
//! Only the noise-free main lobe is described: the harness models the geometry (see
//! [`super::SonarConfig::true_range`]), not the sensor's noise, lobes, dropouts or ghosts.

use std::fmt::Write;

use super::scene::Scene;
use super::sonar::Shapes;

/// The first line of the text.
pub const MAGIC: &str = "# sonarmap shapes v1";

/// The scene's surfaces and sensor geometry as plain lines (see the module docs).
pub fn plain_text(scene: &Scene) -> String {
    let pose = scene.pose_for_sweep(0);
    let s = &scene.sonar;
    let name: String = scene.name.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    let mut out = format!("{MAGIC}\nname {}\n", name.trim());
    // Writing to a String cannot fail.
    let _ = writeln!(out, "pose {} {} {}", pose.x, pose.y, pose.heading_deg);
    let _ = writeln!(out, "beam {} {}", s.half_width_deg, s.ray_step_deg);
    let _ = writeln!(out, "range {} {}", s.min_range_cm, s.max_range_cm);
    let _ = writeln!(out, "specular {}", s.specular_limit_deg);
    let shapes = Shapes::of(scene);
    for &(c, r) in shapes.circles() {
        let _ = writeln!(out, "circle {} {} {}", c.x, c.y, r);
    }
    for &(a, b, _) in shapes.segments() {
        let _ = writeln!(out, "segment {} {} {} {}", a.x, a.y, b.x, b.y);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PRESETS;

    #[test]
    fn every_preset_prints_its_surfaces() {
        for name in PRESETS {
            let scene = Scene::preset(name).expect("a preset");
            let text = plain_text(&scene);
            let lines: Vec<&str> = text.lines().collect();
            assert_eq!(lines[0], MAGIC);
            assert!(lines[1].starts_with("name "), "{name}");
            let count = |w: &str| lines.iter().filter(|l| l.starts_with(w)).count();
            let shapes = Shapes::of(&scene);
            assert_eq!(count("circle "), shapes.circles().len(), "{name}");
            assert_eq!(count("segment "), shapes.segments().len(), "{name}");
            for l in &lines[2..] {
                let words: Vec<&str> = l.split(' ').collect();
                let numbers = match words[0] {
                    "pose" | "circle" => 3,
                    "beam" | "range" => 2,
                    "specular" => 1,
                    "segment" => 4,
                    other => panic!("{name}: unexpected line {other}"),
                };
                assert_eq!(words.len(), numbers + 1, "{name}: {l}");
                assert!(words[1..].iter().all(|w| w.parse::<f64>().is_ok_and(f64::is_finite)), "{name}: {l}");
            }
        }
    }

    #[test]
    fn numbers_read_back_exactly() {
        let scene = Scene::preset("three-cans").expect("a preset");
        let text = plain_text(&scene);
        let first = text.lines().find(|l| l.starts_with("circle ")).expect("a can");
        let v: Vec<f64> = first.split(' ').skip(1).map(|w| w.parse().expect("a number")).collect();
        let (c, r) = Shapes::of(&scene).circles()[0];
        assert_eq!(v, vec![c.x, c.y, r]);
    }

    #[test]
    fn the_corridor_starts_at_its_first_pose() {
        let scene = Scene::preset("corridor").expect("a preset");
        let p = scene.poses[0];
        assert!(plain_text(&scene).contains(&format!("\npose {} {} {}\n", p.x, p.y, p.heading_deg)));
    }
}
