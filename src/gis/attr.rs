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

/// The no-data value [`numeric_columns`] writes for empty cells (GOCAD's usual).
pub const PROPERTY_NO_DATA: f64 = -99999.0;

/// One numeric attribute as per-vertex values (a GOCAD property with `ESIZES 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct NumericColumn {
    /// The attribute name.
    pub name: String,
    /// One value per vertex.
    pub values: Vec<f64>,
    /// [`PROPERTY_NO_DATA`] when some value is missing, else `None`.
    pub no_data: Option<f64>,
}

/// What [`numeric_columns`] found.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct NumericColumns {
    /// One column per numeric attribute, in order of first appearance.
    pub columns: Vec<NumericColumn>,
    /// The attributes left out because a value is not a number (or none is set).
    pub not_numeric: Vec<String>,
}

/// The value of an attribute as a property value: `Ok(None)` for no data, `Err(())` when
/// it is not numeric.
fn property_value(v: &AttrValue) -> Result<Option<f64>, ()> {
    match v {
        AttrValue::Null => Ok(None),
        AttrValue::Number(x) => Ok(x.is_finite().then_some(*x)),
        AttrValue::Bool(b) => Ok(Some(if *b { 1.0 } else { 0.0 })),
        AttrValue::Text(s) if s.trim().is_empty() => Ok(None),
        AttrValue::Text(s) => match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(()),
        },
        AttrValue::Date(_) => Err(()),
    }
}

/// Per-vertex property values (for GOCAD properties) from the attributes of records,
/// each record given with the number of vertices it covers (1 for a point, the vertex
/// count of a line feature).
///
/// An attribute becomes a column when every value is a number (DBF numbers, CSV text
/// that parses as a finite number; DBF logicals as 1/0) or empty, and at least one is
/// set; empty and non-finite values are [`PROPERTY_NO_DATA`], and the column then
/// declares that no-data value. Names in `skip` (compared case-insensitively, e.g. the
/// coordinate columns) are left out; attributes are taken in order of first appearance.
pub fn numeric_columns<'a, I>(rows: I, skip: &[&str]) -> NumericColumns
where
    I: IntoIterator<Item = (&'a [(String, AttrValue)], usize)>,
{
    let rows: Vec<(&[(String, AttrValue)], usize)> = rows.into_iter().collect();
    let mut names: Vec<&str> = Vec::new();
    for (r, _) in &rows {
        for (n, _) in r.iter() {
            if !skip.iter().any(|s| s.eq_ignore_ascii_case(n))
                && !names.iter().any(|m| m.eq_ignore_ascii_case(n))
            {
                names.push(n);
            }
        }
    }
    let mut out = NumericColumns {
        columns: Vec::new(),
        not_numeric: Vec::new(),
    };
    'names: for name in names {
        let mut values = Vec::new();
        let (mut any_set, mut any_missing) = (false, false);
        for (r, n) in &rows {
            let v = match find_attr(r, name).map(property_value).unwrap_or(Ok(None)) {
                Ok(v) => v,
                Err(()) => {
                    out.not_numeric.push(name.to_string());
                    continue 'names;
                }
            };
            any_set |= v.is_some();
            any_missing |= v.is_none();
            values.extend(std::iter::repeat_n(v.unwrap_or(PROPERTY_NO_DATA), *n));
        }
        if !any_set {
            out.not_numeric.push(name.to_string());
            continue;
        }
        out.columns.push(NumericColumn {
            name: name.to_string(),
            values,
            no_data: any_missing.then_some(PROPERTY_NO_DATA),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numeric_columns_types_no_data_and_repeats() {
        let t = |s: &str| AttrValue::Text(s.into());
        let r1 = [
            ("x".to_string(), t("1")),
            ("grade".to_string(), t("2.5")),
            ("name".to_string(), t("a")),
            ("ok".to_string(), AttrValue::Bool(true)),
        ];
        let r2 = [
            ("x".to_string(), t("2")),
            ("grade".to_string(), AttrValue::Null),
            ("name".to_string(), t("7")),
            ("ok".to_string(), AttrValue::Bool(false)),
        ];
        let p = numeric_columns([(&r1[..], 2), (&r2[..], 1)], &["X"]);
        assert_eq!(p.not_numeric, ["name"]);
        let names: Vec<&str> = p.columns.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["grade", "ok"]);
        assert_eq!(p.columns[0].values, [2.5, 2.5, PROPERTY_NO_DATA]);
        assert_eq!(p.columns[0].no_data, Some(PROPERTY_NO_DATA));
        assert_eq!(p.columns[1].values, [1.0, 1.0, 0.0]);
        assert_eq!(p.columns[1].no_data, None);
    }
}
