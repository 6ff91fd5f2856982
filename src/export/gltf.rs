//! glTF 2.0 binary (`.glb`): one node per object under a root node that carries the
//! local origin, float32 positions relative to it.
//!
//! UTM coordinates (7 significant digits before the decimal point) do not fit float32's
//! 24-bit mantissa, so positions are written relative to an origin (the centre of all
//! objects' bounding box, rounded to whole metres, unless given) and the origin is the
//! root node's `translation` (JSON numbers, full f64 precision) and is repeated in the
//! root node's and the scene's `extras`. glTF is y-up: glTF `(x, y, z)` = (east, up,
//! -north), so a viewer shows the model upright. See `formats/exports.md`.

use std::io::Write;

use glam::DVec3;
use serde_json::{json, Value};

use super::{check_indices, ExportError};
use crate::gocad::{Object, Property};

/// Options of the glTF writer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GlbOptions {
    /// Colour the vertices (`COLOR_0`) by this property (element size 1), through the
    /// viridis colour map over the property's range across all objects; vertices
    /// without a value are grey. Objects without the property get no colours.
    pub color_by: Option<String>,
    /// The local origin (x = east, y = north, z = up); by default the centre of the
    /// bounding box of all points, rounded to whole metres.
    pub origin: Option<DVec3>,
}

impl GlbOptions {
    /// Colour by a property.
    pub fn with_color_by(mut self, property: impl Into<String>) -> Self {
        self.color_by = Some(property.into());
        self
    }
    /// Use this local origin.
    pub fn with_origin(mut self, origin: DVec3) -> Self {
        self.origin = Some(origin);
        self
    }
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const MODE_POINTS: u32 = 0;
const MODE_LINES: u32 = 1;
const MODE_TRIANGLES: u32 = 4;

/// The viridis colour map at 0, 0.25, 0.5, 0.75 and 1 (sRGB, 0..1), interpolated
/// linearly between.
const VIRIDIS: [[f32; 3]; 5] = [
    [0.267, 0.005, 0.329],
    [0.230, 0.322, 0.546],
    [0.128, 0.567, 0.551],
    [0.369, 0.789, 0.383],
    [0.993, 0.906, 0.144],
];
const NO_VALUE_GREY: [f32; 3] = [0.5, 0.5, 0.5];

/// The viridis colour map (sRGB components 0..1) at `t` in 0..1 (clamped), linear
/// between five stops; used for `.glb` vertex colours and `georibbon render`.
pub fn viridis(t: f64) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = (t - k as f64) as f32;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
    ]
}

/// The binary buffer and the JSON arrays describing it.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": bytes.len(),
            "target": target,
        }));
        self.views.len() - 1
    }

    /// A float accessor of `count` elements of `width` components.
    fn floats(&mut self, values: &[f32], width: usize, min_max: bool) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        let kind = match width {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            _ => "VEC4",
        };
        let mut acc = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": values.len() / width,
            "type": kind,
        });
        if min_max {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for chunk in values.chunks(width) {
                for (k, &v) in chunk.iter().enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn indices(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, ELEMENT_ARRAY_BUFFER);
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": UNSIGNED_INT,
            "count": values.len(),
            "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }
}

/// The default origin: the centre of the points' bounding box, rounded to metres.
fn default_origin(objects: &[Object]) -> DVec3 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in objects.iter().flat_map(|o| o.points()) {
        if p.is_finite() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    if lo.x > hi.x {
        return DVec3::ZERO;
    }
    ((lo + hi) * 0.5).round()
}

/// A glTF-safe application attribute name: `_` + upper-case ASCII letters, digits and
/// `_`.
fn attribute_name(name: &str) -> String {
    let body: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    format!("_{}", if body.is_empty() { "PROPERTY" } else { &body })
}

/// The value range of property `name` (element size 1) over all objects, ignoring
/// no-data values and non-finite ones.
pub fn property_range(objects: &[Object], name: &str) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for o in objects {
        if let Some(p) = find_scalar(o, name) {
            for v in p.values.iter().copied().filter(|v| usable(p, *v)) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo <= hi).then_some((lo, hi))
}

fn find_scalar<'a>(o: &'a Object, name: &str) -> Option<&'a Property> {
    o.properties()
        .iter()
        .find(|p| p.name == name && p.esize == 1)
}

