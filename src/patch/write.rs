//! The exact surface as text: IGES 5.3 entity 128 (rational B-spline surface) and
//! Wavefront OBJ free-form geometry (`formats/iges.md`, `formats/exports.md`).

use std::fmt::Write as _;
use std::path::Path;

use super::NurbsSurface;
use crate::export::ExportError;

/// A real number for IGES: the shortest decimal that reads back to the same `f64`,
/// with a decimal point and an `E` exponent when one is needed (`1.5`, `5.0E5`,
/// `-2.5E-7`).
fn iges_real(x: f64) -> String {
    let s = format!("{x:E}");
    let (mant, exp) = s.split_once('E').unwrap_or((&s, "0"));
    let mant = if mant.contains('.') {
        mant.to_string()
    } else {
        format!("{mant}.0")
    };
    if exp == "0" {
        mant
    } else {
        format!("{mant}E{exp}")
    }
}

/// An IGES Hollerith string `nHtext`.
fn hollerith(s: &str) -> String {
    format!("{}H{s}", s.len())
}

/// Records of one section: the text cut into lines of at most `width` characters at
/// the parameter boundaries (`tokens` are kept whole), each padded to 72 columns with
/// the section letter and sequence number.
fn section(tokens: &[String], width: usize, letter: char, tail: &str) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for t in tokens {
        if !cur.is_empty() && cur.len() + t.len() > width {
            lines.push(std::mem::take(&mut cur));
        }
        cur.push_str(t);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
        .into_iter()
        .enumerate()
        .map(|(i, l)| format!("{l:<width$}{tail}{letter}{:>7}", i + 1))
        .collect()
}

/// Write a surface as an IGES 5.3 file: Start, Global, Directory (one entry, two
/// lines), Parameter (entity 128, form 0) and Terminate sections, 80-column records.
/// Coordinates are in metres (units flag 6). `name` is the entity label (its first 8
/// characters) and the file name recorded in the Global section; `date` is the
/// generation time written there (`YYYYMMDD.HHNNSS`).
pub fn write_iges(surface: &NurbsSurface, name: &str, date: &str) -> String {
    let start = [
        "georibbon: one rational B-spline surface (IGES entity 128), x = east, y = north, z = up, metres".to_string(),
    ];
    let start: Vec<String> = start
        .iter()
        .flat_map(|s| {
            s.as_bytes()
                .chunks(72)
                .map(|c| String::from_utf8_lossy(c).into_owned())
                .collect::<Vec<_>>()
        })
        .collect();
    let start_lines: Vec<String> = start
        .iter()
        .enumerate()
        .map(|(i, l)| format!("{l:<72}S{:>7}", i + 1))
        .collect();
    let ext = surface
        .control_points()
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    let g = [
        hollerith(","),
        hollerith(";"),
        hollerith("georibbon"),
        hollerith(name),
        hollerith("georibbon"),
        hollerith(env!("CARGO_PKG_VERSION")),
        "32".into(),
        "38".into(),
        "6".into(),
        "308".into(),
        "15".into(),
        hollerith("georibbon"),
        "1.0".into(),
        "6".into(),
        hollerith("M"),
        "1".into(),
        "1.0".into(),
        hollerith(date),
        "1.0E-9".into(),
        iges_real(ext),
        hollerith("georibbon"),
        hollerith("georibbon"),
        "11".into(),
        "0".into(),
        hollerith(date),
    ];
    let mut gt: Vec<String> = Vec::new();
    for (k, f) in g.iter().enumerate() {
        gt.push(format!("{f}{}", if k + 1 == g.len() { ";" } else { "," }));
    }
    let global_lines = section(&gt, 72, 'G', "");
    // Parameter data.
    let (p, q) = (surface.degree_u(), surface.degree_v());
    let (nu, nv) = (surface.count_u(), surface.count_v());
    let ((u0, u1), (v0, v1)) = surface.domain();
    let rational = surface.is_rational();
    let mut fields: Vec<String> = vec![
        "128".into(),
        (nu - 1).to_string(),
        (nv - 1).to_string(),
        p.to_string(),
        q.to_string(),
        "0".into(),
        "0".into(),
        if rational { "0" } else { "1" }.into(),
        "0".into(),
        "0".into(),
    ];
    fields.extend(surface.knots_u().iter().map(|k| iges_real(*k)));
    fields.extend(surface.knots_v().iter().map(|k| iges_real(*k)));
    fields.extend(surface.weights().iter().map(|w| iges_real(*w)));
    for c in surface.control_points() {
        fields.extend([iges_real(c.x), iges_real(c.y), iges_real(c.z)]);
    }
    fields.extend([u0, u1, v0, v1].iter().map(|x| iges_real(*x)));
    let n = fields.len();
    let pt: Vec<String> = fields
        .into_iter()
        .enumerate()
        .map(|(k, f)| format!("{f}{}", if k + 1 == n { ";" } else { "," }))
        .collect();
    // Columns 66-72: the pointer to the entity's directory entry (line 1).
    let param_lines = section(&pt, 64, 'P', &format!(" {:>7}", 1));
    let label: String = name
        .chars()
        .filter(|c| c.is_ascii_graphic())
        .take(8)
        .collect();
    let d1 = format!(
        "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}",
        128, 1, 0, 0, 0, 0, 0, 0, "00000000", 1
    );
    let d2 = format!(
        "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}",
        128,
        0,
        0,
        param_lines.len(),
        0,
        "",
        "",
        label,
        0,
        2
    );
    let term = format!(
        "S{:>7}G{:>7}D{:>7}P{:>7}",
        start_lines.len(),
        global_lines.len(),
        2,
        param_lines.len()
    );
    let mut out = String::new();
    for l in start_lines
        .iter()
        .chain(&global_lines)
        .chain([&d1, &d2])
        .chain(&param_lines)
    {
        out.push_str(l);
        out.push('\n');
    }
    let _ = writeln!(out, "{term:<72}T{:>7}", 1);
    out
}

