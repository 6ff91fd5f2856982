//! Strike/dip stations: the in-memory record, the field-name options and detection, and
//! validation shared by the Shapefile and CSV readers.

use std::path::Path;

use super::attr::AttrValue;
use super::error::{GisError, SourceRef};
use crate::orient::{parse_orientation, Notation};

/// A strike/dip measurement station on the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// The station id (from the id field, else `station{N}` with N the 0-based record index).
    pub id: String,
    /// Easting (map x).
    pub x: f64,
    /// Northing (map y).
    pub y: f64,
    /// Elevation when the file gives one (PointZ geometry or a z column); usually draped later.
    pub z: Option<f64>,
    /// Dip angle in degrees, in [0, 90].
    pub dip_deg: f64,
    /// Dip direction (azimuth of the dip vector, clockwise from north) in degrees, in [0, 360).
    pub dip_direction_deg: f64,
    /// Whether the bed is marked overturned at this station.
    pub overturned: bool,
    /// The full record (DBF fields or CSV columns) in file order.
    pub attrs: Vec<(String, AttrValue)>,
    /// Where the station was read from, for messages.
    pub source: SourceRef,
}

/// Field names used to read stations. A field left `None` is detected among the common
/// names (case-insensitively, first match in the order listed in
/// [`StationOptions::DIP_NAMES`] etc.).
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct StationOptions {
    /// The dip angle field (degrees).
    pub dip_field: Option<String>,
    /// The dip direction (dip azimuth) field (degrees). Takes precedence over a strike field.
    pub dip_direction_field: Option<String>,
    /// The strike field (degrees, right-hand rule: dip direction = strike + 90).
    pub strike_field: Option<String>,
    /// The overturned-flag field (optional: absent means upright).
    pub overturned_field: Option<String>,
    /// The station id field.
    pub id_field: Option<String>,
    /// The x (easting) column of a CSV file.
    pub x_field: Option<String>,
    /// The y (northing) column of a CSV file.
    pub y_field: Option<String>,
    /// The z (elevation) column (CSV, or a DBF field overriding PointZ geometry); optional.
    pub z_field: Option<String>,
    /// One text field holding the whole orientation (`120/45`, `N30E/45SE`, `045/30 OT`),
    /// read in `notation`, instead of separate dip and azimuth fields. A trailing `OT`
    /// marks an overturned plane (as does the overturned field, if any).
    pub orientation_field: Option<String>,
    /// The notation of `orientation_field` (default dip-direction/dip).
    pub notation: Notation,
}

macro_rules! with_field {
    ($($fn:ident => $field:ident),* $(,)?) => {
        $(
            #[doc = concat!("Set `", stringify!($field), "`.")]
            pub fn $fn(mut self, name: impl Into<String>) -> Self {
                self.$field = Some(name.into());
                self
            }
        )*
    };
}

impl StationOptions {
    /// Names tried for the dip field.
    pub const DIP_NAMES: &'static [&'static str] = &["dip", "dip_angle", "dipangle"];
    /// Names tried for the dip direction field.
    pub const DIP_DIRECTION_NAMES: &'static [&'static str] = &[
        "dip_direction",
        "dipdirection",
        "dip_dir",
        "dipdir",
        "dip_azimuth",
        "dipazimuth",
        "azimuth",
        "dd",
    ];
    /// Names tried for the strike field (when no dip direction field is found).
    pub const STRIKE_NAMES: &'static [&'static str] = &["strike", "str"];
    /// Names tried for the overturned flag.
    pub const OVERTURNED_NAMES: &'static [&'static str] = &["overturned", "overturn", "ovt"];
    /// Names tried for the id.
    pub const ID_NAMES: &'static [&'static str] = &["id", "name", "station", "station_id"];
    /// Names tried for x.
    pub const X_NAMES: &'static [&'static str] =
        &["x", "easting", "east", "utm_e", "utm_x", "lon", "longitude"];
    /// Names tried for y.
    pub const Y_NAMES: &'static [&'static str] = &[
        "y", "northing", "north", "utm_n", "utm_y", "lat", "latitude",
    ];
    /// Names tried for z.
    pub const Z_NAMES: &'static [&'static str] = &["z", "elevation", "elev", "altitude", "height"];

    /// Options with every field detected.
    pub fn new() -> Self {
        Self::default()
    }

    /// Read the orientation from one text field written in `notation`.
    pub fn with_orientation_field(mut self, name: impl Into<String>, notation: Notation) -> Self {
        self.orientation_field = Some(name.into());
        self.notation = notation;
        self
    }

    with_field!(
        with_dip_field => dip_field,
        with_dip_direction_field => dip_direction_field,
        with_strike_field => strike_field,
        with_overturned_field => overturned_field,
        with_id_field => id_field,
        with_x_field => x_field,
        with_y_field => y_field,
        with_z_field => z_field,
    );
}

