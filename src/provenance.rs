//! What every JSON file skater writes says about itself: the program that wrote it, the file
//! it read, and the unit of each quantity in it (SI, angles in radians unless a key says
//! `_deg`), so that a reader a year later knows what the numbers are.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The program that wrote a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Program {
    pub name: String,
    pub version: String,
}

impl Program {
    /// This program.
    pub fn this() -> Self {
        Self {
            name: env!("CARGO_PKG_NAME").to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
        }
    }
}

impl Default for Program {
    fn default() -> Self {
        Self::this()
    }
}

/// The file an output was made from: its name, size and modification time, enough to tell
/// whether the output belongs to it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputFile {
    pub file: String,
    pub bytes: u64,
    /// Seconds since the Unix epoch.
    pub modified: Option<u64>,
}

impl InputFile {
    /// What the file system says of `path`.
    pub fn of(path: &Path) -> Option<Self> {
        let meta = std::fs::metadata(path).ok()?;
        let modified = (meta.modified().ok())
            .and_then(|m| m.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_secs());
        Some(Self {
            file: path.file_name()?.to_string_lossy().into_owned(),
            bytes: meta.len(),
            modified,
        })
    }
}

/// The unit of each quantity of a file, by its key (wherever it appears in the file).
pub type Units = &'static [(&'static str, &'static str)];

/// A JSON output as written: its provenance and units, then the body's own fields.
#[derive(Serialize)]
pub struct Written<'a, T: Serialize> {
    pub program: Program,
    pub input: Option<InputFile>,
    #[serde(serialize_with = "units_map")]
    pub units: Units,
    #[serde(flatten)]
    pub body: &'a T,
}

impl<'a, T: Serialize> Written<'a, T> {
    /// `body` read from `input`, its quantities in `units`.
    pub fn new(body: &'a T, input: &Path, units: Units) -> Self {
        Self {
            program: Program::this(),
            input: InputFile::of(input),
            units,
            body,
        }
    }
}

impl<T: Serialize> Written<'_, T> {
    /// Pretty JSON with every number [`tidy`].
    pub fn to_json(&self) -> serde_json::Result<String> {
        let mut value = serde_json::to_value(self)?;
        tidy_by_unit(&mut value, self.units);
        serde_json::to_string_pretty(&value)
    }
}

/// Significant digits a written number keeps: more than any measurement or the model
/// resolves, fewer than a double's 17, whose last digits are the float noise of sums and
/// differences (`1.4000000000000004` for a 1.4 s stroke that is `t1 - t0`).
pub const SIGNIFICANT_DIGITS: usize = 15;

/// `x` rounded to [`SIGNIFICANT_DIGITS`]: written, it is the shortest text of that value.
pub fn significant(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x)
        .parse()
        .unwrap_or(x)
}

