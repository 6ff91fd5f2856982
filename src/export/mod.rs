//! Other 3D formats for GOCAD objects: Wavefront OBJ, legacy VTK PolyData and VTK XML
//! PolyData (ParaView), PLY, DXF R12, binary glTF 2.0 and CSV vertex tables. Coordinates keep full precision (shortest round-trip
//! decimal, as in the GOCAD writer) and stay x = east, y = north, z = up.
//!
//! ```
//! use georibbon::export::{self, Format};
//! use georibbon::gocad::{Object, TSurf};
//! use glam::DVec3;
//!
//! let ts = TSurf::from_triangles("t", vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
//! let mut obj = Vec::new();
//! export::write(&mut obj, &[Object::TSurf(ts)], Format::Obj)?;
//! assert!(String::from_utf8(obj).unwrap().contains("f 1 2 3\n"));
//! # Ok::<_, georibbon::Error>(())
//! ```

use std::io::Write;
use std::path::Path;

mod dxf;
mod gltf;
mod ply;
mod vtp;

pub use dxf::write_dxf;
pub use gltf::{property_range, usable, viridis, write_glb, GlbOptions};
pub use ply::write_ply;
pub use vtp::write_vtp;

use crate::gocad::{format_f64, Object};

/// Errors of writing other 3D formats.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// An I/O error.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A CSV writing error.
    #[error("writing CSV: {0}")]
    Csv(#[from] csv::Error),
    /// The objects cannot be expressed in the format.
    #[error("object '{object}': {message}")]
    Invalid {
        /// The object's name.
        object: String,
        /// What is wrong.
        message: String,
    },
    /// The output format could not be told from the file name.
    #[error("{path}: unknown output format (use .obj, .vtk, .vtp, .ply, .dxf, .glb or .csv)")]
    UnknownFormat {
        /// The path given.
        path: String,
    },
    /// An output's extension names no format this output is written in.
    #[error(
        "{}: {} names no format this output is written in; name it with one of: {supported}",
        path.display(),
        if extension.is_empty() { "no extension".to_string() } else { format!("the extension .{extension}") }
    )]
    UnsupportedExtension {
        /// The output path.
        path: std::path::PathBuf,
        /// Its extension (empty when it has none).
        extension: String,
        /// The extensions this output may have (`.ts, .gp, .gocad, .obj, ...`).
        supported: String,
    },
    /// A GOCAD extension naming another kind of object than the output holds.
    #[error(
        "{}: .{extension} is the GOCAD extension of a {named}, but this output holds {holds}: \
         name it .{expected} (or .gp / .gocad, which hold any kind)",
        path.display()
    )]
    GocadKindMismatch {
        /// The output path.
        path: std::path::PathBuf,
        /// Its extension (`pl`).
        extension: String,
        /// The object kind that extension names (`PLine`).
        named: &'static str,
        /// What the output holds (`TSurf objects`).
        holds: String,
        /// The extension to use (`ts`; `gp` for a mix of kinds).
        expected: &'static str,
    },
}

impl ExportError {
    /// An [`ExportError::UnsupportedExtension`] with `extensions` (`.shp`) added to the
    /// supported ones, for a caller that writes those itself; other errors unchanged.
    pub fn also_supported(self, extensions: &str) -> Self {
        match self {
            ExportError::UnsupportedExtension {
                path,
                extension,
                supported,
            } => ExportError::UnsupportedExtension {
                path,
                extension,
                supported: format!("{supported}, {extensions}"),
            },
            other => other,
        }
    }
}

/// The GOCAD extensions of one object kind: `.vs` VSet, `.pl` PLine, `.ts` TSurf.
pub const GOCAD_KIND_EXTENSIONS: [(&str, &str); 3] =
    [("vs", "VSet"), ("pl", "PLine"), ("ts", "TSurf")];

/// The GOCAD extensions that hold objects of any kind.
pub const GOCAD_ANY_EXTENSIONS: [&str; 2] = ["gp", "gocad"];

