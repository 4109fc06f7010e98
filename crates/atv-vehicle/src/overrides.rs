//! `PATH=VALUE` overrides of single vehicle-file fields, for parameter studies.
//!
//! A path names a field as the file spells it: `units[1].mass_kg`,
//! `joints[0].front_cylinder.a_mm`, with `[*]` for every element of an array
//! (`units[*].suspension.torsion_stiffness_n_m_per_rad`). An override may only replace a
//! field that exists, and only with a value of the same kind; the result is then validated
//! like any file. The optional actuator limits (`joints[*].front_cylinder.max_speed_mm_s`,
//! `units[*].max_sprocket_torque_n_m`, …) exist in every vehicle, as `null` when the file
//! leaves them out, so they can be set on any file.

use std::fmt;
use std::str::FromStr;

use serde_json::Value;
use thiserror::Error;

/// Why an override could not be read or applied.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum OverrideError {
    /// The text is not of the form `PATH=VALUE`.
    #[error("override `{text}`: expected PATH=VALUE, e.g. units[*].mass_kg=500")]
    NotAnAssignment {
        /// The text as given.
        text: String,
    },
    /// The path is not a dotted field path with optional `[N]` / `[*]` indices.
    #[error("override path `{path}`: {reason}")]
    BadPath {
        /// The path as given.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The path names no field of the vehicle file.
    #[error("override path `{path}`: {reason}")]
    NoSuchField {
        /// The path as given.
        path: String,
        /// Where the lookup stopped and what exists there.
        reason: String,
    },
    /// The value does not fit the field.
    #[error("override `{path}={value}`: {reason}")]
    BadValue {
        /// The path as given.
        path: String,
        /// The value as given.
        value: String,
        /// What the field takes.
        reason: String,
    },
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    Field(String),
    Index(usize),
    Every,
}

/// One parsed `PATH=VALUE` override.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    path_text: String,
    segments: Vec<Segment>,
    value_text: String,
}

impl Override {
    /// The path as given.
    pub fn path(&self) -> &str {
        &self.path_text
    }
    /// The value as given.
    pub fn value(&self) -> &str {
        &self.value_text
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path_text, self.value_text)
    }
}

impl FromStr for Override {
    type Err = OverrideError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (path, value) = text
            .split_once('=')
            .map(|(path, value)| (path.trim(), value.trim()))
            .filter(|(path, value)| !path.is_empty() && !value.is_empty())
            .ok_or_else(|| OverrideError::NotAnAssignment {
                text: text.to_string(),
            })?;
        Ok(Override {
            path_text: path.to_string(),
            segments: parse_path(path)?,
            value_text: value.to_string(),
        })
    }
}

fn parse_path(path: &str) -> Result<Vec<Segment>, OverrideError> {
    let bad = |reason: &str| OverrideError::BadPath {
        path: path.to_string(),
        reason: reason.to_string(),
    };
    let mut segments = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let is_name =
            |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !is_name(name) {
            return Err(bad(
                "each part must be a field name made of letters, digits and _",
            ));
        }
        segments.push(Segment::Field(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| bad("unbalanced [ ]"))?;
            let index = &rest[1..close];
            segments.push(match index {
                "*" => Segment::Every,
                digits => Segment::Index(
                    digits
                        .parse()
                        .map_err(|_| bad("an index is a whole number or *"))?,
                ),
            });
            rest = &rest[close + 1..];
        }
    }
    Ok(segments)
}

/// Human form of a path prefix, for "where the lookup stopped" messages.
fn prefix(segments: &[Segment]) -> String {
    let mut out = String::new();
    for segment in segments {
        match segment {
            Segment::Field(name) if out.is_empty() => out.push_str(name),
            Segment::Field(name) => {
                out.push('.');
                out.push_str(name);
            }
            Segment::Index(index) => out.push_str(&format!("[{index}]")),
            Segment::Every => out.push_str("[*]"),
        }
    }
    if out.is_empty() {
        "the file".to_string()
    } else {
        out
    }
}

/// The numbers a field path names in a vehicle file held as JSON: one per element
/// matched (`[*]` matches every element), in file order. The path is checked as an
/// override's would be; a field that is not a number (a group, a list, a name, an
/// optional limit left out) is a [`OverrideError::BadValue`].
pub fn field_values(root: &Value, path: &str) -> Result<Vec<f64>, OverrideError> {
    let probe = Override {
        path_text: path.to_string(),
        segments: parse_path(path)?,
        value_text: String::new(),
    };
    let mut found = Vec::new();
    probe.read_at(root, 0, &mut found)?;
    Ok(found)
}

