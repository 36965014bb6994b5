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

use super::fit::{Pair, SCATTER_CM};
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

/// How far a wall's direction may be off, degrees: its echoes give it to a degree or two.
pub const WALL_TURN_DEG: f64 = 2.0;

/// A wall heard in this many echoes or more is firm: its direction is good to
/// [`FIRM_WALL_DEG`]. Measured on the corridor's seeds 1–30: its walls' lines from 30 echoes or
/// more came out within 1.43° of the truth (0.33–0.66° RMS), those from 25–29 up to 9.6° off
/// (side lobes and a jamb's face in a short run; seeds 31–100 alike: 1.45° and 9.0°).
pub const FIRM_WALL_ECHOES: f64 = 30.0;

/// A firm wall's direction, degrees: off by about this however many its echoes (the beam's
/// model fits them well, not perfectly), so it does not shrink with them as a range's scatter
/// does (see [`direction_weight`]).
pub const FIRM_WALL_DEG: f64 = 0.5;

/// How much a line's direction counts in a fit, as a turn at [`ARM_CM`] in units of a
/// [`SCATTER_CM`] scatter: `weight` echoes each good to the scatter over the arm, and a floor
/// that no number of echoes averages away, [`FIRM_WALL_DEG`] for a firm wall
/// ([`FIRM_WALL_ECHOES`]), else [`WALL_TURN_DEG`]: 1 / (1/w + (arm·sin floor / scatter)²).
pub fn direction_weight(weight: f64) -> f64 {
    let floor = if weight >= FIRM_WALL_ECHOES { FIRM_WALL_DEG } else { WALL_TURN_DEG };
    let f = ARM_CM * floor.to_radians() / SCATTER_CM;
    1.0 / (1.0 / weight.max(1e-9) + f * f)
}

/// How [`fit_mixed`] weighs what it fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Model {
    /// Every reading's error its own, so a landmark counts its particles (echoes): a point's
    /// range good to [`SCATTER_CM`] a particle and its bearing to this many degrees a particle
    /// (across, it counts its weight times its [`across_share`]); a line's direction to the
    /// scatter over [`ARM_CM`] an echo. The searches' fits: they find what agrees.
    Particles(f64),
    /// As `Particles`, with the errors no number of readings averages away: a point's bearing
    /// off by up to this many degrees (a jamb's or a person's arc, shadowed or split by a
    /// nearer thing, is so in every reading; see [`sight_weight`]), a wall's direction by
    /// [`FIRM_WALL_DEG`] or [`WALL_TURN_DEG`] (see [`direction_weight`]). A placement's final
    /// fit: it sets the heading by what knows it best, a firm wall over far points' bearings.
    Landmarks(f64),
}

impl Model {
    /// The weight across its line of sight of a point of `weight` at `range_cm`.
    pub fn across(self, weight: f64, range_cm: f64) -> f64 {
        match self {
            Model::Particles(deg) => weight * across_share(range_cm, deg),
            Model::Landmarks(deg) => sight_weight(weight, range_cm, deg),
        }
    }

    /// The weight of a line's direction (as a turn at [`ARM_CM`]) for a pair of `weight` echoes.
    pub fn direction(self, weight: f64) -> f64 {
        match self {
            Model::Particles(_) => weight,
            Model::Landmarks(_) => direction_weight(weight),
        }
    }
}

/// The weight across its line of sight of a point of `weight` particles at `range_cm` whose
/// bearing is off by `across_deg` whatever its particles (see [`Model::Landmarks`]).
pub fn sight_weight(weight: f64, range_cm: f64, across_deg: f64) -> f64 {
    let across = range_cm * sin_cos_deg(across_deg).0 / SCATTER_CM;
    1.0 / (1.0 / weight.max(1e-9) + across * across)
}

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

    /// How far this line (a stop's, in its rig frame) placed by `pose` lies from `map` (the
    /// world's) where the rig stood, cm (signed, along the map line's normal): the offset
    /// [`fit_mixed`] weighs. Compared at the world's origin instead, a line turned by a degree
    /// 240 cm from it was 4 cm off there and on the map line at the rig.
    pub fn gap(&self, pose: &Pose, map: &Line) -> f64 {
        let (s, c) = sin_cos_deg(map.normal_deg);
        self.dist_cm + c * pose.x + s * pose.y - map.dist_cm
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
        let (normal_deg, dist_cm) = beam_fit(pts, half_beam_deg, normal_deg, dist_cm);
        Some(Line { normal_deg, dist_cm, weight: n })
    }
}

