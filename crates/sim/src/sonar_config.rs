//! The simulated sensor's settings ([`SonarConfig`]): every number of the HC-SR04-like model,
//! its defaults, its JSON form (a scene's `"sonar"`) and its checks.
//!
//! Its own module, below both [`crate::scene`] (a scene holds one) and [`crate::sonar`] (the
//! model that casts rays at a scene with them), so that neither of those two needs the other
//! both ways: scene → sonar_config, sonar → scene and sonar_config.

use std::fmt;

use serde::Serialize;
use sonarmap_core::json::{self, Json};

/// The sensor's settings; every field has an HC-SR04-like default, so a scene's JSON can set
/// only the ones it changes.
///
/// Read by a small table-driven visitor (below) rather than serde's derive, which spent some
/// 4 kB of the page's module on these fourteen numbers; the messages are serde's own.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SonarConfig {
    /// Half the main lobe's width, degrees (HC-SR04: ≈ 15° full width → 7.5).
    pub half_width_deg: f64,
    /// Spacing of the rays cast across the lobes, degrees.
    pub ray_step_deg: f64,
    /// Inner edge of each side lobe, degrees off the axis.
    pub side_lobe_from_deg: f64,
    /// Outer edge of each side lobe, degrees off the axis.
    pub side_lobe_to_deg: f64,
    /// The side lobes only hear hits this near, cm.
    pub side_lobe_range_cm: f64,
    /// Chance that a reading hears its side lobes at all (0 turns them off).
    pub side_lobe_probability: f64,
    /// Nearer than this there is no echo, cm.
    pub min_range_cm: f64,
    /// Farther than this there is no echo, cm.
    pub max_range_cm: f64,
    /// Range noise σ at zero range, cm.
    pub noise_cm: f64,
    /// Range noise σ added per metre of range, cm.
    pub noise_per_m_cm: f64,
    /// Chance that an echo is lost.
    pub dropout_probability: f64,
    /// Chance that a reading is a spurious near return instead.
    pub spurious_probability: f64,
    /// Spurious returns are at most this far, cm.
    pub spurious_max_cm: f64,
    /// A flat face echoes only when a ray meets it within this angle of its normal, degrees.
    pub specular_limit_deg: f64,
}

impl Default for SonarConfig {
    fn default() -> Self {
        SonarConfig {
            half_width_deg: 7.5,
            ray_step_deg: 0.5,
            side_lobe_from_deg: 20.0,
            side_lobe_to_deg: 30.0,
            side_lobe_range_cm: 100.0,
            side_lobe_probability: 0.15,
            min_range_cm: 2.0,
            max_range_cm: 400.0,
            noise_cm: 0.3,
            noise_per_m_cm: 0.3,
            dropout_probability: 0.02,
            spurious_probability: 0.01,
            spurious_max_cm: 30.0,
            specular_limit_deg: 37.5,
        }
    }
}

/// Every field of [`SonarConfig`] by its JSON name (serde's unknown-field message lists them).
const SONAR_FIELDS: &[&str] = &[
    "half_width_deg",
    "ray_step_deg",
    "side_lobe_from_deg",
    "side_lobe_to_deg",
    "side_lobe_range_cm",
    "side_lobe_probability",
    "min_range_cm",
    "max_range_cm",
    "noise_cm",
    "noise_per_m_cm",
    "dropout_probability",
    "spurious_probability",
    "spurious_max_cm",
    "specular_limit_deg",
];

impl SonarConfig {
    /// The field `SONAR_FIELDS[i]`.
    pub(crate) fn field_mut(&mut self, i: usize) -> &mut f64 {
        match i {
            0 => &mut self.half_width_deg,
            1 => &mut self.ray_step_deg,
            2 => &mut self.side_lobe_from_deg,
            3 => &mut self.side_lobe_to_deg,
            4 => &mut self.side_lobe_range_cm,
            5 => &mut self.side_lobe_probability,
            6 => &mut self.min_range_cm,
            7 => &mut self.max_range_cm,
            8 => &mut self.noise_cm,
            9 => &mut self.noise_per_m_cm,
            10 => &mut self.dropout_probability,
            11 => &mut self.spurious_probability,
            12 => &mut self.spurious_max_cm,
            _ => &mut self.specular_limit_deg,
        }
    }
}

impl SonarConfig {
    /// Reads the fields a JSON object gives over the defaults; refuses unknown and repeated
    /// ones (serde's messages).
    pub fn from_json_value(v: &json::Value<'_>) -> Result<SonarConfig, json::JsonError> {
        let Json::Object(pairs) = &v.json else { return Err(v.invalid_type("struct SonarConfig")) };
        let mut config = SonarConfig::default();
        let mut given = [false; 14];
        for (key, value) in pairs {
            let i = SONAR_FIELDS
                .iter()
                .position(|f| *f == key)
                .ok_or_else(|| json::unknown_field(value.at, key, SONAR_FIELDS))?;
            if std::mem::replace(&mut given[i], true) {
                return Err(json::JsonError::new(value.at, format!("duplicate field `{}`", SONAR_FIELDS[i])));
            }
            *config.field_mut(i) = value.f64()?;
        }
        Ok(config)
    }
}

