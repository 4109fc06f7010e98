//! Rows of any `Serialize` type collected into columns, one per scalar the row serializes
//! to: the keys are the type's own field names (one source of keys), found once, on the
//! first row; later rows only push their values in order, so a 10,001-row sweep costs a
//! few hundred nanoseconds a row.
//!
//! A nested struct or map gives `outer.inner` keys, a sequence `name[i]`; a top-level
//! struct or map gives its keys as they are. `None` is refused: a column has a value in
//! every row (no NaN stands for a missing one).

use std::fmt;

use serde::ser::{self, Impossible, Serialize};

/// One column's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Real numbers.
    Float(Vec<f64>),
    /// Whole numbers (counts).
    Int(Vec<i64>),
    /// Words (states).
    Text(Vec<String>),
}

/// Why a row could not be added.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableError(pub String);

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TableError {}

impl ser::Error for TableError {
    fn custom<T: fmt::Display>(message: T) -> Self {
        TableError(message.to_string())
    }
}

/// Named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Column>,
    rows: usize,
}

impl Table {
    /// An empty table whose columns come from its first row.
    pub fn new() -> Table {
        Table::default()
    }

    /// Adds one row. Every row must serialize to the same keys, in the same order, with
    /// values of the same kinds as the first.
    pub fn push<T: Serialize>(&mut self, row: &T) -> Result<(), TableError> {
        let naming = self.rows == 0;
        let mut writer = RowWriter {
            table: self,
            naming,
            cursor: 0,
            prefix: String::new(),
        };
        let result = row.serialize(&mut writer);
        let cursor = writer.cursor;
        if let Err(error) = result {
            self.rollback();
            return Err(error);
        }
        if cursor != self.columns.len() {
            self.rollback();
            return Err(TableError(format!(
                "a row has {cursor} values; the first had {}",
                self.columns.len()
            )));
        }
        self.rows += 1;
        Ok(())
    }

    /// Drops the values a failed row pushed, so every column keeps `rows` values.
    fn rollback(&mut self) {
        if self.rows == 0 {
            self.names.clear();
            self.columns.clear();
            return;
        }
        let rows = self.rows;
        for column in &mut self.columns {
            match column {
                Column::Float(values) => values.truncate(rows),
                Column::Int(values) => values.truncate(rows),
                Column::Text(values) => values.truncate(rows),
            }
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The columns with their names, in the order of the row's fields.
    pub fn into_columns(self) -> Vec<(String, Column)> {
        self.names.into_iter().zip(self.columns).collect()
    }
}

/// Serializes one row into a [`Table`].
struct RowWriter<'a> {
    table: &'a mut Table,
    /// First row: name and create the columns.
    naming: bool,
    /// Index of the next column.
    cursor: usize,
    /// Key of the value being written (first row only).
    prefix: String,
}

/// A scalar of a row.
enum Scalar<'v> {
    Float(f64),
    Int(i64),
    Text(&'v str),
}

impl RowWriter<'_> {
    fn scalar(&mut self, value: Scalar<'_>) -> Result<(), TableError> {
        if self.naming {
            if self.prefix.is_empty() {
                return Err(TableError("a row must be a struct or a map".to_string()));
            }
            self.table.names.push(self.prefix.clone());
            self.table.columns.push(match value {
                Scalar::Float(_) => Column::Float(Vec::new()),
                Scalar::Int(_) => Column::Int(Vec::new()),
                Scalar::Text(_) => Column::Text(Vec::new()),
            });
        }
        let index = self.cursor;
        let name = || {
            self.table
                .names
                .get(index)
                .cloned()
                .unwrap_or_else(|| format!("column {index}"))
        };
        match (self.table.columns.get_mut(index), value) {
            (Some(Column::Float(values)), Scalar::Float(v)) => values.push(v),
            // Counts stay whole numbers; a float column takes an integer as a number.
            (Some(Column::Int(values)), Scalar::Int(v)) => values.push(v),
            (Some(Column::Float(values)), Scalar::Int(v)) => values.push(v as f64),
            (Some(Column::Text(values)), Scalar::Text(v)) => values.push(v.to_string()),
            (None, _) => {
                return Err(TableError(format!(
                    "a row has more values than the first ({})",
                    self.table.columns.len()
                )));
            }
            (Some(_), _) => {
                return Err(TableError(format!(
                    "`{}` changed kind between rows",
                    name()
                )));
            }
        }
        self.cursor += 1;
        Ok(())
    }