/// Check the name of an output that holds objects of `kinds` (GOCAD type words, `VSet`,
/// `PLine`, `TSurf`, as [`Object::kind`] gives them; empty when not yet known), written
/// in one of the `allowed` formats: returns the format its extension names. A GOCAD
/// extension must match the kind (`.vs`, `.pl`, `.ts`; `.gp` and `.gocad` hold any);
/// an extension naming no allowed format is refused with the list of those that are.
/// Every command that writes GOCAD objects checks its outputs with this.
pub fn check_output_name(
    path: &Path,
    kinds: &[&str],
    allowed: &[Format],
) -> Result<Format, ExportError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default()
        .to_ascii_lowercase();
    let format = Format::from_path(path).filter(|f| allowed.contains(f));
    let Some(format) = format else {
        let mut supported: Vec<String> = Vec::new();
        for f in allowed {
            if *f == Format::Gocad {
                let mut own: Vec<&str> = GOCAD_KIND_EXTENSIONS
                    .iter()
                    .filter(|(_, k)| kinds.is_empty() || kinds.contains(k))
                    .map(|(e, _)| *e)
                    .collect();
                if own.len() > 1 && !kinds.is_empty() {
                    own.clear();
                }
                own.extend(GOCAD_ANY_EXTENSIONS);
                supported.extend(own.iter().map(|e| format!(".{e}")));
            } else {
                supported.push(format!(".{}", f.extension(&[])));
            }
        }
        return Err(ExportError::UnsupportedExtension {
            path: path.to_path_buf(),
            extension: ext,
            supported: supported.join(", "),
        });
    };
    if format == Format::Gocad {
        if let Some((_, named)) = GOCAD_KIND_EXTENSIONS.iter().find(|(e, _)| *e == ext) {
            let mut distinct: Vec<&str> = Vec::new();
            for k in kinds {
                if !distinct.contains(k) {
                    distinct.push(k);
                }
            }
            if distinct.iter().any(|k| k != named) {
                let expected = match distinct.as_slice() {
                    [one] => GOCAD_KIND_EXTENSIONS
                        .iter()
                        .find(|(_, k)| k == one)
                        .map_or("gp", |(e, _)| *e),
                    _ => "gp",
                };
                return Err(ExportError::GocadKindMismatch {
                    path: path.to_path_buf(),
                    extension: ext,
                    named,
                    holds: format!("{} objects", distinct.join(" and ")),
                    expected,
                });
            }
        }
    }
    Ok(format)
}

/// [`check_output_name`] for some objects.
pub fn check_output(
    path: &Path,
    objects: &[Object],
    allowed: &[Format],
) -> Result<Format, ExportError> {
    let kinds: Vec<&str> = objects.iter().map(Object::kind).collect();
    check_output_name(path, &kinds, allowed)
}

/// An output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Format {
    /// GOCAD ASCII (`.ts`, `.pl`, `.vs`, `.gp`, `.gocad`), through [`crate::gocad::write`].
    Gocad,
    /// Wavefront OBJ: `v`, `f` (triangles), `l` (segments), `p` (points); one `o` per
    /// object; properties are not representable and are dropped.
    Obj,
    /// Legacy VTK (`# vtk DataFile Version 3.0`, ASCII, `DATASET POLYDATA`, double
    /// points): `VERTICES`, `LINES`, `POLYGONS`; point data for the properties shared by
    /// all objects (`SCALARS` for element size 1, `VECTORS` for 3, `FIELD` otherwise)
    /// and cell data `object_index`.
    Vtk,
    /// CSV, one row per vertex: `object,kind,part,vertex,x,y,z` then one column per
    /// property component (`name` or `name_0`, `name_1`, ...); empty where an object
    /// lacks the property.
    Csv,
    /// VTK XML PolyData (`.vtp`, ParaView's own), ASCII: Float64 points, `Verts`,
    /// `Lines`, `Polys`; every property as Float64 point data (NaN where an object
    /// lacks it); cell data `object_index`. See `formats/exports.md`.
    Vtp,
    /// PLY, binary little-endian: vertex `x y z` (double) and every property (double,
    /// `name_0`, `name_1`, ... for element size > 1, names made PLY-safe), `face`
    /// (triangles), `edge` (PLine segments). See `formats/exports.md`.
    Ply,
    /// DXF, ASCII R12 (AC1009): `3DFACE` per triangle, 3D `POLYLINE` per PLine chain,
    /// `POINT` per VSet point, one layer per object. See `formats/exports.md`.
    Dxf,
    /// glTF 2.0 binary (`.glb`): a mesh per object (triangles, lines or points),
    /// float32 positions relative to a local origin kept in the root node's
    /// translation and `extras`, y-up. See [`write_glb`] and `formats/exports.md`.
    Glb,
}