impl SonarConfig {
    /// Checks that every setting is a finite number in a sensible range.
    pub fn validate(&self) -> Result<(), SonarError> {
        let check = |field: &'static str, value: f64, ok: bool, expected: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SonarError { field, value, expected })
            }
        };
        let p = |v: f64| (0.0..=1.0).contains(&v);
        check("half_width_deg", self.half_width_deg, self.half_width_deg > 0.0 && self.half_width_deg <= 60.0, "0–60")?;
        check("ray_step_deg", self.ray_step_deg, self.ray_step_deg >= 0.05 && self.ray_step_deg <= 5.0, "0.05–5")?;
        let (from, to) = (self.side_lobe_from_deg, self.side_lobe_to_deg);
        check(
            "side_lobe_from_deg",
            from,
            from >= self.half_width_deg && from <= 90.0,
            "between half_width_deg and 90",
        )?;
        check("side_lobe_to_deg", to, to >= from && to <= 90.0, "between side_lobe_from_deg and 90")?;
        check("side_lobe_range_cm", self.side_lobe_range_cm, self.side_lobe_range_cm >= 0.0, "0 or more")?;
        check("side_lobe_probability", self.side_lobe_probability, p(self.side_lobe_probability), "0–1")?;
        check("min_range_cm", self.min_range_cm, self.min_range_cm >= 0.0, "0 or more")?;
        check(
            "max_range_cm",
            self.max_range_cm,
            self.max_range_cm > self.min_range_cm && self.max_range_cm <= 10_000.0,
            "above min_range_cm and at most 10000",
        )?;
        check("noise_cm", self.noise_cm, (0.0..=100.0).contains(&self.noise_cm), "0–100")?;
        check("noise_per_m_cm", self.noise_per_m_cm, (0.0..=100.0).contains(&self.noise_per_m_cm), "0–100")?;
        check("dropout_probability", self.dropout_probability, p(self.dropout_probability), "0–1")?;
        check("spurious_probability", self.spurious_probability, p(self.spurious_probability), "0–1")?;
        check(
            "spurious_max_cm",
            self.spurious_max_cm,
            self.spurious_max_cm >= self.min_range_cm && self.spurious_max_cm <= self.max_range_cm,
            "between min_range_cm and max_range_cm",
        )?;
        check("specular_limit_deg", self.specular_limit_deg, (0.0..=90.0).contains(&self.specular_limit_deg), "0–90")
    }

    /// The same sensor without side lobes, noise, dropouts or spurious returns: the geometry alone.
    pub fn ideal(&self) -> SonarConfig {
        SonarConfig {
            side_lobe_probability: 0.0,
            noise_cm: 0.0,
            noise_per_m_cm: 0.0,
            dropout_probability: 0.0,
            spurious_probability: 0.0,
            ..*self
        }
    }
}

/// A sensor setting out of range; the message says what it may be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SonarError {
    /// The field of `sonar`.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it may be.
    pub expected: &'static str,
}

impl fmt::Display for SonarError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sonar.{} is {}: it must be {}",
            self.field,
            sonarmap_core::numfmt::floatfmt::shortest(self.value),
            self.expected
        )
    }
}

impl std::error::Error for SonarError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_config_reads_back_every_field_by_name() {
        let mut c = SonarConfig::default();
        for i in 0..SONAR_FIELDS.len() {
            *c.field_mut(i) = i as f64 + 0.5;
        }
        let value = serde_json::to_value(c).expect("numbers");
        assert_eq!(value.as_object().expect("an object").len(), SONAR_FIELDS.len());
        // Written in the order of SONAR_FIELDS.
        let text = serde_json::to_string(&c).expect("numbers");
        let at: Vec<usize> =
            SONAR_FIELDS.iter().map(|k| text.find(&format!("\"{k}\":")).expect("every field")).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{text}");
        let read = |text: &str| json::parse(text).and_then(|v| SonarConfig::from_json_value(&v)).map_err(|e| e.message);
        assert_eq!(read(&text), Ok(c));
        let partial = read(r#"{"noise_cm": 2}"#).expect("one field");
        assert_eq!(partial, SonarConfig { noise_cm: 2.0, ..SonarConfig::default() });
        for (text, says) in
            [(r#"{"nois_cm": 2}"#, "unknown field `nois_cm`"), (r#"{"noise_cm": 2, "noise_cm": 3}"#, "duplicate field")]
        {
            let e = read(text).expect_err("refused");
            assert!(e.contains(says), "{e}");
        }
    }

    #[test]
    fn defaults_are_valid() {
        assert_eq!(SonarConfig::default().validate(), Ok(()));
        let bad = SonarConfig { dropout_probability: 1.5, ..SonarConfig::default() };
        assert!(bad.validate().expect_err("refused").to_string().contains("dropout_probability"));
        let bad = SonarConfig { noise_cm: f64::NAN, ..SonarConfig::default() };
        assert!(bad.validate().is_err());
    }
}
