//! PLY, binary little-endian.

use std::io::Write;

use super::{all_properties, check_indices, property_column, ExportError};
use crate::gocad::Object;

/// A PLY-safe property name: ASCII letters, digits and `_` (others become `_`), not
/// starting with a digit, never empty.
fn ply_token(s: &str) -> String {
    let mut t: String = s
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() {
        t = "property".into();
    }
    if t.starts_with(|c: char| c.is_ascii_digit()) {
        t.insert(0, '_');
    }
    t
}

fn index(i: usize, o: &Object) -> Result<i32, ExportError> {
    i32::try_from(i).map_err(|_| ExportError::Invalid {
        object: o.name().to_string(),
        message: format!("vertex index {i} does not fit PLY's int"),
    })
}

/// Write binary little-endian PLY, all objects in one vertex list: `element vertex`
/// with `x y z` and every property (double; `name_0`, `name_1`, ... for element size >
/// 1; NaN where an object lacks it), `element face` (`list uchar int vertex_indices`,
/// the triangles) and `element edge` (`int vertex1`, `int vertex2`, the PLine
/// segments); an empty `face` or `edge` element is left out. VSet points are
/// vertices only.
pub fn write_ply<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    for o in objects {
        check_indices(o)?;
    }
    let n: usize = objects.iter().map(Object::vertex_count).sum();
    let props = all_properties(objects);
    let mut used: Vec<String> = ["x", "y", "z"].iter().map(|s| s.to_string()).collect();
    let mut columns: Vec<String> = Vec::new();
    for (name, esize) in &props {
        let base = ply_token(name);
        for k in 0..*esize {
            let mut c = if *esize == 1 {
                base.clone()
            } else {
                format!("{base}_{k}")
            };
            // Distinct names after sanitising.
            let stem = c.clone();
            let mut d = 1;
            while used.contains(&c) {
                c = format!("{stem}_{d}");
                d += 1;
            }
            used.push(c.clone());
            columns.push(c);
        }
    }
    let values: Vec<(usize, Vec<f64>)> = props
        .iter()
        .map(|(name, esize)| (*esize, property_column(objects, name, *esize)))
        .collect();
    let tris: usize = objects.iter().map(Object::triangle_count).sum();
    let segs: usize = objects.iter().map(Object::segment_count).sum();
    let names = objects
        .iter()
        .map(Object::name)
        .collect::<Vec<_>>()
        .join(", ")
        .replace(['\n', '\r'], " ");
    let mut h = String::new();
    h.push_str("ply\nformat binary_little_endian 1.0\n");
    h.push_str(&format!(
        "comment georibbon: {names} (x east, y north, z up)\n"
    ));
    h.push_str(&format!(
        "element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
    ));
    for c in &columns {
        h.push_str(&format!("property double {c}\n"));
    }
    // Empty elements are left out (readers such as meshio know no `edge` element).
    if tris > 0 {
        h.push_str(&format!(
            "element face {tris}\nproperty list uchar int vertex_indices\n"
        ));
    }
    if segs > 0 {
        h.push_str(&format!(
            "element edge {segs}\nproperty int vertex1\nproperty int vertex2\n"
        ));
    }
    h.push_str("end_header\n");
    let mut b: Vec<u8> = h.into_bytes();
    let mut i = 0usize;
    for o in objects {
        for p in o.points() {
            for v in p.to_array() {
                b.extend_from_slice(&v.to_le_bytes());
            }
            for (esize, vals) in &values {
                for v in &vals[i * esize..(i + 1) * esize] {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
            i += 1;
            if b.len() > 1 << 16 {
                w.write_all(&b)?;
                b.clear();
            }
        }
    }
    let mut base = 0usize;
    for o in objects {
        if let Object::TSurf(t) = o {
            for tr in t.parts.iter().flat_map(|p| &p.triangles) {
                b.push(3);
                for &k in tr {
                    b.extend_from_slice(&index(k + base, o)?.to_le_bytes());
                }
            }
        }
        base += o.vertex_count();
        w.write_all(&b)?;
        b.clear();
    }
    let mut base = 0usize;
    for o in objects {
        if let Object::PLine(l) = o {
            for s in l.parts.iter().flat_map(|p| &p.segments) {
                for &k in s {
                    b.extend_from_slice(&index(k + base, o)?.to_le_bytes());
                }
            }
        }
        base += o.vertex_count();
        w.write_all(&b)?;
        b.clear();
    }
    // The header alone when there are no objects.
    w.write_all(&b)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::ply_token;

    #[test]
    fn tokens_are_ply_safe() {
        assert_eq!(ply_token("dip azimuth"), "dip_azimuth");
        assert_eq!(ply_token("3d-x"), "_3d_x");
        assert_eq!(ply_token("  "), "property");
        assert_eq!(ply_token("é"), "_");
    }
}