impl Format {
    /// Every format, GOCAD first.
    pub const ALL: [Format; 8] = [
        Format::Gocad,
        Format::Obj,
        Format::Vtk,
        Format::Vtp,
        Format::Ply,
        Format::Dxf,
        Format::Glb,
        Format::Csv,
    ];

    /// The file extension this format is written with (`ts`, `pl` or `vs` for GOCAD,
    /// by the kind of the first object; `gp` for a mix of kinds).
    pub fn extension(self, objects: &[Object]) -> &'static str {
        match self {
            Format::Gocad => {
                let kind = |o: &Object| match o {
                    Object::VSet(_) => "vs",
                    Object::PLine(_) => "pl",
                    Object::TSurf(_) => "ts",
                };
                match objects.first().map(kind) {
                    Some(k) if objects.iter().all(|o| kind(o) == k) => k,
                    Some(_) => "gp",
                    None => "gocad",
                }
            }
            Format::Obj => "obj",
            Format::Vtk => "vtk",
            Format::Csv => "csv",
            Format::Vtp => "vtp",
            Format::Ply => "ply",
            Format::Dxf => "dxf",
            Format::Glb => "glb",
        }
    }

    /// The format named by a path's extension (`ts`/`pl`/`vs`/`gp`/`gocad`, `obj`, `vtk`,
    /// `vtp`, `ply`, `dxf`, `glb`, `csv`,
    /// any case).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "ts" | "pl" | "vs" | "gp" | "gocad" => Some(Format::Gocad),
            "obj" => Some(Format::Obj),
            "vtk" => Some(Format::Vtk),
            "csv" => Some(Format::Csv),
            "vtp" => Some(Format::Vtp),
            "ply" => Some(Format::Ply),
            "dxf" => Some(Format::Dxf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

/// Write `objects` in `format`.
pub fn write<W: Write>(w: &mut W, objects: &[Object], format: Format) -> Result<(), ExportError> {
    match format {
        Format::Gocad => crate::gocad::write(w, objects).map_err(|e| match e {
            crate::gocad::GocadError::Io(io) => ExportError::Io(io),
            other => ExportError::Invalid {
                object: "(GOCAD)".into(),
                message: other.to_string(),
            },
        }),
        Format::Obj => write_obj(w, objects),
        Format::Vtk => write_vtk(w, objects),
        Format::Csv => write_csv(w, objects),
        Format::Vtp => write_vtp(w, objects),
        Format::Ply => write_ply(w, objects),
        Format::Dxf => write_dxf(w, objects),
        Format::Glb => write_glb(w, objects, &GlbOptions::default()),
    }
}

/// Write `objects` to `path` atomically, the format chosen by its extension.
pub fn write_path(path: &Path, objects: &[Object]) -> Result<(), ExportError> {
    let format = Format::from_path(path).ok_or_else(|| ExportError::UnknownFormat {
        path: path.display().to_string(),
    })?;
    crate::fsutil::write_atomic_streamed(path, |w| write(w, objects, format))
}

fn num(v: f64, out: &mut Vec<u8>) {
    if v.is_finite() {
        format_f64(v, out);
    } else if v.is_nan() {
        out.extend_from_slice(b"nan");
    } else if v > 0.0 {
        out.extend_from_slice(b"inf");
    } else {
        out.extend_from_slice(b"-inf");
    }
}

fn xyz_line(prefix: &[u8], p: glam::DVec3, out: &mut Vec<u8>) {
    out.extend_from_slice(prefix);
    num(p.x, out);
    out.push(b' ');
    num(p.y, out);
    out.push(b' ');
    num(p.z, out);
    out.push(b'\n');
}

fn check_indices(o: &Object) -> Result<(), ExportError> {
    let n = o.vertex_count();
    let bad = match o {
        Object::VSet(_) => false,
        Object::PLine(l) => l
            .parts
            .iter()
            .flat_map(|p| &p.segments)
            .flatten()
            .any(|&i| i >= n),
        Object::TSurf(t) => t
            .parts
            .iter()
            .flat_map(|p| &p.triangles)
            .flatten()
            .any(|&i| i >= n),
    };
    if bad {
        return Err(ExportError::Invalid {
            object: o.name().to_string(),
            message: format!("an element refers to a vertex beyond the {n} vertices"),
        });
    }
    Ok(())
}

/// Write Wavefront OBJ.
pub fn write_obj<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    let mut b = Vec::with_capacity(1 << 16);
    b.extend_from_slice(b"# georibbon OBJ export (x east, y north, z up)\n");
    let mut base = 1usize;
    for o in objects {
        check_indices(o)?;
        b.extend_from_slice(format!("o {}\n", o.name().replace(['\n', '\r'], " ")).as_bytes());
        for p in o.points() {
            xyz_line(b"v ", *p, &mut b);
            if b.len() > 1 << 16 {
                w.write_all(&b)?;
                b.clear();
            }
        }
        let idx = |b: &mut Vec<u8>, prefix: &str, ids: &[usize]| {
            b.extend_from_slice(prefix.as_bytes());
            for i in ids {
                b.push(b' ');
                b.extend_from_slice((i + base).to_string().as_bytes());
            }
            b.push(b'\n');
        };
        match o {
            Object::VSet(v) => {
                if !v.points.is_empty() {
                    let all: Vec<usize> = (0..v.points.len()).collect();
                    idx(&mut b, "p", &all);
                }
            }
            Object::PLine(l) => {
                for s in l.parts.iter().flat_map(|p| &p.segments) {
                    idx(&mut b, "l", s);
                }
            }
            Object::TSurf(t) => {
                for tr in t.parts.iter().flat_map(|p| &p.triangles) {
                    idx(&mut b, "f", tr);
                    if b.len() > 1 << 16 {
                        w.write_all(&b)?;
                        b.clear();
                    }
                }
            }
        }
        base += o.vertex_count();
    }
    w.write_all(&b)?;
    Ok(())
}

