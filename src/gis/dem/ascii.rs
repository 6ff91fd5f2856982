//! ESRI ASCII grid (`.asc`) reader and writer.

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::{Dem, DemLimits, GeoTransform};
use crate::gis::error::{write_bytes_atomic, GisError};

fn dem_err(path: &Path, line: Option<u64>, message: String) -> GisError {
    GisError::Dem {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// Read an ESRI ASCII grid: header keys (case-insensitive) `ncols`, `nrows`,
/// `xllcorner`|`xllcenter`, `yllcorner`|`yllcenter`, `cellsize` or `dx` + `dy`, optional
/// `NODATA_value`; then `nrows * ncols` values separated by any whitespace (any
/// alignment, LF or CRLF), row 0 = north. Errors carry no path (the caller adds it).
pub(super) fn read<R: Read>(r: R, limits: &DemLimits) -> Result<Dem, GisError> {
    let bytes = super::read_limited(r, limits)?;
    let path = PathBuf::new();
    let path = path.as_path();
    let text = String::from_utf8_lossy(&bytes);
    let text = text.trim_start_matches('\u{feff}');
    let mut lines = text.lines().enumerate().peekable();
    let (mut ncols, mut nrows) = (None, None);
    // (value, is_centre)
    let mut xll: Option<(f64, bool)> = None;
    let mut yll: Option<(f64, bool)> = None;
    let (mut cell, mut dx, mut dy, mut nodata) = (None, None, None, None);
    while let Some(&(i, line)) = lines.peek() {
        let ln = i as u64 + 1;
        let mut tok = line.split_ascii_whitespace();
        let Some(key) = tok.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
            break;
        }
        lines.next();
        let key_l = key.to_ascii_lowercase();
        let val = tok
            .next()
            .ok_or_else(|| dem_err(path, Some(ln), format!("header key {key} has no value")))?;
        let num = || -> Result<f64, GisError> {
            val.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() || key_l == "nodata_value")
                .ok_or_else(|| {
                    dem_err(
                        path,
                        Some(ln),
                        format!("header {key}: {val:?} is not a number"),
                    )
                })
        };
        let count = || -> Result<usize, GisError> {
            val.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| {
                dem_err(
                    path,
                    Some(ln),
                    format!("header {key}: {val:?} is not a positive integer"),
                )
            })
        };
        match key_l.as_str() {
            "ncols" => ncols = Some(count()?),
            "nrows" => nrows = Some(count()?),
            "xllcorner" => xll = Some((num()?, false)),
            "xllcenter" | "xllcentre" => xll = Some((num()?, true)),
            "yllcorner" => yll = Some((num()?, false)),
            "yllcenter" | "yllcentre" => yll = Some((num()?, true)),
            "cellsize" => cell = Some(num()?),
            "dx" => dx = Some(num()?),
            "dy" => dy = Some(num()?),
            "nodata_value" | "nodata" => nodata = Some(num()?),
            _ => {
                return Err(dem_err(
                    path,
                    Some(ln),
                    format!("unknown header key {key:?}"),
                ))
            }
        }
    }
    let need = |what: &str| dem_err(path, None, format!("the header has no {what}"));
    let ncols = ncols.ok_or_else(|| need("ncols"))?;
    let nrows = nrows.ok_or_else(|| need("nrows"))?;
    let (xll, xc) = xll.ok_or_else(|| need("xllcorner or xllcenter"))?;
    let (yll, yc) = yll.ok_or_else(|| need("yllcorner or yllcenter"))?;
    let (dx, dyabs) = match (cell, dx, dy) {
        (Some(c), None, None) => (c, c),
        (None, Some(a), Some(b)) => (a, b),
        _ => return Err(need("cellsize (or both dx and dy, and not both forms)")),
    };
    if !(dx > 0.0 && dyabs > 0.0) {
        return Err(dem_err(
            path,
            None,
            format!("cell size must be > 0, got {dx} x {dyabs}"),
        ));
    }
    let n = limits.check(ncols, nrows)?;
    let x0 = if xc { xll - 0.5 * dx } else { xll };
    let y0 = if yc {
        yll + (nrows as f64 - 0.5) * dyabs
    } else {
        yll + nrows as f64 * dyabs
    };
    // Each value takes at least two bytes (digit and separator): no more room than that.
    let mut data = Vec::with_capacity(n.min(bytes.len() / 2 + 1));
    for (i, line) in lines {
        for t in line.split_ascii_whitespace() {
            if data.len() == n {
                return Err(dem_err(
                    path,
                    Some(i as u64 + 1),
                    format!("more values than ncols x nrows = {ncols} x {nrows} = {n}"),
                ));
            }
            let v: f64 = t
                .parse()
                .map_err(|_| dem_err(path, Some(i as u64 + 1), format!("{t:?} is not a number")))?;
            data.push(v);
        }
    }
    if data.len() != n {
        return Err(dem_err(
            path,
            None,
            format!(
                "{} values but ncols x nrows = {ncols} x {nrows} = {n}",
                data.len()
            ),
        ));
    }
    let t = GeoTransform {
        x0,
        y0,
        dx,
        dy: -dyabs,
    };
    Ok(super::from_file_parts(ncols, nrows, t, data.into())?.with_nodata(nodata))
}

pub(super) fn write(dem: &Dem, path: &Path) -> Result<(), GisError> {
    let t = &dem.transform;
    let has_nan = dem.data.iter().any(|v| v.is_nan());
    let nodata = match (dem.nodata, has_nan) {
        (Some(nd), _) if !nd.is_nan() => Some(nd),
        (_, true) => {
            return Err(GisError::InvalidInput {
                what: "DEM".into(),
                message: format!(
                    "{} has NaN cells but no (non-NaN) nodata value to write them as",
                    path.display()
                ),
            })
        }
        _ => None,
    };
    let mut s = String::with_capacity(dem.data.len() * 8 + 200);
    let _ = writeln!(s, "ncols        {}", dem.ncols);
    let _ = writeln!(s, "nrows        {}", dem.nrows);
    let _ = writeln!(s, "xllcorner    {}", t.x0);
    let _ = writeln!(s, "yllcorner    {}", t.y0 + dem.nrows as f64 * t.dy);
    if t.dx == -t.dy {
        let _ = writeln!(s, "cellsize     {}", t.dx);
    } else {
        let _ = writeln!(s, "dx           {}", t.dx);
        let _ = writeln!(s, "dy           {}", -t.dy);
    }
    if let Some(nd) = nodata {
        let _ = writeln!(s, "NODATA_value {nd}");
    }
    let cells: Vec<f64> = dem.data.iter().collect();
    for row in cells.chunks(dem.ncols) {
        for (j, &v) in row.iter().enumerate() {
            if j > 0 {
                s.push(' ');
            }
            let v = if v.is_nan() { nodata.unwrap_or(v) } else { v };
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    write_bytes_atomic(path, s.as_bytes())
}
