//! Stations from and to CSV files.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use glam::DVec3;

use super::attr::{find_attr, AttrValue};
use super::error::{write_bytes_atomic, GisError, IoContext, SourceRef};
use super::shp::reserved_names;
use super::station::{
    build_station, extra_attrs, FieldMap, Station, StationOptions, StationReport,
};

/// The delimiter of a CSV file: the most frequent of `,`, `;` and tab on the first line
/// that is not empty or a `#` comment (`,` when none appears).
fn sniff_delimiter(first: &str) -> u8 {
    let count = |c: char| first.matches(c).count();
    let (c, s, t) = (count(','), count(';'), count('\t'));
    if s > c && s >= t {
        b';'
    } else if t > c && t > s {
        b'\t'
    } else {
        b','
    }
}

/// The whole text of a file.
fn read_text(path: &Path) -> Result<String, GisError> {
    let mut text = String::new();
    File::open(path)
        .at(path)?
        .read_to_string(&mut text)
        .at(path)?;
    Ok(text)
}

/// A CSV error at `line` of `path`.
fn csv_error(path: &Path, line: Option<u64>) -> impl Fn(::csv::Error) -> GisError + '_ {
    move |source| GisError::Csv {
        path: path.to_path_buf(),
        line,
        source,
    }
}

/// A CSV table over `text` (the file `path`): its header names and a reader of its
/// records. The delimiter is sniffed from the first line that is not empty or a `#`
/// comment, `#` lines are comments, cells are trimmed, a byte-order mark is skipped.
fn open_table<'t>(
    path: &Path,
    text: &'t str,
) -> Result<(Vec<String>, ::csv::Reader<&'t [u8]>), GisError> {
    let first = BufReader::new(text.as_bytes())
        .lines()
        .map_while(Result::ok)
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .unwrap_or_default();
    let mut rdr = ::csv::ReaderBuilder::new()
        .delimiter(sniff_delimiter(&first))
        .has_headers(true)
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(false)
        .from_reader(text.trim_start_matches('\u{feff}').as_bytes());
    let names = rdr
        .headers()
        .map_err(csv_error(path, Some(1)))?
        .iter()
        .map(str::to_string)
        .collect();
    Ok((names, rdr))
}

/// Read stations from a CSV file with a header row.
///
/// Columns are found by the names in `opts` or detected case-insensitively (see
/// [`StationOptions`]); x and y are required. The delimiter is `,`, `;` or tab (sniffed
/// from the header), lines starting with `#` are comments, cells are trimmed. Every cell
/// is kept as text in [`Station::attrs`] (empty cells as [`AttrValue::Null`]); numbers
/// are parsed from the text, and `NaN`, `inf`, empty or non-numeric coordinates and
/// angles are errors naming the file, line, field and value (or, under
/// [`super::InvalidStations::Skip`], rows left out; [`super::read_stations`] gives the
/// report of what was skipped and wrapped).
pub fn read_stations_csv(path: &Path, opts: &StationOptions) -> Result<Vec<Station>, GisError> {
    read_stations_csv_report(path, opts).map(|(s, _)| s)
}

/// [`read_stations_csv`] with its [`StationReport`].
pub(crate) fn read_stations_csv_report(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let text = read_text(path)?;
    let csv_err = |line: Option<u64>| csv_error(path, line);
    let (names, mut rdr) = open_table(path, &text)?;
    let map = FieldMap::resolve(path, &names, opts, true)?;
    let mut out = Vec::new();
    let mut report = StationReport::default();
    for (index, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line());
            csv_err(line)(e)
        })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(index as u64 + 2);
        let attrs: Vec<(String, AttrValue)> = names
            .iter()
            .zip(rec.iter())
            .map(|(n, v)| {
                (
                    n.clone(),
                    if v.is_empty() {
                        AttrValue::Null
                    } else {
                        AttrValue::Text(v.to_string())
                    },
                )
            })
            .collect();
        out.extend(build_station(
            &map,
            attrs,
            None,
            SourceRef::line(path, line),
            index,
            &mut report,
        )?);
    }
    Ok((out, report))
}

