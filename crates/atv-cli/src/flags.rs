//! Numeric flags checked where clap parses them: a value that is not a finite number in
//! its physical range is refused before anything runs, and clap's message names the flag
//! and the value as typed (`invalid value '1e308' for '--wall-width-mm <MM>': …`), exit 2.
//!
//! The ranges are what a vehicle engineer could mean, wide enough for any vehicle the
//! model takes and narrow enough that nothing downstream overflows a grid or a time
//! scale. Ranges that depend on the vehicle (a stroke inside its cylinder's range) are
//! checked against the vehicle later; here only that they are finite.

/// A closed or half-open range of a flag's values, in the flag's own unit.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    low: f64,
    /// Whether `low` itself is allowed.
    low_included: bool,
    high: f64,
    unit: &'static str,
}

impl Range {
    /// `low < value ≤ high`.
    pub const fn positive_up_to(high: f64, unit: &'static str) -> Range {
        Range {
            low: 0.0,
            low_included: false,
            high,
            unit,
        }
    }

    /// `low ≤ value ≤ high`.
    pub const fn between(low: f64, high: f64, unit: &'static str) -> Range {
        Range {
            low,
            low_included: true,
            high,
            unit,
        }
    }

    /// Any finite number (the vehicle bounds it later).
    pub const fn finite(unit: &'static str) -> Range {
        Range::between(f64::NEG_INFINITY, f64::INFINITY, unit)
    }

    fn describe(&self) -> String {
        if self.low.is_infinite() {
            return "must be a finite number".to_string();
        }
        let low = if self.low_included { "≥" } else { ">" };
        format!(
            "must be a number {low} {} and ≤ {} {}",
            self.low, self.high, self.unit
        )
    }

    /// Parses and checks one value.
    pub fn parse(&self, text: &str) -> Result<f64, String> {
        let value: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("not a number; {}", self.describe()))?;
        let above_low = if self.low_included {
            value >= self.low
        } else {
            value > self.low
        };
        if value.is_finite() && above_low && value <= self.high {
            Ok(value)
        } else {
            Err(self.describe())
        }
    }

    /// A clap value parser for this range.
    pub fn parser(self) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
        move |text| self.parse(text)
    }
}

/// Lengths along the ground (walls, distances): up to 100 m, mm.
pub const LENGTH_MM: Range = Range::positive_up_to(100_000.0, "mm");
/// An obstacle's size, mm: what `atv terrain` accepts.
pub const OBSTACLE_MM: Range =
    Range::between(atv_terrain::MIN_SIZE_MM, atv_terrain::MAX_SIZE_MM, "mm");
/// Obstacle heights: up to 10 m, mm.
pub const HEIGHT_MM: Range = Range::positive_up_to(10_000.0, "mm");
/// Search and sweep steps over strokes: up to 1 m, mm (the grids cap their point count).
pub const STEP_MM: Range = Range::positive_up_to(1_000.0, "mm");
/// A stroke change or a sweep end: finite, mm (the cylinder's range bounds it).
pub const STROKE_MM: Range = Range::finite("mm");
/// Vehicle speeds: 1 mm/s to 50 m/s.
pub const SPEED_M_S: Range = Range::between(0.001, 50.0, "m/s");
/// Longitudinal accelerations: ±100 m/s² (10 g).
pub const ACCEL_M_S2: Range = Range::between(-100.0, 100.0, "m/s²");
/// A step in acceleration for a sweep: up to 100 m/s².
pub const ACCEL_STEP_M_S2: Range = Range::positive_up_to(100.0, "m/s²");
/// Pitch angles of a unit: ±90°.
pub const PITCH_DEG: Range = Range::between(-90.0, 90.0, "°");
/// Relative pitch between two units: ±180°.
pub const RELATIVE_PITCH_DEG: Range = Range::between(-180.0, 180.0, "°");
/// Durations of a phase or a crossing: up to an hour, s.
pub const DURATION_S: Range = Range::positive_up_to(3_600.0, "s");
/// The recovery phase of a plan: 1 ms to an hour (a shorter one is a step, not a phase).
pub const RECOVERY_S: Range = Range::between(0.001, 3_600.0, "s");
/// Trajectory sample spacing: 0.1 ms to 10 s.
pub const SAMPLE_S: Range = Range::between(1e-4, 10.0, "s");
/// Cylinder stroke rates: up to 10 m/s, mm/s.
pub const STROKE_RATE_MM_S: Range = Range::positive_up_to(10_000.0, "mm/s");
/// Sprocket angular accelerations: up to 10⁴ rad/s².
pub const SPROCKET_ACCEL_RAD_S2: Range = Range::positive_up_to(10_000.0, "rad/s²");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_the_range_or_not_finite_are_refused_with_the_range() {
        assert_eq!(LENGTH_MM.parse("100"), Ok(100.0));
        assert_eq!(LENGTH_MM.parse(" 1e5 "), Ok(100_000.0));
        for bad in ["0", "-1", "1e308", "inf", "NaN", "1e5.1"] {
            assert!(LENGTH_MM.parse(bad).is_err(), "{bad}");
        }
        assert_eq!(
            LENGTH_MM.parse("1e308"),
            Err("must be a number > 0 and ≤ 100000 mm".to_string())
        );
        assert_eq!(
            LENGTH_MM.parse("abc"),
            Err("not a number; must be a number > 0 and ≤ 100000 mm".to_string())
        );
        assert_eq!(ACCEL_M_S2.parse("-0.5"), Ok(-0.5));
        assert_eq!(STROKE_MM.parse("-1e-1"), Ok(-0.1));
        assert_eq!(
            STROKE_MM.parse("inf"),
            Err("must be a finite number".to_string())
        );
    }
}
