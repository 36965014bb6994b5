//! Walls as lines: a landmark that fixes only its distance along its normal.
//!
//! A wall seen obliquely is a long cluster whose echoes do not stay put as the rig moves (each
//! comes from the nearest point in the beam), so its centroid is no landmark. But all of its
//! echoes lie on one line: the wall turned by half a beam about the rig, towards the side the
//! cluster lies on (a ray half a beam off the servo's bearing meets the wall first, squarer). Its
//! distance from the rig is the wall's own, and its direction, turned back by half a beam, is the
//! wall's. So an oblique wall is a line landmark: it fixes the heading and the rig's distance
//! from the wall, and says nothing about where along the wall the rig stood. Two parallel walls
//! (a corridor) fix the heading and the across; only point landmarks fix the along, and
//! [`super::line_search`] wants that fixed twice over (a corridor is the same everywhere along
//! its length, and one object along it may have moved).
//!
//! A cluster seen square-on (its ranges as near at one end as at the other) may be a wall or a
//! small object's arc: it is no line, and stays a point.

use super::fit::Pair;
use crate::geometry::{sin_cos_deg, Point};
use crate::pose::Pose;

/// A line landmark: the points p with p · n = `dist_cm`, n the unit vector at `normal_deg`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Its normal's direction, degrees (in a stop's rig frame it points from the rig to the wall).
    pub normal_deg: f64,
    /// Its offset along the normal from the frame's origin, cm.
    pub dist_cm: f64,
    /// Certainty: its particles.
    pub weight: f64,
}

/// The line's arm, cm: a turn of one radian of a line counts as this far off (a wall's echoes
/// span about its distance, so a turn moves them about this much).
pub const ARM_CM: f64 = 50.0;

/// Two lines within this turn of each other may be one wall, degrees.
pub const TURN_GATE_DEG: f64 = 5.0;

/// The wrapped difference a − b, degrees in [−180, 180).
pub fn turn(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}

impl Line {
    /// The line placed by `pose` (the rig frame's place in the world).
    pub fn placed(&self, pose: &Pose) -> Line {
        let a = self.normal_deg + pose.heading_deg;
        let (s, c) = sin_cos_deg(a);
        Line { normal_deg: a, dist_cm: self.dist_cm + c * pose.x + s * pose.y, ..*self }
    }

    /// How far `p` lies off the line, cm (signed, along the normal).
    pub fn off(&self, p: Point) -> f64 {
        let (s, c) = sin_cos_deg(self.normal_deg);
        c * p.x + s * p.y - self.dist_cm
    }