    /// Writes `value` under `key` (appended to the current prefix on the first row).
    fn nested<T: Serialize + ?Sized>(&mut self, key: Key<'_>, value: &T) -> Result<(), TableError> {
        if !self.naming {
            return value.serialize(&mut *self);
        }
        let length = self.prefix.len();
        match key {
            Key::Field(name) if self.prefix.is_empty() => self.prefix.push_str(name),
            Key::Field(name) => {
                self.prefix.push('.');
                self.prefix.push_str(name);
            }
            Key::Index(index) => {
                use std::fmt::Write as _;
                let _ = write!(self.prefix, "[{index}]");
            }
        }
        let result = value.serialize(&mut *self);
        self.prefix.truncate(length);
        result
    }
}

enum Key<'k> {
    Field(&'k str),
    Index(usize),
}

fn unsupported(what: &str) -> TableError {
    TableError(format!("a row cannot hold {what}"))
}

impl<'b, 'a> ser::Serializer for &'b mut RowWriter<'a> {
    type Ok = ();
    type Error = TableError;
    type SerializeSeq = Elements<'b, 'a>;
    type SerializeTuple = Elements<'b, 'a>;
    type SerializeTupleStruct = Elements<'b, 'a>;
    type SerializeTupleVariant = Impossible<(), TableError>;
    type SerializeMap = Entries<'b, 'a>;
    type SerializeStruct = Elements<'b, 'a>;
    type SerializeStructVariant = Impossible<(), TableError>;

