//! VTK XML PolyData (`.vtp`), ASCII.

use std::io::Write;

use super::{all_properties, check_indices, num, property_column, ExportError};
use crate::gocad::Object;

fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if c.is_control() => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// Cells of one kind: connectivity, offsets (end of each cell) and each cell's object.
#[derive(Default)]
struct Cells {
    connectivity: Vec<usize>,
    offsets: Vec<usize>,
    object: Vec<usize>,
}

impl Cells {
    fn push(&mut self, ids: &[usize], base: usize, k: usize) {
        self.connectivity.extend(ids.iter().map(|i| i + base));
        self.offsets.push(self.connectivity.len());
        self.object.push(k);
    }
}

fn ints(b: &mut Vec<u8>, v: &[usize]) {
    for (k, i) in v.iter().enumerate() {
        b.push(if k % 12 == 11 { b'\n' } else { b' ' });
        b.extend_from_slice(i.to_string().as_bytes());
    }
    b.push(b'\n');
}

/// Write VTK XML PolyData (ASCII), all objects in one piece: `Verts` (VSet points),
/// `Lines` (PLine segments), `Polys` (TSurf triangles), every property as a Float64
/// point-data array (NaN where an object lacks it) and the cell-data array
/// `object_index`.
pub fn write_vtp<W: Write>(w: &mut W, objects: &[Object]) -> Result<(), ExportError> {
    for o in objects {
        check_indices(o)?;
    }
    let n: usize = objects.iter().map(Object::vertex_count).sum();
    let (mut verts, mut lines, mut polys) = (Cells::default(), Cells::default(), Cells::default());
    let mut base = 0usize;
    for (k, o) in objects.iter().enumerate() {
        match o {
            Object::VSet(v) => (0..v.points.len()).for_each(|i| verts.push(&[i], base, k)),
            Object::PLine(l) => l
                .parts
                .iter()
                .flat_map(|p| &p.segments)
                .for_each(|s| lines.push(s, base, k)),
            Object::TSurf(t) => t
                .parts
                .iter()
                .flat_map(|p| &p.triangles)
                .for_each(|s| polys.push(s, base, k)),
        }
        base += o.vertex_count();
    }
    let mut b = Vec::with_capacity(1 << 16);
    let names = objects
        .iter()
        .map(Object::name)
        .collect::<Vec<_>>()
        .join(", ");
    b.extend_from_slice(b"<?xml version=\"1.0\"?>\n");
    b.extend_from_slice(
        format!(
            "<!-- georibbon: {} (x east, y north, z up) -->\n",
            xml_escape(&names).replace("--", "- -")
        )
        .as_bytes(),
    );
    b.extend_from_slice(
        b"<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    b.extend_from_slice(
        format!(
            "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
            verts.offsets.len(),
            lines.offsets.len(),
            polys.offsets.len()
        )
        .as_bytes(),
    );
    b.extend_from_slice(b"<PointData>\n");
    for (name, esize) in all_properties(objects) {
        b.extend_from_slice(
            format!(
                "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{esize}\" format=\"ascii\">\n",
                xml_escape(&name)
            )
            .as_bytes(),
        );
        for (k, v) in property_column(objects, &name, esize).iter().enumerate() {
            if k > 0 {
                b.push(if k % 8 == 0 { b'\n' } else { b' ' });
            }
            num(*v, &mut b);
        }
        b.extend_from_slice(b"\n</DataArray>\n");
        w.write_all(&b)?;
        b.clear();
    }
    b.extend_from_slice(b"</PointData>\n<CellData>\n");
    let cell_objects: Vec<usize> = [&verts, &lines, &polys]
        .iter()
        .flat_map(|c| c.object.iter().copied())
        .collect();
    b.extend_from_slice(
        b"<DataArray type=\"Int32\" Name=\"object_index\" NumberOfComponents=\"1\" format=\"ascii\">\n",
    );
    ints(&mut b, &cell_objects);
    b.extend_from_slice(b"</DataArray>\n</CellData>\n<Points>\n");
    b.extend_from_slice(
        b"<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for o in objects {
        for p in o.points() {
            super::xyz_line(b"", *p, &mut b);
            if b.len() > 1 << 16 {
                w.write_all(&b)?;
                b.clear();
            }
        }
    }
    b.extend_from_slice(b"</DataArray>\n</Points>\n");
    for (tag, c) in [
        ("Verts", &verts),
        ("Lines", &lines),
        ("Strips", &Cells::default()),
        ("Polys", &polys),
    ] {
        b.extend_from_slice(format!("<{tag}>\n").as_bytes());
        b.extend_from_slice(b"<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        ints(&mut b, &c.connectivity);
        b.extend_from_slice(
            b"</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n",
        );
        ints(&mut b, &c.offsets);
        b.extend_from_slice(format!("</DataArray>\n</{tag}>\n").as_bytes());
        w.write_all(&b)?;
        b.clear();
    }
    b.extend_from_slice(b"</Piece>\n</PolyData>\n</VTKFile>\n");
    w.write_all(&b)?;
    Ok(())
}
