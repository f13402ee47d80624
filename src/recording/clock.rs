//! The session clock as recordings keep it: whole nanoseconds since the session's start in an
//! unsigned 64-bit count (the MCAP log time). A sample time is representable when it is
//! finite, not negative and within that count; representable times are stored rounded to the
//! nanosecond, so two times that round to the same nanosecond are one time.

/// The finest time step a recording keeps [s].
pub const RESOLUTION: f64 = 1e-9;

/// The latest representable time [s]: 1.8e10 s (570 years), just inside 2⁶⁴ ns.
pub const MAX_TIME: f64 = 1.8e10;

/// Whether `t` [s] can be a sample time.
pub fn representable(t: f64) -> bool {
    (0.0..=MAX_TIME).contains(&t)
}

/// Log time [ns] of a sample time [s] (saturating outside the representable range, which
/// callers check first with [`representable`]).
pub fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Sample time [s] of a log time [ns].
pub fn seconds(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// `t` as the recording will hold it: rounded to the nanosecond.
pub fn on_clock(t: f64) -> f64 {
    seconds(nanos(t))
}

/// Why a time cannot be a sample time, in words, or `None` when it can.
pub fn problem(t: f64) -> Option<String> {
    if t.is_nan() {
        Some("time is not a number".into())
    } else if t < 0.0 {
        Some(format!("time {t} s is negative"))
    } else if t > MAX_TIME {
        Some(format!(
            "time {t:e} s is later than a recording can hold ({MAX_TIME:e} s)"
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn representable_times_survive_the_round_trip_to_the_nanosecond() {
        for t in [0.0, 1e-9, 0.033, 1.0, 1.7e9, MAX_TIME] {
            assert!(representable(t), "{t}");
            assert!(
                (seconds(nanos(t)) - t).abs() <= t * f64::EPSILON + 0.5e-9,
                "{t}"
            );
        }
        assert!(nanos(MAX_TIME) < u64::MAX);
        for t in [
            -1e-12,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            2e10,
            1.5e17,
        ] {
            assert!(!representable(t), "{t}");
            assert!(problem(t).is_some(), "{t}");
        }
        assert_eq!(on_clock(1.0000000001), on_clock(1.0));
        assert_ne!(on_clock(1.000000001), on_clock(1.0));
    }
}