/// How the azimuth column is to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AzimuthKind {
    DipDirection,
    Strike,
}

/// Where a station table holds its orientation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum OrientCols {
    /// A dip column and an azimuth column.
    Angles {
        dip: usize,
        azimuth: usize,
        kind: AzimuthKind,
    },
    /// One text column in a notation.
    Text { column: usize, notation: Notation },
}

/// The resolved column indices of a station table.
#[derive(Debug, Clone)]
pub(crate) struct FieldMap {
    pub id: Option<usize>,
    pub orient: OrientCols,
    pub overturned: Option<usize>,
    pub x: Option<usize>,
    pub y: Option<usize>,
    pub z: Option<usize>,
}

fn find(names: &[String], wanted: &str) -> Option<usize> {
    names
        .iter()
        .position(|n| n.trim().eq_ignore_ascii_case(wanted))
}

fn detect(names: &[String], tried: &[&str]) -> Option<usize> {
    tried.iter().find_map(|t| find(names, t))
}

fn required(
    path: &Path,
    names: &[String],
    given: &Option<String>,
    tried: &'static [&'static str],
    role: &'static str,
) -> Result<usize, GisError> {
    match given {
        Some(f) => find(names, f).ok_or_else(|| GisError::MissingField {
            path: path.to_path_buf(),
            field: f.clone(),
            role,
            available: names.to_vec(),
        }),
        None => detect(names, tried).ok_or_else(|| GisError::NoField {
            path: path.to_path_buf(),
            role,
            tried: tried.to_vec(),
            available: names.to_vec(),
        }),
    }
}

fn optional(
    path: &Path,
    names: &[String],
    given: &Option<String>,
    tried: &'static [&'static str],
    role: &'static str,
) -> Result<Option<usize>, GisError> {
    match given {
        Some(_) => required(path, names, given, tried, role).map(Some),
        None => Ok(detect(names, tried)),
    }
}

impl FieldMap {
    fn resolve_angles(
        path: &Path,
        names: &[String],
        opts: &StationOptions,
    ) -> Result<OrientCols, GisError> {
        let dip = required(
            path,
            names,
            &opts.dip_field,
            StationOptions::DIP_NAMES,
            "dip",
        )?;
        let (azimuth, kind) = if opts.dip_direction_field.is_some() {
            let i = required(
                path,
                names,
                &opts.dip_direction_field,
                StationOptions::DIP_DIRECTION_NAMES,
                "dip direction",
            )?;
            (i, AzimuthKind::DipDirection)
        } else if opts.strike_field.is_some() {
            let i = required(
                path,
                names,
                &opts.strike_field,
                StationOptions::STRIKE_NAMES,
                "strike",
            )?;
            (i, AzimuthKind::Strike)
        } else if let Some(i) = detect(names, StationOptions::DIP_DIRECTION_NAMES) {
            (i, AzimuthKind::DipDirection)
        } else if let Some(i) = detect(names, StationOptions::STRIKE_NAMES) {
            (i, AzimuthKind::Strike)
        } else {
            let mut tried = StationOptions::DIP_DIRECTION_NAMES.to_vec();
            tried.extend_from_slice(StationOptions::STRIKE_NAMES);
            return Err(GisError::NoField {
                path: path.to_path_buf(),
                role: "dip direction or strike",
                tried,
                available: names.to_vec(),
            });
        };
        Ok(OrientCols::Angles { dip, azimuth, kind })
    }

    /// Resolve the options against a table's field names; `xy` when x/y are columns.
    pub(crate) fn resolve(
        path: &Path,
        names: &[String],
        opts: &StationOptions,
        xy: bool,
    ) -> Result<FieldMap, GisError> {
        let orient = if opts.orientation_field.is_some() {
            let column = required(path, names, &opts.orientation_field, &[], "orientation")?;
            OrientCols::Text {
                column,
                notation: opts.notation,
            }
        } else {
            Self::resolve_angles(path, names, opts)?
        };
        let overturned = optional(
            path,
            names,
            &opts.overturned_field,
            StationOptions::OVERTURNED_NAMES,
            "overturned",
        )?;
        let id = optional(path, names, &opts.id_field, StationOptions::ID_NAMES, "id")?;
        let (x, y) = if xy {
            (
                Some(required(
                    path,
                    names,
                    &opts.x_field,
                    StationOptions::X_NAMES,
                    "x",
                )?),
                Some(required(
                    path,
                    names,
                    &opts.y_field,
                    StationOptions::Y_NAMES,
                    "y",
                )?),
            )
        } else {
            (None, None)
        };
        // CSV: z detected; Shapefile: only a named z field overrides PointZ geometry.
        let z = if xy || opts.z_field.is_some() {
            optional(path, names, &opts.z_field, StationOptions::Z_NAMES, "z")?
        } else {
            None
        };
        Ok(FieldMap {
            id,
            orient,
            overturned,
            x,
            y,
            z,
        })
    }
}