/// Rounds every non-integer number in `value` to [`SIGNIFICANT_DIGITS`], so that it is
/// written as the shortest text of that value (`1.4`, not `1.4000000000000004`).
pub fn tidy(value: &mut serde_json::Value) {
    use serde_json::Value;
    match value {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64().filter(|x| x.is_finite())
                && let Some(r) = serde_json::Number::from_f64(significant(x))
            {
                *n = r;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(tidy),
        Value::Object(map) => map.values_mut().for_each(tidy),
        _ => {}
    }
}

/// The resolution of times [s]: the recording's clock, nanoseconds. A time or a duration
/// (a difference of times) is written on it: `0.028`, not `0.0279999999999996`.
pub const TIME_RESOLUTION: f64 = 1e-9;

/// [`tidy`], with every number under a key whose unit in `units` is seconds rounded to
/// [`TIME_RESOLUTION`] first.
pub fn tidy_by_unit(value: &mut serde_json::Value, units: Units) {
    use serde_json::Value;
    let is_time = |key: &str| units.iter().any(|(k, u)| *k == key && *u == "s");
    if let Value::Object(map) = value {
        for (key, v) in map.iter_mut() {
            if is_time(key) {
                on_time_clock(v);
            }
        }
    }
    match value {
        Value::Array(items) => items.iter_mut().for_each(|v| tidy_by_unit(v, units)),
        Value::Object(map) => map.values_mut().for_each(|v| tidy_by_unit(v, units)),
        other => tidy(other),
    }
}

/// Rounds the numbers of `value` (a number, or the numbers in an array) to
/// [`TIME_RESOLUTION`].
fn on_time_clock(value: &mut serde_json::Value) {
    use serde_json::Value;
    match value {
        Value::Number(n) if n.is_f64() => {
            let rounded = n
                .as_f64()
                .map(|x| (x / TIME_RESOLUTION).round() * TIME_RESOLUTION);
            if let Some(r) = rounded.and_then(serde_json::Number::from_f64) {
                *n = r;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(on_time_clock),
        _ => {}
    }
}

fn units_map<S: serde::Serializer>(units: &Units, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(units.len()))?;
    for (key, unit) in units.iter() {
        map.serialize_entry(key, unit)?;
    }
    map.end()
}

/// The units of `skater-strokes/1`.
pub const STROKES_UNITS: Units = &[
    ("t0", "s"),
    ("t1", "s"),
    ("start", "s"),
    ("duration", "s"),
    ("theta_takeoff", "rad"),
    ("theta_takeoff_sd", "rad"),
    ("glide", "s"),
    ("push_off", "s"),
    ("double_stance", "s"),
    ("f_n_mean", "N"),
    ("f_n_peak", "N"),
    ("lean_peak", "deg"),
    ("work", "J"),
    ("speed_end", "m/s"),
];

/// The units of `skater-audit/1`.
pub const AUDIT_UNITS: Units = &[
    ("t0", "s"),
    ("t1", "s"),
    ("duration", "s"),
    ("change", "J"),
    ("skates", "J"),
    ("air", "J"),
    ("ice", "J"),
    ("required", "J"),
    ("model_leg", "J"),
    ("model_second", "J"),
    ("model_transition", "J"),
    ("deficit", "J"),
    ("distance", "m"),
    ("missing_force", "N"),
    ("speed_end", "m/s"),
    ("mass", "kg"),
    ("alpha", "-"),
    ("k1", "N s²/m²"),
    ("mu", "-"),
    ("g", "m/s²"),
];

/// The units of the run summary (`skater simulate --summary`).
pub const SUMMARY_UNITS: Units = &[
    ("duration", "s"),
    ("start_speed", "m/s"),
    ("end_speed", "m/s"),
    ("mean_speed", "m/s"),
    ("mean_f_n", "N"),
    ("peak_f_n", "N"),
    ("peak_lean_deg", "deg"),
    ("mean_p_h", "W"),
    ("mean_p_h_abs", "W"),
    ("mean_p_w", "W"),
    ("power_split", "-"),
    ("t0", "s"),
    ("t1", "s"),
    ("energy_residual", "J"),
    ("transition_loss", "J"),
];

/// The units of `skater-optimum/1`.
pub const OPTIMUM_UNITS: Units = &[
    ("mass", "kg"),
    ("k1", "N s²/m²"),
    ("leg_max", "m"),
    ("power_mean", "W"),
    ("power_peak", "W"),
    ("stroke_time", "s"),
    ("mean_speed", "m/s"),
    ("mean_power", "W"),
    ("peak_power", "W"),
    ("push_off_angle", "rad"),
    ("push_off_angle_deg", "deg"),
    ("height", "m"),
    ("start_speed", "m/s"),
    ("theta", "rad"),
    ("v_start", "m"),
    ("leg_reach", "m"),
    ("least_vertical_force", "N"),
    ("speed_drift", "-"),
    ("amplitude", "-"),
    ("push", "-"),
];

/// The units of `skater-fit/1` besides its fitted constants' (`Constant::unit`, which the
/// report adds).
pub const FIT_UNITS: Units = &[
    ("t0", "s"),
    ("t1", "s"),
    ("x_b", "m"),
    ("y_b", "m"),
    ("vx_b", "m/s"),
    ("vy_b", "m/s"),
    ("f_n", "N"),
    ("j", "-"),
    ("p_h", "W"),
    ("p_h_abs", "W"),
    ("p_w", "W"),
    ("mass", "kg"),
    ("g", "m/s²"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_lose_their_float_noise_and_keep_their_value() {
        let mut v =
            serde_json::json!({"a": 1.4000000000000004, "b": [0.1 + 0.2, 3], "c": 786.123456789});
        tidy(&mut v);
        assert_eq!(v.to_string(), r#"{"a":1.4,"b":[0.3,3],"c":786.123456789}"#);
        // A duration as a difference of two times of a late straight.
        let mut v =
            serde_json::json!({"t0": 45.952, "duration": 45.98 - 45.952, "work": 45.98 - 45.952});
        tidy_by_unit(&mut v, &[("duration", "s"), ("t0", "s")]);
        assert_eq!(v["duration"], serde_json::json!(0.028));
        assert_eq!(v["t0"], serde_json::json!(45.952));
        assert_ne!(
            v["work"],
            serde_json::json!(0.028),
            "not a time: its digits stay"
        );
    }
}