/// Write legacy VTK PolyData (ASCII), all objects in one dataset.
pub fn write_vtk<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    for o in objects {
        check_indices(o)?;
    }
    let n: usize = objects.iter().map(Object::vertex_count).sum();
    let mut b = Vec::with_capacity(1 << 16);
    let title = objects
        .iter()
        .map(Object::name)
        .collect::<Vec<_>>()
        .join(", ")
        .replace(['\n', '\r'], " ");
    let title: String = format!("georibbon: {title}").chars().take(255).collect();
    b.extend_from_slice(
        format!(
            "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n"
        )
        .as_bytes(),
    );
    for o in objects {
        for p in o.points() {
            xyz_line(b"", *p, &mut b);
            if b.len() > 1 << 16 {
                w.write_all(&b)?;
                b.clear();
            }
        }
    }
    // Cells per kind, in object order; remember each cell's object for cell data.
    let mut verts = (0usize, Vec::new(), Vec::new());
    let mut lines = (0usize, Vec::new(), Vec::new());
    let mut polys = (0usize, Vec::new(), Vec::new());
    let mut base = 0usize;
    for (k, o) in objects.iter().enumerate() {
        let push = |c: &mut (usize, Vec<u8>, Vec<usize>), ids: &[usize]| {
            c.0 += 1;
            c.1.extend_from_slice(ids.len().to_string().as_bytes());
            for i in ids {
                c.1.push(b' ');
                c.1.extend_from_slice((i + base).to_string().as_bytes());
            }
            c.1.push(b'\n');
            c.2.push(k);
        };
        match o {
            Object::VSet(v) => (0..v.points.len()).for_each(|i| push(&mut verts, &[i])),
            Object::PLine(l) => l
                .parts
                .iter()
                .flat_map(|p| &p.segments)
                .for_each(|s| push(&mut lines, s)),
            Object::TSurf(t) => t
                .parts
                .iter()
                .flat_map(|p| &p.triangles)
                .for_each(|s| push(&mut polys, s)),
        }
        base += o.vertex_count();
    }
    let mut cell_objects = Vec::new();
    for (name, per, c) in [
        ("VERTICES", 2, &verts),
        ("LINES", 3, &lines),
        ("POLYGONS", 4, &polys),
    ] {
        if c.0 > 0 {
            b.extend_from_slice(format!("{name} {} {}\n", c.0, c.0 * per).as_bytes());
            b.extend_from_slice(&c.1);
            cell_objects.extend_from_slice(&c.2);
        }
        w.write_all(&b)?;
        b.clear();
    }
    if !cell_objects.is_empty() {
        b.extend_from_slice(
            format!(
                "CELL_DATA {}\nSCALARS object_index int 1\nLOOKUP_TABLE default\n",
                cell_objects.len()
            )
            .as_bytes(),
        );
        for k in cell_objects {
            b.extend_from_slice(format!("{k}\n").as_bytes());
        }
    }
    // Point data: properties every object has, with the same element size.
    let shared: Vec<(String, usize)> = match objects.first() {
        None => Vec::new(),
        Some(first) => first
            .properties()
            .iter()
            .filter(|p| {
                objects.iter().all(|o| {
                    o.properties()
                        .iter()
                        .any(|q| q.name == p.name && q.esize == p.esize)
                })
            })
            .map(|p| (p.name.clone(), p.esize))
            .collect(),
    };
    if n > 0 && !shared.is_empty() {
        b.extend_from_slice(format!("POINT_DATA {n}\n").as_bytes());
        let vtk_name = |s: &str| {
            let t: String = s
                .trim()
                .chars()
                .map(|c| if c.is_ascii_whitespace() { '_' } else { c })
                .collect();
            if t.is_empty() {
                "property".to_string()
            } else {
                t
            }
        };
        let fields: Vec<&(String, usize)> =
            shared.iter().filter(|(_, e)| *e != 1 && *e != 3).collect();
        for (name, esize) in &shared {
            match esize {
                1 => b.extend_from_slice(
                    format!(
                        "SCALARS {} double 1\nLOOKUP_TABLE default\n",
                        vtk_name(name)
                    )
                    .as_bytes(),
                ),
                3 => b.extend_from_slice(format!("VECTORS {} double\n", vtk_name(name)).as_bytes()),
                _ => continue,
            }
            write_values(&mut b, objects, name)?;
            w.write_all(&b)?;
            b.clear();
        }
        if !fields.is_empty() {
            b.extend_from_slice(format!("FIELD properties {}\n", fields.len()).as_bytes());
            for (name, esize) in fields {
                b.extend_from_slice(format!("{} {esize} {n} double\n", vtk_name(name)).as_bytes());
                write_values(&mut b, objects, name)?;
            }
        }
    }
    w.write_all(&b)?;
    Ok(())
}