/// Check that an IGES output is named `.igs` or `.iges`.
///
/// # Errors
/// [`ExportError::UnsupportedExtension`] otherwise, listing those two.
pub fn check_iges_name(path: &Path) -> Result<(), ExportError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default()
        .to_ascii_lowercase();
    if ext == "igs" || ext == "iges" {
        Ok(())
    } else {
        Err(ExportError::UnsupportedExtension {
            path: path.to_path_buf(),
            extension: ext,
            supported: ".igs, .iges".into(),
        })
    }
}

/// Write a surface as Wavefront OBJ free-form geometry: the control points as `v x y z
/// w` (`w` only for a rational surface), `u` fastest, then `cstype [rat] bspline`,
/// `deg p q`, `surf u0 u1 v0 v1 1 2 ...`, `parm u` and `parm v` with the full knot
/// vectors, and `end`. Numbers are the shortest decimals that read back exactly.
pub fn write_obj_freeform(surface: &NurbsSurface, name: &str) -> String {
    let f = |x: f64| ryu::Buffer::new().format(x).to_string();
    let rational = surface.is_rational();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# georibbon: NURBS surface, x = east, y = north, z = up"
    );
    let _ = writeln!(out, "o {name}");
    for (c, w) in surface.control_points().iter().zip(surface.weights()) {
        if rational {
            let _ = writeln!(out, "v {} {} {} {}", f(c.x), f(c.y), f(c.z), f(w));
        } else {
            let _ = writeln!(out, "v {} {} {}", f(c.x), f(c.y), f(c.z));
        }
    }
    let _ = writeln!(out, "cstype {}bspline", if rational { "rat " } else { "" });
    let _ = writeln!(out, "deg {} {}", surface.degree_u(), surface.degree_v());
    let ((u0, u1), (v0, v1)) = surface.domain();
    let idx: Vec<String> = (1..=surface.control_points().len())
        .map(|i| i.to_string())
        .collect();
    let _ = writeln!(
        out,
        "surf {} {} {} {} {}",
        f(u0),
        f(u1),
        f(v0),
        f(v1),
        idx.join(" ")
    );
    let knots = |k: &[f64]| k.iter().map(|x| f(*x)).collect::<Vec<_>>().join(" ");
    let _ = writeln!(out, "parm u {}", knots(surface.knots_u()));
    let _ = writeln!(out, "parm v {}", knots(surface.knots_v()));
    let _ = writeln!(out, "end");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iges_reals_and_records() {
        assert_eq!(iges_real(1.5), "1.5");
        assert_eq!(iges_real(500000.0), "5.0E5");
        assert_eq!(iges_real(-2.5e-7), "-2.5E-7");
        assert_eq!(iges_real(0.0), "0.0");
        for x in [0.1, 1.0 / 3.0, 4_100_123.456_789, -1e-300] {
            assert_eq!(iges_real(x).parse::<f64>().unwrap(), x);
        }
        let s = crate::patch::tests::test_surface();
        let text = write_iges(&s, "skin", "20261221.120000");
        for (k, l) in text.lines().enumerate() {
            assert_eq!(l.len(), 80, "record {}: {l:?}", k + 1);
        }
        let letters: String = text.lines().map(|l| &l[72..73]).collect();
        let sections: Vec<(char, usize)> = letters.chars().fold(Vec::new(), |mut v, c| {
            match v.last_mut() {
                Some((l, n)) if *l == c => *n += 1,
                _ => v.push((c, 1)),
            }
            v
        });
        let order: String = sections.iter().map(|s| s.0).collect();
        assert_eq!(order, "SGDPT", "{letters}");
        assert_eq!(sections[2].1, 2, "one directory entry of two lines");
        // Sequence numbers restart at 1 in each section and count up.
        for (k, l) in text.lines().enumerate() {
            let seq: usize = l[73..].trim().parse().unwrap();
            let first = text
                .lines()
                .position(|m| m.as_bytes()[72] == l.as_bytes()[72])
                .unwrap();
            assert_eq!(seq, k - first + 1, "record {l:?}");
        }
        // The terminate record counts each section.
        let t = text.lines().last().unwrap();
        let counts = format!(
            "S{:>7}G{:>7}D{:>7}P{:>7}",
            sections[0].1, sections[1].1, sections[2].1, sections[3].1
        );
        assert!(t.starts_with(&counts), "{t}");
    }

    /// Parse an IGES file's parameter section back into numbers (fields of the first
    /// entity, Hollerith-free).
    fn iges_params(text: &str) -> Vec<f64> {
        let data: String = text
            .lines()
            .filter(|l| l.as_bytes()[72] == b'P')
            .map(|l| &l[..64])
            .collect();
        data.trim_end()
            .trim_end_matches(';')
            .split(',')
            .map(|f| f.trim().parse::<f64>().unwrap())
            .collect()
    }

    #[test]
    fn iges_parameters_read_back_exactly() {
        let s = crate::patch::tests::test_surface();
        let text = write_iges(&s, "skin", "20261221.120000");
        let f = iges_params(&text);
        let (k1, k2, m1, m2) = (f[1] as usize, f[2] as usize, f[3] as usize, f[4] as usize);
        assert_eq!((f[0], k1 + 1, k2 + 1, m1, m2), (128.0, 4, 5, 2, 3));
        assert_eq!(f[7], 0.0, "rational: PROP3 = 0");
        let mut at = 10;
        let mut take = |n: usize| {
            let v = f[at..at + n].to_vec();
            at += n;
            v
        };
        assert_eq!(take(k1 + m1 + 2), s.knots_u());
        assert_eq!(take(k2 + m2 + 2), s.knots_v());
        assert_eq!(take((k1 + 1) * (k2 + 1)), s.weights());
        let xyz = take(3 * (k1 + 1) * (k2 + 1));
        for (k, c) in s.control_points().iter().enumerate() {
            assert_eq!(
                [xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]],
                c.to_array(),
                "point {k}"
            );
        }
        assert_eq!(take(4), vec![0.0, 1.0, 0.0, 2.0]);
    }

    #[test]
    fn obj_freeform_lists_the_net_and_knots_as_written() {
        let s = crate::patch::tests::test_surface();
        let text = write_obj_freeform(&s, "skin");
        let mut v: Vec<Vec<f64>> = Vec::new();
        let (mut deg, mut surf, mut pu, mut pv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut cstype = String::new();
        let mut ended = false;
        for l in text.lines() {
            let mut w = l.split_whitespace();
            let nums = |w: std::str::SplitWhitespace| -> Vec<f64> {
                w.map(|x| x.parse().unwrap()).collect()
            };
            match w.next() {
                Some("v") => v.push(nums(w)),
                Some("cstype") => cstype = w.collect::<Vec<_>>().join(" "),
                Some("deg") => deg = nums(w),
                Some("surf") => surf = nums(w),
                Some("parm") => match w.next() {
                    Some("u") => pu = nums(w),
                    Some("v") => pv = nums(w),
                    other => panic!("parm {other:?}"),
                },
                Some("end") => ended = true,
                _ => {}
            }
        }
        assert_eq!(cstype, "rat bspline");
        assert_eq!(deg, vec![2.0, 3.0]);
        assert_eq!(&surf[..4], &[0.0, 1.0, 0.0, 2.0]);
        let idx: Vec<usize> = surf[4..].iter().map(|x| *x as usize).collect();
        assert_eq!(idx, (1..=20).collect::<Vec<_>>());
        assert_eq!(pu, s.knots_u());
        assert_eq!(pv, s.knots_v());
        for ((p, w), line) in s.control_points().iter().zip(s.weights()).zip(&v) {
            assert_eq!(line, &vec![p.x, p.y, p.z, w]);
        }
        assert!(ended);
    }
}