/// Read 3D points (a depth line, constraint points) from a CSV file with a header row:
/// x, y and z columns found case-insensitively among the usual names (`x`, `easting`,
/// ...; see [`StationOptions::X_NAMES`]), the delimiter and comments as for
/// [`read_stations_csv`]. A missing column, or a cell that is not a finite number, is an
/// error naming the file, line, column and value.
pub fn read_points_csv(path: &Path) -> Result<Vec<DVec3>, GisError> {
    let text = read_text(path)?;
    let csv_err = |line: Option<u64>| csv_error(path, line);
    let (names, mut rdr) = open_table(path, &text)?;
    let column = |tried: &'static [&'static str], role: &'static str| {
        names
            .iter()
            .position(|n| tried.iter().any(|t| n.eq_ignore_ascii_case(t)))
            .ok_or_else(|| GisError::NoField {
                path: path.to_path_buf(),
                role,
                tried: tried.to_vec(),
                available: names.clone(),
            })
    };
    let cols = [
        column(StationOptions::X_NAMES, "x")?,
        column(StationOptions::Y_NAMES, "y")?,
        column(StationOptions::Z_NAMES, "z")?,
    ];
    let mut out = Vec::new();
    for (index, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line());
            csv_err(line)(e)
        })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(index as u64 + 2);
        let at = SourceRef::line(path, line);
        let ctx = super::station::RecordCtx {
            at: &at,
            station: None,
        };
        let mut v = [0.0; 3];
        for (k, &c) in cols.iter().enumerate() {
            let cell = rec.get(c).unwrap_or("");
            let value = if cell.is_empty() {
                AttrValue::Null
            } else {
                AttrValue::Text(cell.to_string())
            };
            v[k] = ctx.number(&names[c], &value)?;
        }
        out.push(DVec3::from_array(v));
    }
    Ok(out)
}

/// Write stations as CSV: `id,x,y[,z],dip,dip_direction,overturned` then the union of the
/// stations' other attributes (leaving out detected orientation, id and coordinate
/// names). Numbers are written in shortest round-trip form, `overturned` as 1/0; a `.prj`
/// is written beside the file when `prj` is given. Written atomically.
pub fn write_stations_csv(
    path: &Path,
    stations: &[Station],
    prj: Option<&str>,
) -> Result<(), GisError> {
    let skip = reserved_names();
    let with_z = stations.iter().any(|s| s.z.is_some());
    let mut extra_names: Vec<String> = Vec::new();
    let extras: Vec<Vec<(String, AttrValue)>> =
        stations.iter().map(|s| extra_attrs(s, &skip)).collect();
    for e in &extras {
        for (n, _) in e {
            if !extra_names.iter().any(|m| m.eq_ignore_ascii_case(n)) {
                extra_names.push(n.clone());
            }
        }
    }
    for (i, s) in stations.iter().enumerate() {
        let vals = [s.x, s.y, s.dip_deg, s.dip_direction_deg];
        if vals.iter().chain(s.z.iter()).any(|v| !v.is_finite()) {
            return Err(GisError::InvalidInput {
                what: "station".into(),
                message: format!(
                    "station {i} (\"{}\") has a non-finite coordinate or angle",
                    s.id
                ),
            });
        }
    }
    let mut header: Vec<String> = ["id", "x", "y"].iter().map(|s| s.to_string()).collect();
    if with_z {
        header.push("z".into());
    }
    header.extend(
        ["dip", "dip_direction", "overturned"]
            .iter()
            .map(|s| s.to_string()),
    );
    header.extend(extra_names.iter().cloned());
    let mut w = ::csv::WriterBuilder::new().from_writer(Vec::new());
    let err = |source: ::csv::Error| GisError::Csv {
        path: path.to_path_buf(),
        line: None,
        source,
    };
    w.write_record(&header).map_err(err)?;
    for (s, e) in stations.iter().zip(&extras) {
        let mut r = vec![s.id.clone(), s.x.to_string(), s.y.to_string()];
        if with_z {
            r.push(s.z.map(|z| z.to_string()).unwrap_or_default());
        }
        r.push(s.dip_deg.to_string());
        r.push(s.dip_direction_deg.to_string());
        r.push(if s.overturned { "1" } else { "0" }.to_string());
        for n in &extra_names {
            r.push(find_attr(e, n).map(|v| v.to_string()).unwrap_or_default());
        }
        w.write_record(&r).map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| GisError::Io {
        path: path.to_path_buf(),
        source: e.into_error(),
    })?;
    write_bytes_atomic(path, &bytes)?;
    if let Some(p) = prj {
        write_bytes_atomic(&path.with_extension("prj"), p.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sniff_delimiter_picks_most_frequent() {
        assert_eq!(sniff_delimiter("x,y,dip"), b',');
        assert_eq!(sniff_delimiter("x;y;dip"), b';');
        assert_eq!(sniff_delimiter("x\ty\tdip"), b'\t');
        assert_eq!(sniff_delimiter("name"), b',');
    }
}