impl Override {
    fn read_at(
        &self,
        node: &Value,
        depth: usize,
        found: &mut Vec<f64>,
    ) -> Result<(), OverrideError> {
        let here = || prefix(&self.segments[..depth]);
        let missing = |reason: String| OverrideError::NoSuchField {
            path: self.path_text.clone(),
            reason,
        };
        let Some(segment) = self.segments.get(depth) else {
            return match node.as_f64() {
                Some(number) => {
                    found.push(number);
                    Ok(())
                }
                None => Err(OverrideError::BadValue {
                    path: self.path_text.clone(),
                    value: node.to_string(),
                    reason: "this field is not a number".to_string(),
                }),
            };
        };
        match (segment, node) {
            (Segment::Field(name), Value::Object(map)) => {
                let child = map.get(name).ok_or_else(|| {
                    let known = map.keys().cloned().collect::<Vec<_>>().join(", ");
                    missing(format!(
                        "{} has no field `{name}` (it has: {known})",
                        here()
                    ))
                })?;
                self.read_at(child, depth + 1, found)
            }
            (Segment::Index(index), Value::Array(items)) => {
                let child = items.get(*index).ok_or_else(|| {
                    missing(format!(
                        "{} has {} element(s); index {index} is out of range",
                        here(),
                        items.len()
                    ))
                })?;
                self.read_at(child, depth + 1, found)
            }
            (Segment::Every, Value::Array(items)) => items
                .iter()
                .try_for_each(|child| self.read_at(child, depth + 1, found)),
            (Segment::Field(name), _) => Err(missing(format!(
                "{} is not an object, so it has no field `{name}`",
                here()
            ))),
            (_, _) => Err(missing(format!(
                "{} is not an array, so it cannot be indexed",
                here()
            ))),
        }
    }

    /// Applies the override to a vehicle file held as JSON.
    pub fn apply(&self, root: &mut Value) -> Result<(), OverrideError> {
        self.apply_at(root, 0)
    }

    fn apply_at(&self, node: &mut Value, depth: usize) -> Result<(), OverrideError> {
        let here = || prefix(&self.segments[..depth]);
        let missing = |reason: String| OverrideError::NoSuchField {
            path: self.path_text.clone(),
            reason,
        };
        let Some(segment) = self.segments.get(depth) else {
            return self.assign(node);
        };
        match (segment, node) {
            (Segment::Field(name), Value::Object(map)) => {
                let known = map.keys().cloned().collect::<Vec<_>>().join(", ");
                let child = map.get_mut(name).ok_or_else(|| {
                    missing(format!(
                        "{} has no field `{name}` (it has: {known})",
                        here()
                    ))
                })?;
                self.apply_at(child, depth + 1)
            }
            (Segment::Index(index), Value::Array(items)) => {
                let count = items.len();
                let child = items.get_mut(*index).ok_or_else(|| {
                    missing(format!(
                        "{} has {count} element(s); index {index} is out of range",
                        here()
                    ))
                })?;
                self.apply_at(child, depth + 1)
            }
            (Segment::Every, Value::Array(items)) => items
                .iter_mut()
                .try_for_each(|child| self.apply_at(child, depth + 1)),
            (Segment::Field(name), _) => Err(missing(format!(
                "{} is not an object, so it has no field `{name}`",
                here()
            ))),
            (_, _) => Err(missing(format!(
                "{} is not an array, so it cannot be indexed",
                here()
            ))),
        }
    }

    fn assign(&self, target: &mut Value) -> Result<(), OverrideError> {
        let bad = |reason: &str| OverrideError::BadValue {
            path: self.path_text.clone(),
            value: self.value_text.clone(),
            reason: reason.to_string(),
        };
        *target = match target {
            Value::Number(_) => {
                let number: f64 = self
                    .value_text
                    .parse()
                    .map_err(|_| bad("the field takes a number"))?;
                if !number.is_finite() {
                    return Err(bad("the field takes a finite number"));
                }
                match self.value_text.parse::<u64>() {
                    Ok(whole) => Value::from(whole),
                    Err(_) => Value::from(number),
                }
            }
            Value::String(_) => Value::String(self.value_text.clone()),
            Value::Object(map) => {
                let fields = map.keys().cloned().collect::<Vec<_>>().join(", ");
                return Err(bad(&format!(
                    "this is a group of fields; name one of: {fields}"
                )));
            }
            Value::Array(_) => return Err(bad("this is a list; index it, e.g. [0] or [*]")),
            // An optional limit the file leaves out (serialised as null) takes a number.
            Value::Null => {
                let number: f64 = self
                    .value_text
                    .parse()
                    .map_err(|_| bad("the field is an optional limit; it takes a number"))?;
                if !number.is_finite() {
                    return Err(bad("the field takes a finite number"));
                }
                Value::from(number)
            }
            Value::Bool(_) => {
                return Err(bad("the file has no such value to replace"));
            }
        };
        Ok(())
    }
}