/// The context of one record, for error messages.
pub(crate) struct RecordCtx<'a> {
    pub at: &'a SourceRef,
    pub station: Option<&'a str>,
}

impl RecordCtx<'_> {
    pub(crate) fn invalid(&self, field: &str, value: &AttrValue, reason: &'static str) -> GisError {
        GisError::InvalidValue {
            at: Box::new(self.at.clone()),
            station: self.station.map(str::to_string),
            field: field.to_string(),
            value: value.to_string(),
            reason,
        }
    }

    /// A finite number, or an error naming the field and value.
    pub(crate) fn number(&self, field: &str, value: &AttrValue) -> Result<f64, GisError> {
        if value.is_empty() {
            return Err(self.invalid(field, value, "is empty (a number is required)"));
        }
        let v = match value {
            AttrValue::Number(v) => *v,
            AttrValue::Text(s) => s
                .trim()
                .parse::<f64>()
                .map_err(|_| self.invalid(field, value, "is not a number"))?,
            _ => return Err(self.invalid(field, value, "is not a number")),
        };
        if !v.is_finite() {
            return Err(self.invalid(field, value, "is not a finite number"));
        }
        Ok(v)
    }

    fn dip(&self, field: &str, value: &AttrValue) -> Result<f64, GisError> {
        let v = self.number(field, value)?;
        if !(0.0..=90.0).contains(&v) {
            return Err(self.invalid(
                field,
                value,
                "is out of range: a dip must be within [0, 90] degrees",
            ));
        }
        Ok(v)
    }

    fn azimuth(&self, field: &str, value: &AttrValue) -> Result<f64, GisError> {
        let v = self.number(field, value)?;
        if !(0.0..=360.0).contains(&v) {
            return Err(self.invalid(
                field,
                value,
                "is out of range: an azimuth must be within [0, 360) degrees (360 is read as 0)",
            ));
        }
        Ok(if v == 360.0 { 0.0 } else { v })
    }

    fn flag(&self, field: &str, value: &AttrValue) -> Result<bool, GisError> {
        match value {
            AttrValue::Null => Ok(false),
            AttrValue::Bool(b) => Ok(*b),
            AttrValue::Number(v) if *v == 1.0 => Ok(true),
            AttrValue::Number(v) if *v == 0.0 => Ok(false),
            AttrValue::Text(s) => match s.trim().to_ascii_lowercase().as_str() {
                "1" | "true" | "t" | "yes" | "y" | "o" | "overturned" => Ok(true),
                "" | "0" | "false" | "f" | "no" | "n" | "u" | "upright" => Ok(false),
                _ => Err(self.invalid(field, value, FLAG_REASON)),
            },
            _ => Err(self.invalid(field, value, FLAG_REASON)),
        }
    }
}

const FLAG_REASON: &str = "is not an overturned flag (accepted: 1/0, true/false, t/f, yes/no, \
                           y/n, O/overturned, U/upright, empty = upright)";

/// Dip direction from a right-hand-rule strike: strike + 90 modulo 360.
pub(crate) fn strike_to_dip_direction(strike: f64) -> f64 {
    let d = (strike + 90.0) % 360.0;
    if d >= 360.0 {
        d - 360.0
    } else {
        d
    }
}

