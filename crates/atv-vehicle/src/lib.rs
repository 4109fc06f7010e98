//! Vehicle files for `atv`: what an articulated tracked vehicle is made of.
//!
//! A vehicle file is JSON: a chain of tracked `units` joined by pitch `joints`, with the
//! unit of every quantity in its field name (`mass_kg`, `arm_length_mm`). This crate reads
//! such a file into a [`RawVehicle`] (serde, unknown fields refused), applies `PATH=VALUE`
//! [`Override`]s for parameter studies, and validates the result into a [`Vehicle`] in SI
//! units, reporting *every* problem with its field path. Every [`Vehicle`] in memory is
//! valid; nothing downstream re-checks it.
//!
//! The paper's vehicle (Li et al., *Biomimetics* 2026, Tables 3–4) is embedded as the
//! default, [`Vehicle::paper`].
//!
//! This crate knows no mechanics beyond what validation needs (the torsion bar's unloaded
//! angle, the cylinder triangle) and does no file or terminal I/O: callers pass text.
//!
//! ```
//! use atv_vehicle::{load, Override, PAPER_VEHICLE_JSON};
//!
//! let softer: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5".parse()?;
//! let vehicle = load(PAPER_VEHICLE_JSON, &[softer])?;
//! assert_eq!(vehicle.units()[0].suspension.torsion_stiffness, 61.5);
//! assert_eq!(vehicle.unit_count(), 2);
//! assert!((vehicle.units()[1].mass - 450.0).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod model;
mod overrides;
mod raw;
mod validate;

pub use model::{
    BodyOffset, Cylinder, DriveLimits, Ground, Joint, Suspension, Track, Unit, Vehicle,
};
pub use overrides::{Override, OverrideError, field_values};
pub use raw::{
    DEFAULT_EDGE_FRICTION, RawCylinder, RawGround, RawJoint, RawOffset, RawSuspension, RawTrack,
    RawUnit, RawVehicle,
};
pub use validate::{
    MAX_CYLINDER_SPEED_MM_S, MAX_LENGTH_MM, MAX_MASS_KG, MAX_ROAD_WHEELS,
    MAX_SPROCKET_ACCEL_RAD_S2, MAX_SPROCKET_SPEED_RAD_S, MAX_UNITS, Problem, ValidationErrors,
    show as show_value,
};

use thiserror::Error;

/// The paper's vehicle file, as shipped in `fixtures/vehicles/paper.json`.
pub const PAPER_VEHICLE_JSON: &str = include_str!("../../../fixtures/vehicles/paper.json");

/// Why a vehicle could not be loaded.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// The text is not JSON (or ends early).
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// The JSON does not fit the schema: unknown or missing field, wrong type.
    #[error("{path}: {message}{}", position.map(|(l, c)| format!(" (line {l}, column {c})")).unwrap_or_default())]
    Schema {
        /// Field path where it went wrong, e.g. `units[1].suspension`.
        path: String,
        /// Line and column in the file, when the error comes from file text.
        position: Option<(usize, usize)>,
        /// serde's description.
        message: String,
    },
    /// The file fits the schema but describes an impossible vehicle.
    #[error(transparent)]
    Invalid(#[from] ValidationErrors),
    /// An override could not be applied.
    #[error(transparent)]
    Override(#[from] OverrideError),
}

fn schema_error(
    error: serde_path_to_error::Error<serde_json::Error>,
    from_text: bool,
) -> VehicleError {
    let path = error.path().to_string();
    let inner = error.into_inner();
    let position = from_text.then(|| (inner.line(), inner.column()));
    // serde_json appends " at line L column C" to its messages; the position is kept
    // separately, so strip it to avoid saying it twice.
    let message = inner.to_string();
    let message = match message.rfind(" at line ") {
        Some(cut) if from_text => message[..cut].to_string(),
        _ => message,
    };
    VehicleError::Schema {
        path: if path == "." {
            "(top level)".to_string()
        } else {
            path
        },
        position,
        message,
    }
}

/// Where `input` has an array that the schema reads as a struct (serde would take a
/// struct's fields from a list in order; a vehicle file names every field), by comparing
/// it with the vehicle serialised back: the path of the first such array.
fn struct_from_array(
    input: &serde_json::Value,
    parsed: &serde_json::Value,
    path: &str,
) -> Option<String> {
    use serde_json::Value;
    match (input, parsed) {
        (Value::Array(_), Value::Object(_)) => Some(path.to_string()),
        (Value::Object(fields), Value::Object(parsed)) => fields.iter().find_map(|(key, value)| {
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            parsed
                .get(key)
                .and_then(|twin| struct_from_array(value, twin, &child))
        }),
        (Value::Array(items), Value::Array(parsed)) => items
            .iter()
            .zip(parsed)
            .enumerate()
            .find_map(|(index, (item, twin))| {
                struct_from_array(item, twin, &format!("{path}[{index}]"))
            }),
        _ => None,
    }
}

/// Reads vehicle-file text into its raw form: JSON syntax and schema only. A UTF-8
/// byte-order mark at the start is skipped; every struct must be a JSON object.
pub fn parse_raw(text: &str) -> Result<RawVehicle, VehicleError> {
    parse_document(text, "vehicle")
}

/// Reads the text of any `atv` JSON file (`what`: "vehicle", "terrain") into its raw
/// serde form `T`, the way vehicle files are read: a UTF-8 byte-order mark at the start is
/// skipped, syntax errors carry line and column, schema errors the field path, trailing
/// text is refused, and every struct must be a JSON object with named fields.
pub fn parse_document<T>(text: &str, what: &str) -> Result<T, VehicleError>
where
    T: serde::de::DeserializeOwned + serde::Serialize,
{
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let raw: T = parse_schema(text, what)?;
    if let (Ok(input), Ok(parsed)) = (
        serde_json::from_str::<serde_json::Value>(text),
        serde_json::to_value(&raw),
    ) && let Some(path) = struct_from_array(&input, &parsed, "")
    {
        return Err(VehicleError::Schema {
            path,
            position: None,
            message: "expected a JSON object with named fields, found an array".to_string(),
        });
    }
    Ok(raw)
}

fn parse_schema<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, VehicleError> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let raw: T =
        serde_path_to_error::deserialize(&mut deserializer).map_err(|error| {
            match error.inner().classify() {
                serde_json::error::Category::Data => schema_error(error, true),
                _ => {
                    let inner = error.into_inner();
                    let message = inner.to_string();
                    let message = match message.rfind(" at line ") {
                        Some(cut) => message[..cut].to_string(),
                        None => message,
                    };
                    VehicleError::Syntax {
                        line: inner.line(),
                        column: inner.column(),
                        message,
                    }
                }
            }
        })?;
    deserializer.end().map_err(|inner| VehicleError::Syntax {
        line: inner.line(),
        column: inner.column(),
        message: format!("trailing characters after the {what} object"),
    })?;
    Ok(raw)
}