fn write_values(b: &mut Vec<u8>, objects: &[Object], name: &str) -> Result<(), ExportError> {
    for o in objects {
        if let Some(p) = o.properties().iter().find(|p| p.name == name) {
            for vals in p.values.chunks(p.esize.max(1)) {
                for (k, v) in vals.iter().enumerate() {
                    if k > 0 {
                        b.push(b' ');
                    }
                    num(*v, b);
                }
                b.push(b'\n');
            }
        }
    }
    Ok(())
}

/// Write a CSV vertex table.
pub fn write_csv<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    let mut cols: Vec<(String, usize)> = Vec::new();
    for o in objects {
        for p in o.properties() {
            if !cols.iter().any(|(n, e)| *n == p.name && *e == p.esize) {
                cols.push((p.name.clone(), p.esize));
            }
        }
    }
    let mut wr = csv::Writer::from_writer(w);
    let mut head: Vec<String> = ["object", "kind", "part", "vertex", "x", "y", "z"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for (n, e) in &cols {
        if *e == 1 {
            head.push(n.clone());
        } else {
            head.extend((0..*e).map(|k| format!("{n}_{k}")));
        }
    }
    wr.write_record(&head)?;
    let mut buf = Vec::new();
    let mut f = |v: f64| {
        buf.clear();
        num(v, &mut buf);
        String::from_utf8_lossy(&buf).into_owned()
    };
    for o in objects {
        let part_of: Vec<usize> = match o {
            Object::VSet(v) => vec![0; v.points.len()],
            Object::PLine(l) => {
                part_index(o.vertex_count(), l.parts.iter().map(|p| p.vertices.clone()))
            }
            Object::TSurf(t) => {
                part_index(o.vertex_count(), t.parts.iter().map(|p| p.vertices.clone()))
            }
        };
        let props: Vec<Option<&crate::gocad::Property>> = cols
            .iter()
            .map(|(n, e)| {
                o.properties()
                    .iter()
                    .find(|p| p.name == *n && p.esize == *e)
            })
            .collect();
        for (i, p) in o.points().iter().enumerate() {
            let mut row = vec![
                o.name().to_string(),
                o.kind().to_string(),
                part_of[i].to_string(),
                i.to_string(),
                f(p.x),
                f(p.y),
                f(p.z),
            ];
            for (c, pr) in cols.iter().zip(&props) {
                match pr.and_then(|pr| pr.get(i)) {
                    Some(vals) => row.extend(vals.iter().map(|v| f(*v))),
                    None => row.extend(std::iter::repeat_n(String::new(), c.1)),
                }
            }
            wr.write_record(&row)?;
        }
    }
    wr.flush()?;
    Ok(())
}