/// Build a station from one record.
pub(crate) fn build_station(
    map: &FieldMap,
    attrs: Vec<(String, AttrValue)>,
    pos: Option<(f64, f64, Option<f64>)>,
    source: SourceRef,
    index: usize,
) -> Result<Station, GisError> {
    let id = match map.id.map(|i| &attrs[i].1) {
        Some(v) if !v.is_empty() => v.to_string().trim().to_string(),
        _ => format!("station{index}"),
    };
    let ctx = RecordCtx {
        at: &source,
        station: Some(&id),
    };
    let name = |i: usize| attrs[i].0.as_str();
    let (x, y, mut z) = match pos {
        Some(p) => p,
        None => {
            let (xi, yi) = match (map.x, map.y) {
                (Some(xi), Some(yi)) => (xi, yi),
                _ => {
                    return Err(GisError::InvalidInput {
                        what: "station table".into(),
                        message: "no x/y columns resolved".into(),
                    })
                }
            };
            (
                ctx.number(name(xi), &attrs[xi].1)?,
                ctx.number(name(yi), &attrs[yi].1)?,
                None,
            )
        }
    };
    if let Some(zi) = map.z {
        z = if attrs[zi].1.is_empty() {
            None
        } else {
            Some(ctx.number(name(zi), &attrs[zi].1)?)
        };
    }
    let (dip_deg, dip_direction_deg, written_overturned) = match map.orient {
        OrientCols::Angles { dip, azimuth, kind } => {
            let dip_deg = ctx.dip(name(dip), &attrs[dip].1)?;
            let az = ctx.azimuth(name(azimuth), &attrs[azimuth].1)?;
            let dd = match kind {
                AzimuthKind::DipDirection => az,
                AzimuthKind::Strike => strike_to_dip_direction(az),
            };
            (dip_deg, dd, false)
        }
        OrientCols::Text { column, notation } => {
            let value = &attrs[column].1;
            let text = value.to_string();
            let o = parse_orientation(&text, notation).map_err(|source| {
                GisError::InvalidOrientation {
                    at: Box::new(ctx.at.clone()),
                    station: Some(id.clone()),
                    field: name(column).to_string(),
                    value: text.clone(),
                    notation,
                    source,
                }
            })?;
            (o.dip_deg(), o.dip_direction_deg(), o.is_overturned())
        }
    };
    let overturned = written_overturned
        || match map.overturned {
            Some(i) => ctx.flag(name(i), &attrs[i].1)?,
            None => false,
        };
    Ok(Station {
        id,
        x,
        y,
        z,
        dip_deg,
        dip_direction_deg,
        overturned,
        attrs,
        source,
    })
}

/// The fields the writers put first; the station's other attributes follow, without
/// these names (compared case-insensitively).
pub(crate) const WRITTEN_FIELDS: [&str; 4] = ["id", "dip", "dip_dir", "overturned"];

/// The attributes of a station that the writers add after the standard fields.
pub(crate) fn extra_attrs(s: &Station, also_skip: &[&str]) -> Vec<(String, AttrValue)> {
    s.attrs
        .iter()
        .filter(|(n, _)| {
            !WRITTEN_FIELDS
                .iter()
                .chain(also_skip)
                .any(|w| n.eq_ignore_ascii_case(w))
        })
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strike_to_dip_direction_right_hand_rule() {
        for (strike, dd) in [
            (0.0, 90.0),
            (90.0, 180.0),
            (270.0, 0.0),
            (300.0, 30.0),
            (359.5, 89.5),
        ] {
            assert_eq!(strike_to_dip_direction(strike), dd, "strike {strike}");
        }
    }

    #[test]
    fn fieldmap_detects_common_names_case_insensitively() {
        let names: Vec<String> = ["NAME", "Easting", "NORTHING", "DIP", "DipDir", "Ovt"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let m =
            FieldMap::resolve(Path::new("t.csv"), &names, &StationOptions::new(), true).unwrap();
        assert_eq!(
            (m.id, m.x, m.y, m.overturned),
            (Some(0), Some(1), Some(2), Some(5))
        );
        assert_eq!(
            m.orient,
            OrientCols::Angles {
                dip: 3,
                azimuth: 4,
                kind: AzimuthKind::DipDirection
            }
        );
    }

    #[test]
    fn fieldmap_strike_when_no_dip_direction() {
        let names: Vec<String> = ["x", "y", "dip", "strike"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let m =
            FieldMap::resolve(Path::new("t.csv"), &names, &StationOptions::new(), true).unwrap();
        assert_eq!(
            m.orient,
            OrientCols::Angles {
                dip: 2,
                azimuth: 3,
                kind: AzimuthKind::Strike
            }
        );
    }

    #[test]
    fn fieldmap_missing_configured_field_names_it() {
        let names: Vec<String> = ["x", "y", "dip", "azimuth"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let o = StationOptions::new().with_dip_field("Neigung");
        let e = FieldMap::resolve(Path::new("t.csv"), &names, &o, true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("Neigung") && e.contains("t.csv") && e.contains("azimuth"),
            "{e}"
        );
    }
}
