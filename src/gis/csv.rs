//! The one CSV table reader of the library (stations, points, curve nodes, `convert`
//! input all read through [`CsvTable`]) and stations to CSV files.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::attr::{find_attr, AttrValue};
use super::error::{write_bytes_atomic, GisError, IoContext, SourceRef};
use super::shp::reserved_names;
use super::station::{
    build_station, extra_attrs, FieldMap, RecordCtx, Station, StationOptions, StationReport,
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

/// The 1-based line on which the record that the CSV parser started at byte `byte` of
/// `text` begins, counting `\n`, `\r\n` and a lone `\r` each as one line end. Line ends,
/// blank lines and `#` comment lines before the record's first cell are skipped first
/// (the parser's own position points before them, and counts only `\n`, so it is one
/// line low on CRLF files).
fn line_of(text: &[u8], byte: usize) -> u64 {
    LineCounter::new().line_of(text, byte)
}

/// [`line_of`] for records met in file order: counts the line ends between one record
/// and the next only, so numbering every row of a file is linear in its size (a count
/// from the start for each row would be quadratic).
struct LineCounter {
    /// Bytes of the text counted so far (always at a record's first byte, never
    /// inside a `\r\n` pair).
    pos: usize,
    /// The 1-based line at `pos`.
    lines: u64,
}

impl LineCounter {
    fn new() -> Self {
        LineCounter { pos: 0, lines: 1 }
    }

    fn line_of(&mut self, text: &[u8], byte: usize) -> u64 {
        let mut i = byte.min(text.len());
        loop {
            while i < text.len() && matches!(text[i], b'\r' | b'\n') {
                i += 1;
            }
            if i < text.len() && text[i] == b'#' {
                while i < text.len() && !matches!(text[i], b'\r' | b'\n') {
                    i += 1;
                }
                continue;
            }
            break;
        }
        if i < self.pos {
            *self = LineCounter::new();
        }
        let part = &text[self.pos..i];
        for (k, &b) in part.iter().enumerate() {
            match b {
                b'\n' => self.lines += 1,
                b'\r' if part.get(k + 1) != Some(&b'\n') => self.lines += 1,
                _ => {}
            }
        }
        self.pos = i;
        self.lines
    }
}

/// Options of [`CsvTable::read`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct CsvOptions {
    /// The field delimiter; `None` sniffs `,`, `;` or tab from the header line.
    pub delimiter: Option<u8>,
}

impl CsvOptions {
    /// Default options (sniffed delimiter).
    pub fn new() -> Self {
        Self::default()
    }
    /// Use this delimiter instead of sniffing one.
    pub fn with_delimiter(mut self, d: u8) -> Self {
        self.delimiter = Some(d);
        self
    }
}

/// One data row of a [`CsvTable`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvRow {
    /// The 1-based line the row starts on, counted from the file's first line (the
    /// header is line 1 when nothing precedes it) whatever the line endings.
    pub line: u64,
    /// The cells, trimmed, one per header name.
    pub cells: Vec<String>,
}

/// A CSV file with a header row, read whole.
///
/// Rules (the same for every use): the delimiter is given or sniffed (`,`, `;` or tab,
/// the most frequent on the header line); lines starting with `#` are comments; blank
/// lines are skipped; cells are trimmed; quoted cells may hold delimiters and line ends;
/// a UTF-8 byte-order mark is skipped; every row must have as many cells as the header.
/// Line numbers count from the file's first line with `\n`, `\r\n` or `\r` endings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvTable {
    /// The file (empty when read from a stream; messages then say `(file unknown)`).
    pub path: PathBuf,
    /// The header names, trimmed, in file order.
    pub names: Vec<String>,
    /// The data rows in file order.
    pub rows: Vec<CsvRow>,
}

impl CsvTable {
    /// Read a table from a stream. Errors name `(file unknown)`; see [`CsvTable::read_path`].
    pub fn read<R: Read>(mut r: R, opts: &CsvOptions) -> Result<CsvTable, GisError> {
        let mut bytes = Vec::new();
        r.read_to_end(&mut bytes)?;
        Self::parse(PathBuf::new(), &bytes, opts)
    }

    /// Read the table of the file at `path`; every error names the file.
    pub fn read_path(path: &Path, opts: &CsvOptions) -> Result<CsvTable, GisError> {
        let mut bytes = Vec::new();
        File::open(path)
            .at(path)?
            .read_to_end(&mut bytes)
            .at(path)?;
        Self::parse(path.to_path_buf(), &bytes, opts).at(path)
    }

