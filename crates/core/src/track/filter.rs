//! A constant-velocity Kalman filter in the world plane: state `x, y, vx, vy` (cm, cm/s).
//!
//! Why this model: the things a classroom rig sees either stand still (cans, chairs) or walk at
//! a steady pace in straight lines (a person crossing the room); sweeps are seconds apart, so a
//! moving object must be looked for where it will be, not where it was. Constant velocity with
//! a little random acceleration covers both: a still object's velocity settles near zero.
//!
//! - Process noise: white acceleration of σₐ = [`ACCEL_SIGMA`] cm/s² on each axis, the usual
//!   discretisation `Q = σₐ² [dt⁴/4, dt³/2; dt³/2, dt²]` per axis.
//! - Measurement: the position only (`H = [I 0]`), its covariance `R` from the sonar's
//!   uncertainty at that range and bearing ([`super::gate::measurement_cov`]).
//! - Start: the first position with that `R`, velocity zero with σ = [`START_SPEED_SIGMA`] cm/s
//!   (a person walking at up to 150 cm/s is within 3σ: at 40, one at 100 cm/s seen again a
//!   second later fell outside the gate), so the second sighting sets the velocity.
//!
//! Plain `f64` arithmetic in a fixed order: the page and the CLI get the same bits.

use crate::geometry::Point;

/// The random acceleration's σ, cm/s² per axis.
pub const ACCEL_SIGMA: f64 = 0.5;
/// The velocity's σ at the first sighting, cm/s per axis.
pub const START_SPEED_SIGMA: f64 = 50.0;
/// How fast a still object's place may drift, cm/s per axis (see [`Filter::predict_still`]).
pub const STILL_SPEED_SIGMA: f64 = 1.0;

/// A symmetric 2×2 matrix `[a, b; b, d]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cov2 {
    /// Top left.
    pub a: f64,
    /// Off the diagonal.
    pub b: f64,
    /// Bottom right.
    pub d: f64,
}

impl Cov2 {
    /// The sum of two covariances.
    pub fn plus(self, o: Cov2) -> Cov2 {
        Cov2 { a: self.a + o.a, b: self.b + o.b, d: self.d + o.d }
    }

    /// The determinant.
    pub fn det(self) -> f64 {
        self.a * self.d - self.b * self.b
    }

    /// The inverse, if the matrix is not singular.
    pub fn inverse(self) -> Option<Cov2> {
        let det = self.det();
        (det > 0.0 && det.is_finite()).then(|| Cov2 { a: self.d / det, b: -self.b / det, d: self.a / det })
    }

    /// `vᵀ M v`.
    pub fn quad(self, x: f64, y: f64) -> f64 {
        self.a * x * x + 2.0 * self.b * x * y + self.d * y * y
    }
}

/// The filter's state and covariance at the time of its last measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct Filter {
    /// `x, y, vx, vy`.
    pub state: [f64; 4],
    /// The state's covariance.
    pub p: [[f64; 4]; 4],
    /// When the state holds, s.
    pub t_s: f64,
}

/// A prediction: where the object will be and how sure that is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// The predicted position.
    pub pos: Point,
    /// Its covariance (cm²).
    pub cov: Cov2,
}

impl Filter {
    /// A filter started at `pos` (covariance `r`) at time `t_s`, still.
    pub fn start(pos: Point, r: Cov2, t_s: f64) -> Filter {
        let v = START_SPEED_SIGMA * START_SPEED_SIGMA;
        let p = [[r.a, r.b, 0.0, 0.0], [r.b, r.d, 0.0, 0.0], [0.0, 0.0, v, 0.0], [0.0, 0.0, 0.0, v]];
        Filter { state: [pos.x, pos.y, 0.0, 0.0], p, t_s }
    }

    /// The state and covariance moved on to `t_s` (never backwards: an earlier time predicts
    /// the present state).
    fn predicted(&self, t_s: f64) -> ([f64; 4], [[f64; 4]; 4]) {
        let dt = (t_s - self.t_s).max(0.0);
        let s = self.state;
        let x = [s[0] + dt * s[2], s[1] + dt * s[3], s[2], s[3]];
        // P' = F P Fᵀ + Q with F = [I dt·I; 0 I].
        let p = &self.p;
        let mut fp = [[0.0; 4]; 4];
        for j in 0..4 {
            fp[0][j] = p[0][j] + dt * p[2][j];
            fp[1][j] = p[1][j] + dt * p[3][j];
            fp[2][j] = p[2][j];
            fp[3][j] = p[3][j];
        }
        let mut q = [[0.0; 4]; 4];
        for (i, row) in fp.iter().enumerate() {
            q[i][0] = row[0] + dt * row[2];
            q[i][1] = row[1] + dt * row[3];
            q[i][2] = row[2];
            q[i][3] = row[3];
        }
        let s2 = ACCEL_SIGMA * ACCEL_SIGMA;
        let (pp, pv, vv) = (dt * dt * dt * dt / 4.0 * s2, dt * dt * dt / 2.0 * s2, dt * dt * s2);
        for axis in 0..2 {
            q[axis][axis] += pp;
            q[axis][axis + 2] += pv;
            q[axis + 2][axis] += pv;
            q[axis + 2][axis + 2] += vv;
        }
        (x, q)
    }

    /// Where the object will be at `t_s`.
    pub fn predict(&self, t_s: f64) -> Prediction {
        let (x, p) = self.predicted(t_s);
        Prediction { pos: Point::new(x[0], x[1]), cov: Cov2 { a: p[0][0], b: p[0][1], d: p[1][1] } }
    }

