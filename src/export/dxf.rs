//! DXF, ASCII R12 (AC1009).

use std::io::Write;

use super::{check_indices, ExportError};
use crate::gocad::{format_f64, Object};

/// A DXF R12 layer name: ASCII letters, digits, `_`, `-`, `$` (others become `_`), at
/// most 31 characters, never empty.
fn layer_token(s: &str) -> String {
    let t: String = s
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '$') {
                c
            } else {
                '_'
            }
        })
        .take(31)
        .collect();
    if t.is_empty() {
        "OBJECT".into()
    } else {
        t
    }
}

/// Distinct layer names, one per object (case-insensitively distinct, as DXF compares).
fn layer_names(objects: &[Object]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for o in objects {
        let base = layer_token(o.name());
        let mut name = base.clone();
        let mut k = 1;
        while out.iter().any(|n| n.eq_ignore_ascii_case(&name)) {
            let tail = format!("_{k}");
            let keep = base.len().min(31 - tail.len());
            name = format!("{}{tail}", &base[..keep]);
            k += 1;
        }
        out.push(name);
    }
    out
}

fn group(b: &mut Vec<u8>, code: u16, value: &str) {
    b.extend_from_slice(format!("{code:>3}\n{value}\n").as_bytes());
}

fn coord(b: &mut Vec<u8>, code: u16, v: f64) {
    b.extend_from_slice(format!("{code:>3}\n").as_bytes());
    format_f64(v, b);
    b.push(b'\n');
}

fn point(b: &mut Vec<u8>, k: u16, p: glam::DVec3) {
    coord(b, 10 + k, p.x);
    coord(b, 20 + k, p.y);
    coord(b, 30 + k, p.z);
}

/// Chains of consecutive segments (each starting where the previous one ended), as
/// vertex lists; a chain that comes back to its start is closed (start not repeated).
pub(crate) fn chains(segments: &[[usize; 2]]) -> Vec<(Vec<usize>, bool)> {
    let mut out: Vec<(Vec<usize>, bool)> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    let flush = |cur: &mut Vec<usize>, out: &mut Vec<(Vec<usize>, bool)>| {
        if cur.len() > 3 && cur.first() == cur.last() {
            cur.pop();
            out.push((std::mem::take(cur), true));
        } else if !cur.is_empty() {
            out.push((std::mem::take(cur), false));
        }
    };
    for s in segments {
        if cur.last() != Some(&s[0]) {
            flush(&mut cur, &mut out);
            cur.push(s[0]);
        }
        cur.push(s[1]);
    }
    flush(&mut cur, &mut out);
    out
}

/// Write ASCII DXF R12 (AC1009): a `LAYER` table with one layer per object (names made
/// DXF-safe and distinct), then `3DFACE` per triangle (fourth corner = third),
/// a 3D `POLYLINE` (flag 8, plus 1 when closed) with `VERTEX` (flag 32) and `SEQEND`
/// per chain of consecutive PLine segments, and `POINT` per VSet point. Coordinates
/// are written with full precision; a non-finite coordinate is refused.
pub fn write_dxf<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    for o in objects {
        check_indices(o)?;
        if let Some(i) = o.points().iter().position(|p| !p.is_finite()) {
            return Err(ExportError::Invalid {
                object: o.name().to_string(),
                message: format!("vertex {i} is not finite; DXF cannot hold it"),
            });
        }
    }
    let layers = layer_names(objects);
    let mut b = Vec::with_capacity(1 << 16);
    group(&mut b, 999, "georibbon DXF export (x east, y north, z up)");
    for (c, v) in [
        (0, "SECTION"),
        (2, "HEADER"),
        (9, "$ACADVER"),
        (1, "AC1009"),
        (0, "ENDSEC"),
        (0, "SECTION"),
        (2, "TABLES"),
        (0, "TABLE"),
        (2, "LTYPE"),
        (70, "1"),
        (0, "LTYPE"),
        (2, "CONTINUOUS"),
        (70, "0"),
        (3, "Solid line"),
        (72, "65"),
        (73, "0"),
        (40, "0.0"),
        (0, "ENDTAB"),
        (0, "TABLE"),
        (2, "LAYER"),
    ] {
        group(&mut b, c, v);
    }
    group(&mut b, 70, &(layers.len() + 1).to_string());
    for (k, name) in std::iter::once("0")
        .chain(layers.iter().map(String::as_str))
        .enumerate()
    {
        group(&mut b, 0, "LAYER");
        group(&mut b, 2, name);
        group(&mut b, 70, "0");
        // Colours 1..=9 in turn (layer 0 white).
        group(
            &mut b,
            62,
            &if k == 0 { 7 } else { (k - 1) % 9 + 1 }.to_string(),
        );
        group(&mut b, 6, "CONTINUOUS");
    }
    for (c, v) in [
        (0, "ENDTAB"),
        (0, "ENDSEC"),
        (0, "SECTION"),
        (2, "ENTITIES"),
    ] {
        group(&mut b, c, v);
    }
    for (o, layer) in objects.iter().zip(&layers) {
        let pts = o.points();
        match o {
            Object::VSet(v) => {
                for p in &v.points {
                    group(&mut b, 0, "POINT");
                    group(&mut b, 8, layer);
                    point(&mut b, 0, *p);
                }
            }
            Object::PLine(l) => {
                for part in &l.parts {
                    for (chain, closed) in chains(&part.segments) {
                        group(&mut b, 0, "POLYLINE");
                        group(&mut b, 8, layer);
                        group(&mut b, 66, "1");
                        point(&mut b, 0, glam::DVec3::ZERO);
                        group(&mut b, 70, if closed { "9" } else { "8" });
                        for i in chain {
                            group(&mut b, 0, "VERTEX");
                            group(&mut b, 8, layer);
                            point(&mut b, 0, pts[i]);
                            group(&mut b, 70, "32");
                        }
                        group(&mut b, 0, "SEQEND");
                        group(&mut b, 8, layer);
                    }
                }
            }
            Object::TSurf(t) => {
                for tr in t.parts.iter().flat_map(|p| &p.triangles) {
                    group(&mut b, 0, "3DFACE");
                    group(&mut b, 8, layer);
                    for (k, &i) in tr.iter().chain(std::iter::once(&tr[2])).enumerate() {
                        point(&mut b, k as u16, pts[i]);
                    }
                    if b.len() > 1 << 16 {
                        w.write_all(&b)?;
                        b.clear();
                    }
                }
            }
        }
        w.write_all(&b)?;
        b.clear();
    }
    group(&mut b, 0, "ENDSEC");
    group(&mut b, 0, "EOF");
    w.write_all(&b)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{chains, layer_token};

    #[test]
    fn chains_split_at_gaps_and_close_loops() {
        let open = chains(&[[0, 1], [1, 2], [5, 6]]);
        assert_eq!(open, vec![(vec![0, 1, 2], false), (vec![5, 6], false)]);
        let ring = chains(&[[0, 1], [1, 2], [2, 0]]);
        assert_eq!(ring, vec![(vec![0, 1, 2], true)]);
        assert!(chains(&[]).is_empty());
    }

    #[test]
    fn layer_names_are_dxf_safe() {
        assert_eq!(layer_token("top_B.1 ribbon"), "top_B_1_ribbon");
        assert_eq!(layer_token(""), "OBJECT");
        assert_eq!(layer_token(&"a".repeat(40)).len(), 31);
    }
}