/// Whether `v` is a value of `p`: finite and not its no-data value.
pub fn usable(p: &Property, v: f64) -> bool {
    v.is_finite() && p.no_data.is_none_or(|nd| v != nd)
}

/// Write binary glTF 2.0 (see the module docs): per object a mesh of one primitive —
/// triangles (TSurf), lines (PLine segments) or points (VSet, or an object without
/// elements) — with `POSITION` (float32, relative to the origin), `COLOR_0` when
/// [`GlbOptions::color_by`] names one of its properties, and each property of element
/// size 1 to 4 as an application attribute `_NAME` (float32; a missing value is the
/// property's no-data value, -99999 when it has none). Objects without vertices are
/// left out.
pub fn write_glb<W: Write>(
    w: &mut W,
    objects: &[Object],
    opts: &GlbOptions,
) -> Result<(), ExportError> {
    for o in objects {
        check_indices(o)?;
    }
    let origin = opts.origin.unwrap_or_else(|| default_origin(objects));
    let range = opts
        .color_by
        .as_deref()
        .and_then(|n| property_range(objects, n));
    let mut b = Builder::default();
    let mut meshes = Vec::new();
    let mut nodes = vec![Value::Null];
    let mut children = Vec::new();
    for o in objects {
        let pts = o.points();
        if pts.is_empty() {
            continue;
        }
        let mut pos = Vec::with_capacity(pts.len() * 3);
        for p in pts {
            let d = *p - origin;
            pos.extend_from_slice(&[d.x as f32, d.z as f32, (-d.y) as f32]);
        }
        if pos.iter().any(|v| !v.is_finite()) {
            return Err(ExportError::Invalid {
                object: o.name().to_string(),
                message: "a vertex is not finite, or too far from the origin for float32".into(),
            });
        }
        let mut attributes = serde_json::Map::new();
        attributes.insert("POSITION".into(), json!(b.floats(&pos, 3, true)));
        if let (Some(name), Some((lo, hi))) = (opts.color_by.as_deref(), range) {
            if let Some(p) = find_scalar(o, name) {
                let span = if hi > lo { hi - lo } else { 1.0 };
                let mut col = Vec::with_capacity(pts.len() * 3);
                for i in 0..pts.len() {
                    let c = match p.values.get(i) {
                        Some(&v) if usable(p, v) => viridis((v - lo) / span),
                        _ => NO_VALUE_GREY,
                    };
                    col.extend_from_slice(&c);
                }
                attributes.insert("COLOR_0".into(), json!(b.floats(&col, 3, false)));
            }
        }
        for p in o.properties() {
            if !(1..=4).contains(&p.esize) {
                continue;
            }
            let nd = p.no_data.unwrap_or(-99999.0);
            let vals: Vec<f32> = (0..pts.len() * p.esize)
                .map(|k| match p.values.get(k) {
                    Some(v) if v.is_finite() => *v as f32,
                    _ => nd as f32,
                })
                .collect();
            let mut key = attribute_name(&p.name);
            while attributes.contains_key(&key) {
                key.push('_');
            }
            attributes.insert(key, json!(b.floats(&vals, p.esize, false)));
        }
        let mut primitive = json!({ "attributes": attributes });
        let elements: Vec<u32> = match o {
            Object::TSurf(t) => t
                .parts
                .iter()
                .flat_map(|k| &k.triangles)
                .flatten()
                .map(|&i| i as u32)
                .collect(),
            Object::PLine(l) => l
                .parts
                .iter()
                .flat_map(|k| &k.segments)
                .flatten()
                .map(|&i| i as u32)
                .collect(),
            Object::VSet(_) => Vec::new(),
        };
        if pts.len() > u32::MAX as usize {
            return Err(ExportError::Invalid {
                object: o.name().to_string(),
                message: format!("{} vertices do not fit glTF's 32-bit indices", pts.len()),
            });
        }
        if elements.is_empty() {
            primitive["mode"] = json!(MODE_POINTS);
        } else {
            primitive["indices"] = json!(b.indices(&elements));
            primitive["mode"] = json!(match o {
                Object::TSurf(_) => MODE_TRIANGLES,
                _ => MODE_LINES,
            });
        }
        meshes.push(json!({ "name": o.name(), "primitives": [primitive] }));
        nodes.push(json!({ "name": o.name(), "mesh": meshes.len() - 1 }));
        children.push(nodes.len() - 1);
    }
    let crs = objects.iter().find_map(Object::crs).map(|c| c.name.clone());
    let extras = json!({
        "georibbon_origin": [origin.x, origin.y, origin.z],
        "georibbon_axes": "glTF x = east, y = up, z = -north; origin in x = east, y = north, z = up",
        "crs": crs,
    });
    let mut root = json!({
        "name": "georibbon",
        "translation": [origin.x, origin.z, -origin.y],
        "extras": extras,
    });
    if !children.is_empty() {
        root["children"] = json!(children);
    }
    nodes[0] = root;
    while b.bin.len() % 4 != 0 {
        b.bin.push(0);
    }
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": concat!("georibbon ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "name": "georibbon", "nodes": [0], "extras": extras }],
        "nodes": nodes,
    });
    if !meshes.is_empty() {
        doc["meshes"] = json!(meshes);
        doc["accessors"] = json!(b.accessors);
        doc["bufferViews"] = json!(b.views);
        doc["buffers"] = json!([{ "byteLength": b.bin.len() }]);
    }
    let mut text = serde_json::to_vec(&doc).map_err(|e| ExportError::Invalid {
        object: "(glTF document)".into(),
        message: e.to_string(),
    })?;
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let bin_chunk = if meshes.is_empty() {
        0
    } else {
        8 + b.bin.len()
    };
    let total = 12 + 8 + text.len() + bin_chunk;
    let total = u32::try_from(total).map_err(|_| ExportError::Invalid {
        object: "(glTF document)".into(),
        message: format!("{total} bytes exceed the 4 GiB a .glb can hold"),
    })?;
    w.write_all(b"glTF")?;
    w.write_all(&2u32.to_le_bytes())?;
    w.write_all(&total.to_le_bytes())?;
    w.write_all(&(text.len() as u32).to_le_bytes())?;
    w.write_all(b"JSON")?;
    w.write_all(&text)?;
    if !meshes.is_empty() {
        w.write_all(&(b.bin.len() as u32).to_le_bytes())?;
        w.write_all(b"BIN\0")?;
        w.write_all(&b.bin)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gocad::TSurf;

    #[test]
    fn viridis_ends_and_middle() {
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        for (t, want) in [
            (0.0, 0),
            (0.25, 1),
            (0.5, 2),
            (0.75, 3),
            (1.0, 4),
            (-3.0, 0),
            (7.0, 4),
        ] {
            assert!(
                close(viridis(t), VIRIDIS[want]),
                "viridis({t}) = {:?}",
                viridis(t)
            );
        }
    }

    #[test]
    fn attribute_names_are_gltf_safe() {
        assert_eq!(attribute_name("dip"), "_DIP");
        assert_eq!(attribute_name(" dip azimuth"), "_DIP_AZIMUTH");
        assert_eq!(attribute_name(""), "_PROPERTY");
    }

    #[test]
    fn origin_is_the_rounded_box_centre() {
        let ts = TSurf::from_triangles(
            "t",
            vec![
                DVec3::new(500000.2, 4100000.0, 10.0),
                DVec3::new(500011.0, 4100003.0, 20.4),
                DVec3::new(500000.0, 4100010.0, 15.0),
            ],
            vec![[0, 1, 2]],
        );
        let o = default_origin(&[Object::TSurf(ts)]);
        assert_eq!(o, DVec3::new(500006.0, 4100005.0, 15.0));
    }
}