/// The wall (normal, distance) whose echoes through a beam `half_beam_deg` wide best give `pts`,
/// from the straight line's `normal_deg`, `dist_cm`: Gauss–Newton on each echo's range.
///
/// Why: a wall's echoes are no straight line. At a servo bearing b the nearest ray in the beam
/// meets the wall first: square on (the normal within the beam) the range is the wall's
/// distance d, beyond it d / cos(|b − normal| − half beam). A cluster holding both parts (most
/// do: the square-on stretch and the oblique run beyond it) bends, and a straight line through
/// it, turned by half a beam, is off by a degree or three, which is a corridor stop's heading.
/// The beam's own model has no such bias; echoes off it by more than [`BEAM_FIT_GATE_CM`]
/// (side lobes, which hear the wall square on) are left out. Kept only when it settles within [`BEAM_FIT_DEG`] of
/// the straight line's direction (else the straight line stands).
fn beam_fit(pts: &[Point], half_beam_deg: f64, normal_deg: f64, dist_cm: f64) -> (f64, f64) {
    let obs: Vec<(f64, f64)> = pts.iter().map(|p| (libm::atan2(p.y, p.x).to_degrees(), p.range())).collect();
    let (mut phi, mut d) = (normal_deg, dist_cm);
    for _ in 0..8 {
        // Normal equations for (d, φ in radians).
        let (mut a, mut b, mut c, mut g0, mut g1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(bearing, r) in &obs {
            let off = turn(bearing, phi);
            let delta = off.abs() - half_beam_deg;
            let (jd, jphi, pred) = if delta <= 0.0 {
                (1.0, 0.0, d)
            } else {
                let (s, c) = sin_cos_deg(delta);
                // δ falls as φ turns towards the bearing.
                (1.0 / c, -d * s / (c * c) * off.signum(), d / c)
            };
            let e = r - pred;
            // Echoes far off the model are not the main lobe's (a side lobe hears the wall
            // square on, nearer): left out.
            if e.abs() > BEAM_FIT_GATE_CM {
                continue;
            }
            (a, b, c, g0, g1) = (a + jd * jd, b + jd * jphi, c + jphi * jphi, g0 + jd * e, g1 + jphi * e);
        }
        let det = a * c - b * b;
        if det.is_nan() || det <= 1e-9 * (a * c).abs() || a * c == 0.0 {
            return (normal_deg, dist_cm);
        }
        let (sd, sphi) = ((c * g0 - b * g1) / det, (a * g1 - b * g0) / det);
        d += sd;
        phi = turn(phi + sphi.to_degrees(), 0.0);
        if sd.abs() < 1e-6 && sphi.abs() < 1e-9 {
            break;
        }
    }
    if d.is_nan() || d <= 0.0 || turn(phi, normal_deg).abs() > BEAM_FIT_DEG {
        return (normal_deg, dist_cm);
    }
    (phi, d)
}

/// An echo farther than this from the beam's model of its wall is no main-lobe echo of it, cm
/// (the range's noise is under a centimetre at a wall's distance).
const BEAM_FIT_GATE_CM: f64 = 2.5;

/// How far the beam's model may turn a wall from its straight line, degrees: side lobes in an
/// oblique run (readings that heard the wall square on, at its distance, placed at the servo's
/// bearing) turn the straight line by up to 7° (the corridor's first stop, seed 6: 6.6°).
const BEAM_FIT_DEG: f64 = 9.0;

/// One line correspondence: the stop's line (rig frame) and the map's (world).
pub type LinePair = (Line, Line);

/// The pose that best lays `points` and `lines` onto their partners from `start`: weighted least
/// squares by Gauss–Newton (each point's offset along its line of sight and across it, each
/// line's turn at [`ARM_CM`] and its offset along the map line's normal, weighed as `model`
/// says); `None` when they leave the pose undetermined.
pub fn fit_mixed(start: Pose, points: &[Pair], lines: &[LinePair], model: Model) -> Option<Pose> {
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
            let (ex, ey) = (qx + pose.x - p.to.x, qy + pose.y - p.to.y);
            // Along the line of sight (a turn about the rig moves the point across it only) and
            // across it, where the beam leaves the bearing loose (see [`across_share`]).
            let r = libm::hypot(qx, qy).max(1e-9);
            let (ux, uy) = (qx / r, qy / r);
            add([ux, uy, 0.0], ux * ex + uy * ey, p.weight);
            add([-uy, ux, r], -uy * ex + ux * ey, model.across(p.weight, r));
        }
        for (a, b) in lines {
            let w = a.weight.min(b.weight);
            let (s, c) = sin_cos_deg(b.normal_deg);
            let t = turn(a.normal_deg + pose.heading_deg, b.normal_deg).to_radians();
            add([0.0, 0.0, ARM_CM], t * ARM_CM, model.direction(w));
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

/// How much a point `range_cm` out counts across its line of sight against along it: its range
/// is good to [`SCATTER_CM`], its bearing to [`super::fit::ACROSS_DEG`] (the beam is 15° wide; an arc cut by
/// a nearer object's shadow or a dropout moves its centroid round), so across it is good to
/// √(scatter² + (r·sin across)²) and counts (scatter / that)².
pub fn across_share(range_cm: f64, across_deg: f64) -> f64 {
    let across = range_cm * sin_cos_deg(across_deg).0 / SCATTER_CM;
    1.0 / (1.0 + across * across)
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

/// How far the stop's point `from` (rig frame) placed by `pose` lies from the map's `to`, along
/// its line of sight and across it in the along's units, a point's bearing loose by
/// `across_deg` (the across over the square root of its [`across_share`]).
pub fn sight_with(pose: &Pose, from: Point, to: Point, across_deg: f64) -> f64 {
    let placed = pose.to_world(from);
    let (ex, ey) = (placed.x - to.x, placed.y - to.y);
    let (ux, uy) = (placed.x - pose.x, placed.y - pose.y);
    let r = libm::hypot(ux, uy).max(1e-9);
    let (along, across) = ((ux * ex + uy * ey) / r, (-uy * ex + ux * ey) / r);
    libm::sqrt(along * along + across * across * across_share(from.range(), across_deg))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::register::fit::ACROSS_DEG;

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
    fn side_lobes_in_an_oblique_run_do_not_turn_its_wall() {
        // The corridor's right wall (x = 60) as the simulator's seed 6 heard it from the first
        // stop, 28° to 45° off its normal (the square-on part fell in another cluster): bearing,
        // range. Three readings (32°, 34°, 38°) are side lobes that heard the wall square on, at
        // its distance; the straight line through them all is turned 6.6° and 5 cm short.
        let heard = [
            (28.0, 64.3),
            (29.0, 63.8),
            (30.0, 64.9),
            (31.0, 65.1),
            (32.0, 60.0),
            (33.0, 65.8),
            (34.0, 59.9),
            (35.0, 67.5),
            (36.0, 68.0),
            (37.0, 68.8),
            (38.0, 60.6),
            (39.0, 68.9),
            (40.0, 71.3),
            (41.0, 71.4),
            (42.0, 72.8),
            (43.0, 74.1),
            (44.0, 73.9),
            (45.0, 76.0),
        ];
        let pts: Vec<Point> =
            heard.iter().map(|&(b, r)| Point::new(r * sin_cos_deg(b).1, r * sin_cos_deg(b).0)).collect();
        let l = Line::from_echoes(&pts, 7.5).expect("a line");
        assert!(turn(l.normal_deg, 0.0).abs() < 1.0 && (l.dist_cm - 60.0).abs() < 1.0, "{l:?}");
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
        let pose =
            fit_mixed(Pose::ORIGIN, &[Pair { from, to: person, weight: 20.0 }], &lines, Model::Particles(ACROSS_DEG))
                .expect("fits");
        assert!((pose.x - truth.x).abs() < 1e-6 && (pose.y - truth.y).abs() < 1e-6, "{pose:?}");
        assert!(turn(pose.heading_deg, truth.heading_deg).abs() < 1e-6, "{pose:?}");
        // Without the point nothing fixes the along.
        assert_eq!(fit_mixed(Pose::ORIGIN, &[], &lines, Model::Particles(ACROSS_DEG)), None);
    }
}
