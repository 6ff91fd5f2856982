//! Strike/dip stations: the in-memory record, the field-name options and detection, and
//! validation shared by the Shapefile and CSV readers.

use std::path::Path;

use super::attr::AttrValue;
use super::error::{GisError, SourceRef};
use crate::orient::{parse_orientation_angles, Notation};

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
    /// The layer of a multi-layer source (GeoPackage, File Geodatabase, ...) read by
    /// [`super::read_stations_from`]; `None`: the only layer.
    pub layer: Option<String>,
    /// What to do with a row whose values are unusable (default: error).
    pub invalid: InvalidStations,
}

/// What to do with a station row whose values are unusable: a dip or azimuth that is
/// not a number or out of range, an unreadable orientation text or overturned flag, a
/// CSV coordinate that is not a number (`--invalid`, `[stations] invalid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum InvalidStations {
    /// Fail with an error naming the file, feature or line, field and value (the default).
    #[default]
    Error,
    /// Leave the row out and list it in `StationReport::skipped`.
    Skip,
}

/// A station row left out under [`InvalidStations::Skip`].
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedStation {
    /// The file and feature or line.
    pub at: SourceRef,
    /// The station id, when the row has one.
    pub station: Option<String>,
    /// Why (the error it would have been under [`InvalidStations::Error`]).
    pub reason: String,
}

/// What reading a station file did besides giving the stations, reported once per file.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct StationReport {
    /// The 0-based record number in the file of each station returned (the Shapefile
    /// feature, or the CSV data row counting from 0), in the order returned.
    pub records: Vec<usize>,
    /// How many azimuths (dip direction or strike) outside [0, 360) were wrapped into it.
    pub wrapped: usize,
    /// The rows left out under [`InvalidStations::Skip`], in file order.
    pub skipped: Vec<SkippedStation>,
}

impl StationReport {
    /// One-line summaries for the user: the wrapped azimuths and the skipped rows (with
    /// their ids or locations); empty when there is nothing to say.
    pub fn messages(&self, path: &Path) -> Vec<String> {
        let mut out = Vec::new();
        if self.wrapped > 0 {
            out.push(format!(
                "{}: {} azimuth(s) outside [0, 360) wrapped into it (e.g. 385 -> 25, -10 -> 350)",
                path.display(),
                self.wrapped
            ));
        }
        if !self.skipped.is_empty() {
            let which: Vec<String> = self
                .skipped
                .iter()
                .map(|s| match &s.station {
                    Some(id) => format!("{id} ({})", s.at.location),
                    None => s.at.location.to_string(),
                })
                .collect();
            out.push(format!(
                "{}: {} station row(s) with unusable values skipped: {}",
                path.display(),
                self.skipped.len(),
                which.join(", ")
            ));
        }
        out
    }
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

    /// Set what happens to rows with unusable values.
    pub fn with_invalid(mut self, invalid: InvalidStations) -> Self {
        self.invalid = invalid;
        self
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
        with_layer => layer,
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
    pub invalid: InvalidStations,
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
            invalid: opts.invalid,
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

    /// An azimuth in [0, 360): values in [-360, 720) are wrapped into it (`wrapped` set),
    /// others refused.
    fn azimuth(&self, field: &str, value: &AttrValue, wrapped: &mut bool) -> Result<f64, GisError> {
        let v = self.number(field, value)?;
        if !(-360.0..720.0).contains(&v) {
            return Err(self.invalid(
                field,
                value,
                "is out of range: an azimuth must be within [0, 360) degrees (values in \
                 [-360, 720) are wrapped into it)",
            ));
        }
        let w = wrap_azimuth(v);
        *wrapped = w != v;
        Ok(w)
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

/// An azimuth in [-360, 720) wrapped into [0, 360) (360 -> 0, 385 -> 25, -10 -> 350).
pub(crate) fn wrap_azimuth(v: f64) -> f64 {
    let w = if v < 0.0 {
        v + 360.0
    } else if v >= 360.0 {
        v - 360.0
    } else {
        v
    };
    // -1e-20 + 360 rounds to 360.
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

/// Dip direction from a right-hand-rule strike: strike + 90 modulo 360.
pub(crate) fn strike_to_dip_direction(strike: f64) -> f64 {
    let d = (strike + 90.0) % 360.0;
    if d >= 360.0 {
        d - 360.0
    } else {
        d
    }
}

/// Build a station from one record (`index`: its 0-based record number) into `report`:
/// `Some` station, `None` for a row skipped under [`InvalidStations::Skip`] (listed in
/// the report), or the error.
pub(crate) fn build_station(
    map: &FieldMap,
    attrs: Vec<(String, AttrValue)>,
    pos: Option<(f64, f64, Option<f64>)>,
    source: SourceRef,
    index: usize,
    report: &mut StationReport,
) -> Result<Option<Station>, GisError> {
    let mut wrapped = 0;
    match build_one(map, attrs, pos, source.clone(), index, &mut wrapped) {
        Ok(s) => {
            report.wrapped += wrapped;
            report.records.push(index);
            Ok(Some(s))
        }
        Err(e) if map.invalid == InvalidStations::Skip && skippable(&e) => {
            let station = match &e {
                GisError::InvalidValue { station, .. }
                | GisError::InvalidOrientation { station, .. } => station.clone(),
                _ => None,
            };
            report.skipped.push(SkippedStation {
                at: source,
                station,
                reason: e.to_string(),
            });
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// Whether an error is about a row's values (skippable) rather than the file.
fn skippable(e: &GisError) -> bool {
    matches!(
        e,
        GisError::InvalidValue { .. } | GisError::InvalidOrientation { .. }
    )
}

fn build_one(
    map: &FieldMap,
    attrs: Vec<(String, AttrValue)>,
    pos: Option<(f64, f64, Option<f64>)>,
    source: SourceRef,
    index: usize,
    wrapped: &mut usize,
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
            let mut w = false;
            let az = ctx.azimuth(name(azimuth), &attrs[azimuth].1, &mut w)?;
            *wrapped += usize::from(w);
            let dd = match kind {
                AzimuthKind::DipDirection => az,
                AzimuthKind::Strike => strike_to_dip_direction(az),
            };
            (dip_deg, dd, false)
        }
        OrientCols::Text { column, notation } => {
            let value = &attrs[column].1;
            let text = value.to_string();
            let o = parse_orientation_angles(&text, notation).map_err(|source| {
                GisError::InvalidOrientation {
                    at: Box::new(ctx.at.clone()),
                    station: Some(id.clone()),
                    field: name(column).to_string(),
                    value: text.clone(),
                    notation,
                    source,
                }
            })?;
            (o.dip_deg, o.dip_direction_deg, o.overturned)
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

/// Read stations from a Point Shapefile (`.shp`) or a CSV file (any other extension),
/// with the report of the azimuths wrapped into [0, 360), the rows skipped under
/// [`InvalidStations::Skip`] and each station's record number.
pub fn read_stations(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let shp = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("shp"));
    if shp {
        super::shp::read_stations_shp_report(path, opts)
    } else {
        super::csv::read_stations_csv_report(path, opts)
    }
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