    fn parse(path: PathBuf, bytes: &[u8], opts: &CsvOptions) -> Result<CsvTable, GisError> {
        let text = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
        // A lone CR (classic Mac OS) ends a line: make it LF, byte for byte, so the
        // parser's comment and record rules see the same lines (offsets unchanged).
        let text: Vec<u8> = text
            .iter()
            .enumerate()
            .map(|(i, &b)| {
                if b == b'\r' && text.get(i + 1) != Some(&b'\n') {
                    b'\n'
                } else {
                    b
                }
            })
            .collect();
        let text = text.as_slice();
        let err = |line: Option<u64>, source: ::csv::Error| GisError::Csv {
            path: path.clone(),
            line,
            source,
        };
        let delimiter = match opts.delimiter {
            Some(d) => d,
            None => {
                let first = BufReader::new(text)
                    .lines()
                    .map_while(Result::ok)
                    .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
                    .unwrap_or_default();
                sniff_delimiter(&first)
            }
        };
        let mut rdr = ::csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .has_headers(true)
            .trim(::csv::Trim::All)
            .comment(Some(b'#'))
            .flexible(false)
            .from_reader(text);
        let at_err = |e: ::csv::Error| {
            let line = e.position().map(|p| line_of(text, p.byte() as usize));
            err(line, e)
        };
        // Byte records, decoded here: a cell that is not UTF-8 (a Latin-1 'é' from an
        // old spreadsheet export) is refused naming its line and column, not read
        // lossily (a changed id would silently tie nothing).
        let header = rdr.byte_headers().map_err(at_err)?.clone();
        let header_line = header
            .position()
            .map(|p| line_of(text, p.byte() as usize))
            .unwrap_or(1);
        let decode = |line: u64, k: usize, cell: &[u8], names: &[String]| {
            std::str::from_utf8(cell)
                .map(str::to_string)
                .map_err(|_| GisError::NotUtf8 {
                    path: path.clone(),
                    line,
                    column: names
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("{}", k + 1)),
                    shown: String::from_utf8_lossy(cell).into_owned(),
                })
        };
        let mut names: Vec<String> = Vec::with_capacity(header.len());
        for (k, cell) in header.iter().enumerate() {
            let n = decode(header_line, k, cell, &names)?;
            names.push(n);
        }
        if names.iter().all(|n| n.is_empty()) {
            return Err(GisError::Damaged {
                path: path.clone(),
                feature: None,
                message: "the file is empty; a CSV file needs a header row naming its columns \
                          (e.g. id,x,y,dip,dip_direction)"
                    .into(),
            });
        }
        let mut rows = Vec::new();
        let mut counter = LineCounter::new();
        for rec in rdr.byte_records() {
            let rec = rec.map_err(at_err)?;
            let line = rec
                .position()
                .map(|p| counter.line_of(text, p.byte() as usize))
                .unwrap_or(0);
            let cells = rec
                .iter()
                .enumerate()
                .map(|(k, c)| decode(line, k, c, &names))
                .collect::<Result<Vec<_>, _>>()?;
            rows.push(CsvRow { line, cells });
        }
        Ok(CsvTable { path, names, rows })
    }

    /// The column named `name` (case-insensitively), if any.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names
            .iter()
            .position(|n| n.trim().eq_ignore_ascii_case(name))
    }

    /// The column for `role`: the `given` name (an error naming it and the columns
    /// present if absent), else the first of `tried` present, else `None`.
    pub fn find_column(
        &self,
        given: Option<&str>,
        tried: &[&str],
        role: &'static str,
    ) -> Result<Option<usize>, GisError> {
        match given {
            Some(g) => self
                .column(g)
                .map(Some)
                .ok_or_else(|| GisError::MissingField {
                    path: self.path.clone(),
                    field: g.to_string(),
                    role,
                    available: self.names.clone(),
                }),
            None => Ok(tried.iter().find_map(|t| self.column(t))),
        }
    }

    /// [`CsvTable::find_column`], with no column found an error listing the names tried.
    pub fn require_column(
        &self,
        given: Option<&str>,
        tried: &'static [&'static str],
        role: &'static str,
    ) -> Result<usize, GisError> {
        self.find_column(given, tried, role)?
            .ok_or_else(|| GisError::NoField {
                path: self.path.clone(),
                role,
                tried: tried.to_vec(),
                available: self.names.clone(),
            })
    }

    /// Where row `row` is: the file and its line.
    pub fn at(&self, row: usize) -> SourceRef {
        SourceRef::line(&self.path, self.rows.get(row).map_or(0, |r| r.line))
    }

    /// The cell at `(row, col)`: [`AttrValue::Null`] when empty, else its text.
    pub fn cell(&self, row: usize, col: usize) -> AttrValue {
        match self.rows.get(row).and_then(|r| r.cells.get(col)) {
            Some(s) if !s.is_empty() => AttrValue::Text(s.clone()),
            _ => AttrValue::Null,
        }
    }

    /// The cell at `(row, col)` as a finite number, or an error naming the file, line,
    /// column, value and what was expected.
    pub fn number(&self, row: usize, col: usize) -> Result<f64, GisError> {
        let at = self.at(row);
        let ctx = RecordCtx {
            at: &at,
            station: None,
        };
        let name = self.names.get(col).map_or("", String::as_str);
        ctx.number(name, &self.cell(row, col))
    }

    /// Row `row` as named attributes (empty cells as [`AttrValue::Null`]).
    pub fn attrs(&self, row: usize) -> Vec<(String, AttrValue)> {
        (0..self.names.len())
            .map(|c| (self.names[c].clone(), self.cell(row, c)))
            .collect()
    }
}

