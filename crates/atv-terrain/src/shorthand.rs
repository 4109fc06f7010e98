//! The common obstacles as terrain files: flat ground at z = 0 from x = 0 to the obstacle,
//! which starts at `at_mm` (1000 mm by default, the paper's start distance).

use atv_vehicle::{Problem, ValidationErrors, show_value};

use crate::raw::RawTerrain;

/// Where an obstacle starts by default, mm: the paper's start distance (Section 5.3.1).
pub const DEFAULT_AT_MM: f64 = 1000.0;

/// An obstacle given by its sizes, mm and degrees (as in the file and on the command
/// line; the profile it makes is converted to SI like any terrain file).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Obstacle {
    /// The ground steps up by `height_mm` and stays up.
    StepUp {
        /// Rise, mm.
        height_mm: f64,
    },
    /// The ground steps down by `height_mm` and stays down.
    StepDown {
        /// Drop, mm.
        height_mm: f64,
    },
    /// A wall `height_mm` high and `width_mm` thick, ground level beyond it.
    Wall {
        /// Height, mm.
        height_mm: f64,
        /// Thickness along x, mm.
        width_mm: f64,
    },
    /// A trench `width_mm` wide and `depth_mm` deep.
    Trench {
        /// Width along x, mm.
        width_mm: f64,
        /// Depth, mm.
        depth_mm: f64,
    },
    /// `count` steps up, each `rise_mm` high and `run_mm` deep; a landing beyond the last.
    Stairs {
        /// Height of each step, mm.
        rise_mm: f64,
        /// Depth of each tread, mm.
        run_mm: f64,
        /// Number of steps.
        count: u32,
    },
    /// A ramp at `angle_deg` (negative: downhill), `length_mm` long along the slope, level
    /// beyond it.
    Slope {
        /// Angle from the horizontal, degrees, nose-up positive.
        angle_deg: f64,
        /// Length along the slope, mm.
        length_mm: f64,
    },
}

/// Most steps in a flight of stairs.
pub const MAX_STAIRS: u32 = 1000;
/// Largest obstacle size accepted, mm (100 m).
pub const MAX_SIZE_MM: f64 = 1.0e5;
/// Smallest obstacle size accepted, mm: below it an obstacle's corners coincide (a
/// 1e-300 mm trench is two repeated points, not a trench).
pub const MIN_SIZE_MM: f64 = 1.0;

impl std::fmt::Display for Obstacle {
    /// Its kind as `atv terrain` names it (`step-up`, `wall`, …).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.kind())
    }
}

