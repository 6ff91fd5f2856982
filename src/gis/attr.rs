//! Attribute values of Shapefile (DBF) records and CSV columns.

use std::fmt;

/// One attribute value from a DBF record or a CSV cell.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// An empty cell or a DBF null.
    Null,
    /// Text (DBF character field; every non-empty CSV cell, numbers parsed on use).
    Text(String),
    /// A number (DBF numeric, float, double, integer, currency fields).
    Number(f64),
    /// A DBF logical field.
    Bool(bool),
    /// A DBF date, as `YYYY-MM-DD`.
    Date(String),
}

impl AttrValue {
    /// The value as a number: numbers as they are, text parsed as `f64` (after trimming).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            AttrValue::Number(v) => Some(*v),
            AttrValue::Text(s) => s.trim().parse().ok(),
            _ => None,
        }
    }

    /// Whether the value is empty (null or blank text).
    pub fn is_empty(&self) -> bool {
        match self {
            AttrValue::Null => true,
            AttrValue::Text(s) => s.trim().is_empty(),
            _ => false,
        }
    }
}

impl fmt::Display for AttrValue {
    /// Numbers print in shortest round-trip form; null prints as an empty string.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AttrValue::Null => Ok(()),
            AttrValue::Text(s) | AttrValue::Date(s) => f.write_str(s),
            AttrValue::Number(v) => write!(f, "{v}"),
            AttrValue::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// Look a field up by name, case-insensitively.
pub(crate) fn find_attr<'a>(attrs: &'a [(String, AttrValue)], name: &str) -> Option<&'a AttrValue> {
    attrs
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|(_, v)| v)
}