/// Every property (name, element size) of the objects, in first-appearance order.
fn all_properties(objects: &[Object]) -> Vec<(String, usize)> {
    let mut cols: Vec<(String, usize)> = Vec::new();
    for o in objects {
        for p in o.properties() {
            if !cols.iter().any(|(n, e)| *n == p.name && *e == p.esize) {
                cols.push((p.name.clone(), p.esize));
            }
        }
    }
    cols
}

/// The values of property (`name`, `esize`) over all objects' vertices, `esize` per
/// vertex; NaN where an object lacks it (or has too few values).
fn property_column(objects: &[Object], name: &str, esize: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for o in objects {
        let p = o
            .properties()
            .iter()
            .find(|p| p.name == name && p.esize == esize);
        for i in 0..o.vertex_count() {
            match p.and_then(|p| p.get(i)) {
                Some(v) if v.len() == esize => out.extend_from_slice(v),
                _ => out.extend(std::iter::repeat_n(f64::NAN, esize)),
            }
        }
    }
    out
}

fn part_index(n: usize, ranges: impl Iterator<Item = std::ops::Range<usize>>) -> Vec<usize> {
    let mut out = vec![0; n];
    for (k, r) in ranges.enumerate() {
        for i in r {
            if let Some(x) = out.get_mut(i) {
                *x = k;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gocad::{PLine, TSurf, VSet};
    use glam::DVec3;

    fn objs() -> Vec<Object> {
        let mut ts = TSurf::from_triangles(
            "t",
            vec![DVec3::ZERO, DVec3::X, DVec3::new(0.5, 6500000.125, -3.0)],
            vec![[0, 1, 2]],
        );
        ts.add_property("dip", 1, vec![10.0, 20.0, 30.0]).unwrap();
        let mut pl = PLine::from_polylines("l", &[vec![DVec3::ZERO, DVec3::Y]]);
        pl.add_property("dip", 1, vec![1.0, 2.0]).unwrap();
        vec![ts.into(), pl.into()]
    }

    #[test]
    fn obj_offsets_indices_per_object() {
        let mut b = Vec::new();
        write_obj(&mut b, &objs()).unwrap();
        let s = String::from_utf8(b).unwrap();
        assert!(s.contains("v 0.5 6500000.125 -3\n"), "{s}");
        assert!(s.contains("f 1 2 3\n"), "{s}");
        assert!(
            s.contains("l 4 5\n"),
            "second object starts at vertex 4: {s}"
        );
    }

    #[test]
    fn vtk_counts_and_shared_property() {
        let mut b = Vec::new();
        write_vtk(&mut b, &objs()).unwrap();
        let s = String::from_utf8(b).unwrap();
        assert!(s.contains("POINTS 5 double\n"), "{s}");
        assert!(s.contains("LINES 1 3\n2 3 4\n"), "{s}");
        assert!(s.contains("POLYGONS 1 4\n3 0 1 2\n"), "{s}");
        assert!(s.contains("CELL_DATA 2\n"), "{s}");
        assert!(
            s.contains(
                "POINT_DATA 5\nSCALARS dip double 1\nLOOKUP_TABLE default\n10\n20\n30\n1\n2\n"
            ),
            "{s}"
        );
    }

    #[test]
    fn csv_rows_and_vector_columns() {
        let mut v = VSet::new("v", vec![DVec3::ONE, DVec3::ZERO]);
        v.add_property("n", 3, vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0])
            .unwrap();
        let mut b = Vec::new();
        write_csv(&mut b, &[v.into()]).unwrap();
        let s = String::from_utf8(b).unwrap();
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "object,kind,part,vertex,x,y,z,n_0,n_1,n_2");
        assert_eq!(lines[1], "v,VSet,0,0,1,1,1,0,0,1");
        assert_eq!(lines.len(), 3);
    }
}
