//! The text `georibbon info FILE` prints for a GOCAD file.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use georibbon::gocad::{self, Object, ReadOptions};

use super::numfmt::num;

/// Describe every object of the GOCAD file at `path`: kind, name, parts, counts,
/// extent, CRS, properties, geology keywords, and the reader's warnings.
pub fn describe(path: &Path) -> anyhow::Result<String> {
    let out = gocad::read_path_with(path, &ReadOptions::default())
        .with_context(|| format!("reading {}", path.display()))?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: GOCAD ASCII, {} object(s)",
        path.display(),
        out.objects.len()
    );
    for (k, o) in out.objects.iter().enumerate() {
        describe_object(&mut s, k + 1, o);
    }
    if !out.warnings.is_empty() {
        let _ = writeln!(s, "{} warning(s):", out.warnings.len());
        for w in &out.warnings {
            let _ = writeln!(s, "  {w}");
        }
    }
    Ok(s)
}

fn describe_object(s: &mut String, k: usize, o: &Object) {
    let _ = writeln!(s, "[{k}] {} '{}'", o.kind(), o.name());
    let mut counts = format!("vertices {}", o.vertex_count());
    match o {
        Object::VSet(_) => {}
        Object::PLine(_) => {
            let _ = write!(
                counts,
                ", ILINE parts {}, segments {}",
                o.part_count(),
                o.segment_count()
            );
        }
        Object::TSurf(t) => {
            let _ = write!(
                counts,
                ", TFACE parts {}, triangles {}",
                o.part_count(),
                o.triangle_count()
            );
            if !t.bstones.is_empty() || !t.borders.is_empty() {
                let _ = write!(
                    counts,
                    ", BSTONE {}, BORDER {}",
                    t.bstones.len(),
                    t.borders.len()
                );
            }
        }
    }
    let _ = writeln!(s, "    {counts}");
    if let Some((lo, hi)) = o.extent() {
        let _ = writeln!(
            s,
            "    extent x [{}, {}] y [{}, {}] z [{}, {}] (z up)",
            num(lo.x, 3),
            num(hi.x, 3),
            num(lo.y, 3),
            num(hi.y, 3),
            num(lo.z, 3),
            num(hi.z, 3)
        );
    }
    match o.crs() {
        None => {
            let _ = writeln!(s, "    crs: none");
        }
        Some(c) => {
            let _ = write!(
                s,
                "    crs: '{}', axes {} in {}, ZPOSITIVE {}",
                c.name,
                c.axis_name.join(" "),
                c.axis_unit.join(" "),
                c.zpositive.as_str()
            );
            if let Some(p) = &c.projection {
                let _ = write!(s, ", projection {p}");
            }
            if let Some(d) = &c.datum {
                let _ = write!(s, ", datum {d}");
            }
            let _ = writeln!(s);
        }
    }
    let m = o.meta();
    for (key, v) in [
        ("geological feature", &m.geological_feature),
        ("geological type", &m.geological_type),
        ("stratigraphic position", &m.stratigraphic_position),
    ] {
        if let Some(v) = v {
            let _ = writeln!(s, "    {key}: {v}");
        }
    }
    if o.properties().is_empty() {
        let _ = writeln!(s, "    properties: none");
    } else {
        let _ = writeln!(s, "    properties:");
        for p in o.properties() {
            let mut line = format!("      '{}' esize {}", p.name, p.esize);
            if let Some(u) = &p.unit {
                let _ = write!(line, ", unit {u}");
            }
            if let Some(nd) = p.no_data {
                let _ = write!(line, ", no-data {nd}");
            }
            let valid: Vec<f64> = p
                .values
                .iter()
                .copied()
                .filter(|v| Some(*v) != p.no_data)
                .collect();
            if let (Some(lo), Some(hi)) = (
                valid.iter().copied().reduce(f64::min),
                valid.iter().copied().reduce(f64::max),
            ) {
                let _ = write!(line, ", range [{}, {}]", num(lo, 6), num(hi, 6));
            }
            let _ = writeln!(s, "{line}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describe_lists_counts_crs_and_properties() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.ts");
        std::fs::write(
            &p,
            "GOCAD TSurf 1\nHEADER {\nname:f1\n}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME utm\nZPOSITIVE Depth\nEND_ORIGINAL_COORDINATE_SYSTEM\nPROPERTIES dip\nNO_DATA_VALUES -1\nTFACE\nPVRTX 1 0 0 5 10\nPVRTX 2 1 0 5 -1\nPVRTX 3 0 2 5 30\nTRGL 1 2 3\nEND\n",
        )
        .unwrap();
        let s = describe(&p).unwrap();
        assert!(s.contains("[1] TSurf 'f1'"), "{s}");
        assert!(s.contains("vertices 3, TFACE parts 1, triangles 1"), "{s}");
        assert!(s.contains("z [-5, -5]"), "depth 5 is elevation -5: {s}");
        assert!(s.contains("ZPOSITIVE Depth"), "{s}");
        assert!(
            s.contains("'dip' esize 1, no-data -1, range [10, 30]"),
            "{s}"
        );
    }
}