impl Obstacle {
    /// The shorthand's kind as written on the command line (`step-up`, `trench`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Obstacle::StepUp { .. } => "step-up",
            Obstacle::StepDown { .. } => "step-down",
            Obstacle::Wall { .. } => "wall",
            Obstacle::Trench { .. } => "trench",
            Obstacle::Stairs { .. } => "stairs",
            Obstacle::Slope { .. } => "slope",
        }
    }

    /// The terrain file for the obstacle starting at x = `at_mm`. Every size is checked,
    /// each problem named by its field (`height_mm`, `at_mm`, …).
    pub fn terrain(&self, at_mm: f64) -> Result<RawTerrain, ValidationErrors> {
        let mut problems = Vec::new();
        let mut size = |path: &str, value: f64| {
            let expected = if !value.is_finite() {
                "must be a finite number".to_string()
            } else if value <= 0.0 {
                "must be > 0".to_string()
            } else if value < MIN_SIZE_MM {
                format!("must be ≥ {MIN_SIZE_MM} mm")
            } else if value > MAX_SIZE_MM {
                format!("must be ≤ {MAX_SIZE_MM} mm")
            } else {
                return;
            };
            problems.push(Problem {
                path: path.to_string(),
                value: show_value(value),
                expected,
            });
        };
        match *self {
            Obstacle::StepUp { height_mm } | Obstacle::StepDown { height_mm } => {
                size("height_mm", height_mm);
            }
            Obstacle::Wall {
                height_mm,
                width_mm,
            } => {
                size("height_mm", height_mm);
                size("width_mm", width_mm);
            }
            Obstacle::Trench { width_mm, depth_mm } => {
                size("width_mm", width_mm);
                size("depth_mm", depth_mm);
            }
            Obstacle::Stairs {
                rise_mm, run_mm, ..
            } => {
                size("rise_mm", rise_mm);
                size("run_mm", run_mm);
            }
            Obstacle::Slope { length_mm, .. } => size("length_mm", length_mm),
        }
        if let Obstacle::Stairs { count, .. } = *self
            && !(1..=MAX_STAIRS).contains(&count)
        {
            problems.push(Problem {
                path: "count".to_string(),
                value: count.to_string(),
                expected: format!("must be between 1 and {MAX_STAIRS}"),
            });
        }
        if let Obstacle::Slope { angle_deg, .. } = *self
            && !(angle_deg.is_finite() && angle_deg.abs() < 90.0 && angle_deg.abs() > 0.0)
        {
            problems.push(Problem {
                path: "angle_deg".to_string(),
                value: show_value(angle_deg),
                expected: "must be a number in (-90, 90) degrees, not 0 (negative: downhill)"
                    .to_string(),
            });
        }
        if !(0.0..=MAX_SIZE_MM).contains(&at_mm) {
            problems.push(Problem {
                path: "at_mm".to_string(),
                value: show_value(at_mm),
                expected: format!("must be in [0, {MAX_SIZE_MM}] mm"),
            });
        }
        if let Some(errors) = ValidationErrors::new("obstacle", problems) {
            return Err(errors);
        }
        let a = at_mm;
        let (name, points_mm) = match *self {
            Obstacle::StepUp { height_mm: h } => (
                format!("step up {} mm", show_value(h)),
                vec![[0.0, 0.0], [a, 0.0], [a, h]],
            ),
            Obstacle::StepDown { height_mm: h } => (
                format!("step down {} mm", show_value(h)),
                vec![[0.0, 0.0], [a, 0.0], [a, -h]],
            ),
            Obstacle::Wall {
                height_mm: h,
                width_mm: w,
            } => (
                format!("wall {} mm high, {} mm wide", show_value(h), show_value(w)),
                vec![[0.0, 0.0], [a, 0.0], [a, h], [a + w, h], [a + w, 0.0]],
            ),
            Obstacle::Trench {
                width_mm: w,
                depth_mm: d,
            } => (
                format!(
                    "trench {} mm wide, {} mm deep",
                    show_value(w),
                    show_value(d)
                ),
                vec![[0.0, 0.0], [a, 0.0], [a, -d], [a + w, -d], [a + w, 0.0]],
            ),
            Obstacle::Stairs {
                rise_mm: r,
                run_mm: t,
                count,
            } => {
                let mut points = vec![[0.0, 0.0]];
                for step in 0..count {
                    let x = a + f64::from(step) * t;
                    points.push([x, f64::from(step) * r]);
                    points.push([x, f64::from(step + 1) * r]);
                }
                (
                    format!(
                        "stairs: {count} steps, rise {} mm, run {} mm",
                        show_value(r),
                        show_value(t)
                    ),
                    points,
                )
            }
            Obstacle::Slope {
                angle_deg,
                length_mm: l,
            } => {
                let angle = angle_deg.to_radians();
                (
                    format!(
                        "slope {}°, {} mm long",
                        show_value(angle_deg),
                        show_value(l)
                    ),
                    vec![[0.0, 0.0], [a, 0.0], [a + l * angle.cos(), l * angle.sin()]],
                )
            }
        };
        // At x = 0 the obstacle may start at once: drop the leading flat point then.
        let points_mm = if a <= 0.0 {
            points_mm.into_iter().skip(1).collect()
        } else {
            points_mm
        };
        Ok(RawTerrain { name, points_mm })
    }
}