    /// Where the object will be if it stands still, as most things in a room do: where it
    /// was, the position's covariance grown by [`STILL_SPEED_SIGMA`]·dt on each axis (a slow
    /// drift, not the filter's random acceleration, whose dt⁴ would open the gate wide after a
    /// few unseen sweeps). The memory looks for every object not known to move there first.
    pub fn predict_still(&self, t_s: f64) -> Prediction {
        let dt = (t_s - self.t_s).max(0.0);
        let grow = (STILL_SPEED_SIGMA * dt) * (STILL_SPEED_SIGMA * dt);
        let p = &self.p;
        Prediction { pos: self.pos(), cov: Cov2 { a: p[0][0] + grow, b: p[0][1], d: p[1][1] + grow } }
    }

    // Matrix code reads best with its indices.
    #[allow(clippy::needless_range_loop)]
    /// Takes a measurement `z` (covariance `r`) made at `t_s`. A singular innovation (which a
    /// positive `r` never gives) leaves the filter as it was, moved to the time.
    pub fn update(&mut self, z: Point, r: Cov2, t_s: f64) {
        let (x, p) = self.predicted(t_s);
        let s = Cov2 { a: p[0][0], b: p[0][1], d: p[1][1] }.plus(r);
        let t_s = t_s.max(self.t_s);
        let Some(si) = s.inverse() else {
            *self = Filter { state: x, p, t_s };
            return;
        };
        // K = P Hᵀ S⁻¹ (4×2).
        let mut k = [[0.0; 2]; 4];
        for (i, row) in k.iter_mut().enumerate() {
            row[0] = p[i][0] * si.a + p[i][1] * si.b;
            row[1] = p[i][0] * si.b + p[i][1] * si.d;
        }
        let (nx, ny) = (z.x - x[0], z.y - x[1]);
        let mut state = x;
        for i in 0..4 {
            state[i] += k[i][0] * nx + k[i][1] * ny;
        }
        // P = (I − K H) P, then made exactly symmetric.
        let mut np = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                np[i][j] = p[i][j] - (k[i][0] * p[0][j] + k[i][1] * p[1][j]);
            }
        }
        for i in 0..4 {
            for j in (i + 1)..4 {
                let m = (np[i][j] + np[j][i]) / 2.0;
                np[i][j] = m;
                np[j][i] = m;
            }
        }
        *self = Filter { state, p: np, t_s };
    }

    /// The position now held.
    pub fn pos(&self) -> Point {
        Point::new(self.state[0], self.state[1])
    }

    /// The speed, cm/s.
    pub fn speed(&self) -> f64 {
        crate::geometry::length(self.state[2], self.state[3])
    }

    /// The heading of the velocity, degrees counter-clockwise from +x in `[0, 360)`.
    pub fn heading_deg(&self) -> f64 {
        Point::new(self.state[2], self.state[3]).bearing_deg()
    }

    /// The speed's standard deviation, cm/s (the velocity covariance's larger axis, a bound).
    pub fn speed_sigma(&self) -> f64 {
        let (a, b, d) = (self.p[2][2], self.p[2][3], self.p[3][3]);
        let half = (a + d) / 2.0;
        let root = (((a - d) / 2.0).powi(2) + b * b).sqrt();
        (half + root).max(0.0).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sonar's cross-range σ at 1 m is about 6 cm.
    const R: Cov2 = Cov2 { a: 36.0, b: 0.0, d: 36.0 };

    #[test]
    fn a_steady_walk_gives_its_velocity() {
        // 50 cm/s along +x, measured every 5 s with 2 cm of noise (a fixed wobble).
        let mut f = Filter::start(Point::new(0.0, 100.0), R, 0.0);
        for k in 1..8 {
            let t = 5.0 * k as f64;
            let wobble = if k % 2 == 0 { 2.0 } else { -2.0 };
            f.update(Point::new(50.0 * t + wobble, 100.0 - wobble), R, t);
        }
        assert!((f.speed() - 50.0).abs() < 2.5, "{}", f.speed());
        assert!(f.speed_sigma() < 2.0, "{}", f.speed_sigma());
        assert!(f.heading_deg() < 2.0 || f.heading_deg() > 358.0, "{}", f.heading_deg());
        let ahead = f.predict(40.0);
        assert!((ahead.pos.x - 2000.0).abs() < 20.0, "{:?}", ahead.pos);
        assert!(ahead.cov.a > f.p[0][0], "uncertainty grows ahead");
    }

    #[test]
    fn a_still_object_stays_still() {
        let mut f = Filter::start(Point::new(30.0, 80.0), R, 0.0);
        for k in 1..10 {
            let wobble = if k % 3 == 0 { 1.5 } else { -0.7 };
            f.update(Point::new(30.0 + wobble, 80.0), R, 5.4 * k as f64);
        }
        assert!(f.speed() < 1.0, "{}", f.speed());
        assert!(f.speed() < 2.0 * f.speed_sigma(), "{} ± {}", f.speed(), f.speed_sigma());
        assert!((f.pos().x - 30.0).abs() < 1.5);
    }

    #[test]
    fn covariances_invert() {
        let c = Cov2 { a: 4.0, b: 1.0, d: 3.0 };
        let i = c.inverse().expect("regular");
        assert!((c.a * i.a + c.b * i.b - 1.0).abs() < 1e-12 && (c.a * i.b + c.b * i.d).abs() < 1e-12);
        assert!(Cov2 { a: 1.0, b: 1.0, d: 1.0 }.inverse().is_none());
    }
}