    /// The wall behind a cluster's echoes `pts` (rig frame), when they lie on a line seen
    /// obliquely (see the module docs); `half_beam_deg` is half the sonar's beam.
    pub fn from_echoes(pts: &[Point], half_beam_deg: f64) -> Option<Line> {
        let n = pts.len() as f64;
        if pts.len() < 4 {
            return None;
        }
        let (mx, my) = pts.iter().fold((0.0, 0.0), |(x, y), p| (x + p.x / n, y + p.y / n));
        let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
        for p in pts {
            let (dx, dy) = (p.x - mx, p.y - my);
            (xx, yy, xy) = (xx + dx * dx / n, yy + dy * dy / n, xy + dx * dy / n);
        }
        // The principal axes: along (major) and across (minor) the echoes.
        let mean = (xx + yy) / 2.0;
        let root = libm::sqrt(((xx - yy) / 2.0).powi(2) + xy * xy);
        let (major, minor) = (libm::sqrt(mean + root), libm::sqrt((mean - root).max(0.0)));
        // Ranges against bearings: their slope tells an oblique wall from an arc.
        let b: Vec<f64> = pts.iter().map(|p| libm::atan2(p.y, p.x).to_degrees()).collect();
        let b0 = b.iter().sum::<f64>() / n;
        let r0 = pts.iter().map(|p| p.range()).sum::<f64>() / n;
        let (mut bb, mut br, mut lo, mut hi) = (0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for (p, &b) in pts.iter().zip(&b) {
            (bb, br) = (bb + (b - b0) * (b - b0), br + (b - b0) * (p.range() - r0));
            (lo, hi) = (lo.min(b), hi.max(b));
        }
        let rise = br / bb.max(1e-9) * (hi - lo);
        if minor > 3.0 || major < 5.0 || rise.abs() < (0.04 * r0).max(3.0) {
            return None;
        }
        let axis = 0.5 * libm::atan2(2.0 * xy, xx - yy);
        let mut normal = axis.to_degrees() + 90.0;
        let (s, c) = sin_cos_deg(normal);
        if c * mx + s * my < 0.0 {
            normal += 180.0;
        }
        let (s, c) = sin_cos_deg(normal);
        let dist_cm = c * mx + s * my;
        // Ranges rising with the bearing: the echoes lie counterclockwise of the wall's normal,
        // and their line is the wall turned half a beam that way.
        let normal_deg = turn(normal - half_beam_deg * rise.signum(), 0.0);
        Some(Line { normal_deg, dist_cm, weight: n })
    }
}

/// One line correspondence: the stop's line (rig frame) and the map's (world).
pub type LinePair = (Line, Line);

/// The pose that best lays `points` and `lines` onto their partners from `start`: weighted least
/// squares by Gauss–Newton (each point's offset, each line's turn at [`ARM_CM`] and its offset
/// along the map line's normal); `None` when they leave the pose undetermined.
pub fn fit_mixed(start: Pose, points: &[Pair], lines: &[LinePair]) -> Option<Pose> {
    let mut pose = start;
    for _ in 0..6 {
        let (mut h, mut g) = ([[0.0f64; 3]; 3], [0.0f64; 3]);
        let mut add = |j: [f64; 3], r: f64, w: f64| {
            for a in 0..3 {
                g[a] += w * j[a] * r;
                for b in 0..3 {
                    h[a][b] += w * j[a] * j[b];
                }
            }
        };
        let (s, c) = sin_cos_deg(pose.heading_deg);
        for p in points {
            let (qx, qy) = (c * p.from.x - s * p.from.y, s * p.from.x + c * p.from.y);
            add([1.0, 0.0, -qy], qx + pose.x - p.to.x, p.weight);
            add([0.0, 1.0, qx], qy + pose.y - p.to.y, p.weight);
        }
        for (a, b) in lines {
            let w = a.weight.min(b.weight);
            let (s, c) = sin_cos_deg(b.normal_deg);
            add([0.0, 0.0, ARM_CM], turn(a.normal_deg + pose.heading_deg, b.normal_deg).to_radians() * ARM_CM, w);
            add([c, s, 0.0], a.dist_cm + c * pose.x + s * pose.y - b.dist_cm, w);
        }
        let step = solve(h, g)?;
        pose = Pose { x: pose.x - step[0], y: pose.y - step[1], heading_deg: pose.heading_deg - step[2].to_degrees() };
        if step.iter().all(|v| v.abs() < 1e-9) {
            break;
        }
    }
    Some(pose)
}

/// x with h·x = g (Cramer's rule); `None` when h is singular.
fn solve(h: [[f64; 3]; 3], g: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(h);
    let scale = h[0][0] * h[1][1] * h[2][2];
    if d.is_nan() || d.abs() <= 1e-9 * scale.abs() || scale == 0.0 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, v) in x.iter_mut().enumerate() {
        let mut m = h;
        for r in 0..3 {
            m[r][k] = g[r];
        }
        *v = det(m) / d;
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_oblique_wall_s_echoes_give_the_wall() {
        // A wall at x = 60 seen from the origin by a 15° beam: at bearing b > 7.5° the ray 7.5°
        // nearer the normal meets it first, at 60 / cos(b − 7.5°); within 7.5° it is 60.
        let pts: Vec<Point> = (0..=45)
            .map(|b| {
                let b = b as f64;
                let r = 60.0 / sin_cos_deg((b - 7.5).max(0.0)).1;
                let (s, c) = sin_cos_deg(b);
                Point::new(r * c, r * s)
            })
            .collect();
        let l = Line::from_echoes(&pts, 7.5).expect("a line");
        assert!(turn(l.normal_deg, 0.0).abs() < 1.0 && (l.dist_cm - 60.0).abs() < 0.5, "{l:?}");
        // An arc (a small object's echoes at one range) is no line.
        let arc: Vec<Point> =
            (80..100).map(|b| Point::new(300.0 * sin_cos_deg(b as f64).1, 300.0 * sin_cos_deg(b as f64).0)).collect();
        assert_eq!(Line::from_echoes(&arc, 7.5), None);
    }

    #[test]
    fn two_parallel_lines_and_a_point_fix_a_pose() {
        let truth = Pose { x: 3.0, y: 80.0, heading_deg: 1.5 };
        let world = [
            Line { normal_deg: 0.0, dist_cm: 60.0, weight: 40.0 },
            Line { normal_deg: 180.0, dist_cm: 60.0, weight: 40.0 },
        ];
        let inv = |l: &Line| {
            // The wall in the rig frame: turned back, and its distance from the rig.
            let placed = l.placed(&Pose::ORIGIN);
            let (s, c) = sin_cos_deg(l.normal_deg);
            Line {
                normal_deg: placed.normal_deg - truth.heading_deg,
                dist_cm: l.dist_cm - c * truth.x - s * truth.y,
                ..*l
            }
        };
        let lines: Vec<LinePair> = world.iter().map(|w| (inv(w), *w)).collect();
        let person = Point::new(15.0, 380.0);
        let from = {
            let (s, c) = sin_cos_deg(truth.heading_deg);
            let (dx, dy) = (person.x - truth.x, person.y - truth.y);
            Point::new(c * dx + s * dy, -s * dx + c * dy)
        };
        let pose = fit_mixed(Pose::ORIGIN, &[Pair { from, to: person, weight: 20.0 }], &lines).expect("fits");
        assert!((pose.x - truth.x).abs() < 1e-6 && (pose.y - truth.y).abs() < 1e-6, "{pose:?}");
        assert!(turn(pose.heading_deg, truth.heading_deg).abs() < 1e-6, "{pose:?}");
        // Without the point nothing fixes the along.
        assert_eq!(fit_mixed(Pose::ORIGIN, &[], &lines), None);
    }
}