/// Applies overrides in order to a raw vehicle; the result still needs validation.
pub fn apply_overrides(
    raw: &RawVehicle,
    overrides: &[Override],
) -> Result<RawVehicle, VehicleError> {
    if overrides.is_empty() {
        return Ok(raw.clone());
    }
    let mut tree = serde_json::to_value(raw).map_err(|error| VehicleError::Schema {
        path: "(top level)".to_string(),
        position: None,
        message: error.to_string(),
    })?;
    for item in overrides {
        item.apply(&mut tree)?;
    }
    serde_path_to_error::deserialize(tree).map_err(|error| schema_error(error, false))
}

/// Reads, overrides and validates a vehicle file.
///
/// ```
/// use atv_vehicle::{Override, PAPER_VEHICLE_JSON, load};
///
/// // The paper's vehicle with both units' torsion bars at half stiffness.
/// let soft: Override = "units[*].suspension.torsion_stiffness_n_m_per_rad=61.5".parse()?;
/// let vehicle = load(PAPER_VEHICLE_JSON, &[soft])?;
/// assert_eq!(vehicle.units()[1].suspension.torsion_stiffness, 61.5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load(text: &str, overrides: &[Override]) -> Result<Vehicle, VehicleError> {
    let raw = apply_overrides(&parse_raw(text)?, overrides)?;
    Ok(Vehicle::try_from(&raw)?)
}

impl Vehicle {
    /// The paper's vehicle (Tables 3–4, with `docs/model.md` for what the paper leaves
    /// out).
    pub fn paper() -> Vehicle {
        load(PAPER_VEHICLE_JSON, &[]).expect("the embedded paper vehicle is valid (tested)")
    }

    /// The vehicle file this vehicle was validated from, exactly: edit it and validate
    /// again ([`RawVehicle::validate`]) for a changed vehicle.
    ///
    /// ```
    /// use atv_vehicle::Vehicle;
    ///
    /// let mut raw = Vehicle::paper().to_raw();
    /// raw.units[1].mass_kg = 540.0;
    /// let heavier = raw.validate()?;
    /// assert_eq!(heavier.units()[1].mass, 540.0);
    /// assert_eq!(heavier.to_raw(), raw);
    /// # Ok::<(), atv_vehicle::ValidationErrors>(())
    /// ```
    pub fn to_raw(&self) -> RawVehicle {
        self.raw.clone()
    }
}

impl RawVehicle {
    /// The paper's vehicle file, as parsed from [`PAPER_VEHICLE_JSON`].
    pub fn paper() -> RawVehicle {
        parse_raw(PAPER_VEHICLE_JSON).expect("the embedded paper vehicle parses (tested)")
    }

    /// Validates the file: the vehicle, or every physical problem with its field path.
    ///
    /// # Errors
    ///
    /// [`ValidationErrors`] listing every problem found.
    pub fn validate(&self) -> Result<Vehicle, ValidationErrors> {
        Vehicle::try_from(self)
    }
}

#[cfg(test)]
mod tests;