/// Read stations from a CSV file with a header row (the [`CsvTable`] rules).
///
/// Columns are found by the names in `opts` or detected case-insensitively (see
/// [`StationOptions`]); x and y are required. Every cell is kept as text in
/// [`Station::attrs`] (empty cells as [`AttrValue::Null`]); numbers are parsed from the
/// text, and `NaN`, `inf`, empty or non-numeric coordinates and angles are errors naming
/// the file, line, field and value.
pub fn read_stations_csv(path: &Path, opts: &StationOptions) -> Result<Vec<Station>, GisError> {
    read_stations_csv_report(path, opts).map(|(s, _)| s)
}

/// [`read_stations_csv`] with its [`StationReport`] (azimuths wrapped, rows skipped
/// under [`super::InvalidStations::Skip`], record numbers).
pub(crate) fn read_stations_csv_report(
    path: &Path,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    stations_from_table(&CsvTable::read_path(path, &CsvOptions::default())?, opts).at(path)
}

/// [`read_stations_csv`] from a stream: errors and [`Station::source`] name
/// `(file unknown)`.
pub fn read_stations_csv_from<R: Read>(
    r: R,
    opts: &StationOptions,
) -> Result<Vec<Station>, GisError> {
    stations_from_table(&CsvTable::read(r, &CsvOptions::default())?, opts).map(|(s, _)| s)
}

/// Stations from the rows of a table, with the report of what was wrapped and skipped.
fn stations_from_table(
    table: &CsvTable,
    opts: &StationOptions,
) -> Result<(Vec<Station>, StationReport), GisError> {
    let map = FieldMap::resolve(&table.path, &table.names, opts, true)?;
    let mut out = Vec::new();
    let mut report = StationReport::default();
    for index in 0..table.rows.len() {
        out.extend(build_station(
            &map,
            table.attrs(index),
            None,
            table.at(index),
            index,
            &mut report,
        )?);
    }
    Ok((out, report))
}

/// Read 3D points (a depth line, constraint points) from a CSV file with a header row:
/// x, y and z columns found case-insensitively among the usual names (`x`, `easting`,
/// ...; see [`StationOptions::X_NAMES`]), the [`CsvTable`] rules. A missing column, or a
/// cell that is not a finite number, is an error naming the file, line, column and value.
pub fn read_points_csv(path: &Path) -> Result<Vec<DVec3>, GisError> {
    points_from_table(&CsvTable::read_path(path, &CsvOptions::default())?).at(path)
}

/// [`read_points_csv`] from a stream; errors name `(file unknown)`.
pub fn read_points_csv_from<R: Read>(r: R) -> Result<Vec<DVec3>, GisError> {
    points_from_table(&CsvTable::read(r, &CsvOptions::default())?)
}

fn points_from_table(t: &CsvTable) -> Result<Vec<DVec3>, GisError> {
    let cols = [
        t.require_column(None, StationOptions::X_NAMES, "x")?,
        t.require_column(None, StationOptions::Y_NAMES, "y")?,
        t.require_column(None, StationOptions::Z_NAMES, "z")?,
    ];
    (0..t.rows.len())
        .map(|r| {
            Ok(DVec3::new(
                t.number(r, cols[0])?,
                t.number(r, cols[1])?,
                t.number(r, cols[2])?,
            ))
        })
        .collect()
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
    fn line_numbers_count_every_line_ending() {
        for (eol, name) in [("\n", "LF"), ("\r\n", "CRLF"), ("\r", "CR")] {
            let text = ["# comment", "x,y,z", "", "1,2,3", "# c", "4,5,6"].join(eol);
            let t = CsvTable::read(text.as_bytes(), &CsvOptions::default()).unwrap();
            let lines: Vec<u64> = t.rows.iter().map(|r| r.line).collect();
            assert_eq!(lines, [4, 6], "{name}: {text:?}");
        }
    }

    #[test]
    fn sniff_delimiter_picks_most_frequent() {
        assert_eq!(sniff_delimiter("x,y,dip"), b',');
        assert_eq!(sniff_delimiter("x;y;dip"), b';');
        assert_eq!(sniff_delimiter("x\ty\tdip"), b'\t');
        assert_eq!(sniff_delimiter("name"), b',');
    }
}