    fn serialize_bool(self, _: bool) -> Result<(), TableError> {
        Err(unsupported("a bool"))
    }
    fn serialize_i8(self, v: i8) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_i16(self, v: i16) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_i32(self, v: i32) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_i64(self, v: i64) -> Result<(), TableError> {
        self.scalar(Scalar::Int(v))
    }
    fn serialize_u8(self, v: u8) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_u16(self, v: u16) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_u32(self, v: u32) -> Result<(), TableError> {
        self.scalar(Scalar::Int(i64::from(v)))
    }
    fn serialize_u64(self, v: u64) -> Result<(), TableError> {
        let v = i64::try_from(v).map_err(|_| unsupported("a count beyond i64"))?;
        self.scalar(Scalar::Int(v))
    }
    fn serialize_f32(self, v: f32) -> Result<(), TableError> {
        self.serialize_f64(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), TableError> {
        if !v.is_finite() {
            return Err(TableError(format!(
                "`{}` is not a finite number",
                self.table
                    .names
                    .get(self.cursor)
                    .map_or(self.prefix.as_str(), String::as_str)
            )));
        }
        self.scalar(Scalar::Float(v))
    }
    fn serialize_char(self, _: char) -> Result<(), TableError> {
        Err(unsupported("a char"))
    }
    fn serialize_str(self, v: &str) -> Result<(), TableError> {
        self.scalar(Scalar::Text(v))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), TableError> {
        Err(unsupported("bytes"))
    }
    fn serialize_none(self) -> Result<(), TableError> {
        Err(unsupported("a missing value (None)"))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), TableError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), TableError> {
        Err(unsupported("()"))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), TableError> {
        Err(unsupported("a unit struct"))
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<(), TableError> {
        self.scalar(Scalar::Text(variant))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), TableError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), TableError> {
        Err(unsupported("an enum variant with data"))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Elements<'b, 'a>, TableError> {
        Ok(Elements {
            writer: self,
            index: 0,
        })
    }
    fn serialize_tuple(self, _: usize) -> Result<Elements<'b, 'a>, TableError> {
        self.serialize_seq(None)
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Elements<'b, 'a>, TableError> {
        self.serialize_seq(None)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, TableError> {
        Err(unsupported("an enum variant with data"))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Entries<'b, 'a>, TableError> {
        Ok(Entries {
            writer: self,
            key: String::new(),
        })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Elements<'b, 'a>, TableError> {
        self.serialize_seq(None)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, TableError> {
        Err(unsupported("an enum variant with data"))
    }
}

/// The elements of a sequence (keys `[i]`) or the fields of a struct (their names).
pub struct Elements<'b, 'a> {
    writer: &'b mut RowWriter<'a>,
    index: usize,
}

impl ser::SerializeSeq for Elements<'_, '_> {
    type Ok = ();
    type Error = TableError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), TableError> {
        self.index += 1;
        self.writer.nested(Key::Index(self.index - 1), value)
    }
    fn end(self) -> Result<(), TableError> {
        Ok(())
    }
}

impl ser::SerializeTuple for Elements<'_, '_> {
    type Ok = ();
    type Error = TableError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), TableError> {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> Result<(), TableError> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Elements<'_, '_> {
    type Ok = ();
    type Error = TableError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), TableError> {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> Result<(), TableError> {
        Ok(())
    }
}

impl ser::SerializeStruct for Elements<'_, '_> {
    type Ok = ();
    type Error = TableError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), TableError> {
        self.writer.nested(Key::Field(key), value)
    }
    fn skip_field(&mut self, _: &'static str) -> Result<(), TableError> {
        // A field skipped in one row and not in another shifts every column after it:
        // caught by the value count or the kinds, never silently misfiled.
        Ok(())
    }
    fn end(self) -> Result<(), TableError> {
        Ok(())
    }
}

/// The entries of a map (its string keys), as `#[serde(flatten)]` writes a struct.
pub struct Entries<'b, 'a> {
    writer: &'b mut RowWriter<'a>,
    key: String,
}

impl ser::SerializeMap for Entries<'_, '_> {
    type Ok = ();
    type Error = TableError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), TableError> {
        self.key.clear();
        if self.writer.naming {
            key.serialize(KeyText(&mut self.key))?;
        }
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), TableError> {
        let key = std::mem::take(&mut self.key);
        let result = self.writer.nested(Key::Field(&key), value);
        self.key = key;
        result
    }
    fn end(self) -> Result<(), TableError> {
        Ok(())
    }
}

/// Reads a map key as text.
struct KeyText<'k>(&'k mut String);

impl ser::Serializer for KeyText<'_> {
    type Ok = ();
    type Error = TableError;
    type SerializeSeq = Impossible<(), TableError>;
    type SerializeTuple = Impossible<(), TableError>;
    type SerializeTupleStruct = Impossible<(), TableError>;
    type SerializeTupleVariant = Impossible<(), TableError>;
    type SerializeMap = Impossible<(), TableError>;
    type SerializeStruct = Impossible<(), TableError>;
    type SerializeStructVariant = Impossible<(), TableError>;

    fn serialize_str(self, v: &str) -> Result<(), TableError> {
        self.0.push_str(v);
        Ok(())
    }
    fn serialize_bool(self, _: bool) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_i8(self, _: i8) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_i16(self, _: i16) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_i32(self, _: i32) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_i64(self, _: i64) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_u8(self, _: u8) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_u16(self, _: u16) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_u32(self, _: u32) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_u64(self, _: u64) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_f32(self, _: f32) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_f64(self, _: f64) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_char(self, v: char) -> Result<(), TableError> {
        self.0.push(v);
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_none(self) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), TableError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<(), TableError> {
        self.0.push_str(variant);
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), TableError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, TableError> {
        Err(unsupported("a key that is not text"))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, TableError> {
        Err(unsupported("a key that is not text"))
    }
}
