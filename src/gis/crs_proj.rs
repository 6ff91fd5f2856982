//! Coordinate transformations through the PROJ library (the `proj` cargo feature).
//!
//! The same transformations as the pure-Rust default, plus what only PROJ does: datum
//! grids found in the PROJ data directory, WKT-only definitions, the full EPSG database
//! of the installed `proj.db`. Coordinates are always (east, north) / (longitude, latitude)
//! in degrees for geographic CRSs, whatever the official axis order of the CRS
//! (PROJ's `proj_normalize_for_visualization`).
//!
//! PROJ reads `proj.db` and grids from its compiled-in data directory (`/usr/share/proj`
//! for Debian's `libproj-dev`) unless `PROJ_DATA` (PROJ >= 9.1; `PROJ_LIB` before) points
//! elsewhere; a directory from another PROJ version (e.g. a Python environment's) can make
//! every definition fail with a `proj.db` layout error. Network grid downloads stay off
//! unless the user turns them on (`PROJ_NETWORK=ON` or `proj.ini`), so results do not
//! depend on a connection by default.
//!
//! This file uses only the `proj` crate (no `super::`), so the integration test
//! `tests/gis_proj.rs` includes it as a module of its own.

use proj::{Proj, ProjBuilder, ProjCreateError};

/// A transformation between two CRSs built by PROJ (`proj_create_crs_to_crs`, then
/// normalised to (east, north) / (longitude, latitude) axis order).
pub(crate) struct ProjTransform {
    proj: Proj,
    /// Short labels of the source and target CRSs, for messages.
    from: String,
    to: String,
}

impl std::fmt::Debug for ProjTransform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProjTransform")
            .field("from", &self.from)
            .field("to", &self.to)
            .finish_non_exhaustive()
    }
}

impl ProjTransform {
    /// The transformation from `from` to `to`; each is `EPSG:n` (or another `AUTH:code`),
    /// WKT (ESRI WKT1, OGC WKT1 or WKT2) or a PROJ string (`+proj=...`; `+type=crs` is
    /// added when missing). The error names both CRSs and gives PROJ's reason.
    pub(crate) fn new(from: &str, to: &str) -> Result<ProjTransform, String> {
        let (from_label, to_label) = (label(from), label(to));
        let (from_def, to_def) = (definition(from), definition(to));
        match Proj::new_known_crs(&from_def, &to_def, None) {
            Ok(proj) => Ok(ProjTransform {
                proj,
                from: from_label,
                to: to_label,
            }),
            Err(e) => {
                // Say which definition PROJ cannot read, when it is one of them.
                let bad: Vec<String> = [
                    ("source", &from_def, &from_label),
                    ("target", &to_def, &to_label),
                ]
                .into_iter()
                .filter_map(|(which, def, lab)| {
                    Proj::new(def).err().map(|e| {
                        format!(
                            "the {which} CRS {lab} is not understood: {} (PROJ: {})",
                            kind(def),
                            reason(&e)
                        )
                    })
                })
                .collect();
                let why = if bad.is_empty() {
                    reason(&e)
                } else {
                    bad.join("; ")
                };
                Err(format!(
                    "PROJ cannot transform from {from_label} to {to_label}: {why}"
                ))
            }
        }
    }

    /// Transform one point: (east, north) or (longitude, latitude) in degrees.
    pub(crate) fn apply(&self, x: f64, y: f64) -> Result<(f64, f64), String> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(self.point_error(x, y, "the coordinates are not finite numbers"));
        }
        let (u, v) = self
            .proj
            .convert((x, y))
            .map_err(|e| self.point_error(x, y, &e.to_string()))?;
        if u.is_finite() && v.is_finite() {
            Ok((u, v))
        } else {
            Err(self.point_error(x, y, "PROJ returned no finite result"))
        }
    }

    /// Transform points in place. On error the slice is left unchanged and the message
    /// names the first point (0-based) that cannot be transformed.
    pub(crate) fn apply_many(&self, pts: &mut [(f64, f64)]) -> Result<(), String> {
        if pts.is_empty() {
            return Ok(());
        }
        let mut out = pts.to_vec();
        let ok = pts.iter().all(|&(x, y)| x.is_finite() && y.is_finite())
            && self.proj.convert_array(&mut out).is_ok()
            && out.iter().all(|&(u, v)| u.is_finite() && v.is_finite());
        if !ok {
            // Find the culprit one point at a time, for the message.
            for (i, &(x, y)) in pts.iter().enumerate() {
                self.apply(x, y).map_err(|e| format!("point {i}: {e}"))?;
            }
            return Err(format!(
                "PROJ cannot transform {} points from {} to {} together, though each one alone transforms",
                pts.len(),
                self.from,
                self.to
            ));
        }
        pts.copy_from_slice(&out);
        Ok(())
    }

    fn point_error(&self, x: f64, y: f64, why: &str) -> String {
        format!(
            "PROJ cannot transform ({x}, {y}) from {} to {}: {why}",
            self.from, self.to
        )
    }
}

/// The definition as given to PROJ: a PROJ string gets `+type=crs` so that it names a CRS
/// rather than an operation.
fn definition(def: &str) -> String {
    let t = def.trim().trim_start_matches('\u{feff}');
    if t.starts_with('+') && !t.split_whitespace().any(|w| w == "+type=crs") {
        format!("{t} +type=crs")
    } else {
        t.to_string()
    }
}

/// A short label for messages: the name of a WKT CRS, else the definition itself (cut to
/// 80 characters).
fn label(def: &str) -> String {
    let t = def.trim().trim_start_matches('\u{feff}');
    if let Some(name) = wkt_name(t) {
        return format!("\"{name}\" (WKT)");
    }
    if t.is_empty() {
        return "(empty definition)".to_string();
    }
    if t.chars().count() > 80 {
        let head: String = t.chars().take(77).collect();
        format!("\"{head}...\"")
    } else {
        format!("\"{t}\"")
    }
}

/// The name of a WKT's outermost object: `KEYWORD["name"` or `KEYWORD("name"`.
fn wkt_name(t: &str) -> Option<&str> {
    let open = t.find(['[', '('])?;
    let kw = t[..open].trim();
    if kw.is_empty() || !kw.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') {
        return None;
    }
    let rest = t[open + 1..].trim_start().strip_prefix('"')?;
    let end = rest.find('"')?;
    Some(&rest[..end])
}

/// What a definition PROJ rejects was taken to be; PROJ's own error numbers are vague
/// ("Unknown error (code 4096)" for an unknown EPSG code) and its detailed reason only goes
/// to its log on stderr.
fn kind(def: &str) -> String {
    let t = def.trim();
    let kind = if t.is_empty() {
        "the definition is empty"
    } else if t.starts_with('+') {
        "not a valid PROJ string"
    } else if wkt_name(t).is_some() || t.contains('[') {
        "not valid WKT (ESRI or OGC) or not a CRS PROJ knows"
    } else if let Some((auth, code)) = t.split_once(':') {
        if !auth.is_empty()
            && auth.bytes().all(|b| b.is_ascii_alphabetic())
            && !code.is_empty()
            && code.bytes().all(|b| b.is_ascii_alphanumeric())
        {
            return format!(
                "no CRS with this code in PROJ's database, or no readable proj.db (PROJ searches {}; \
                 PROJ_DATA or PROJ_LIB overrides)",
                search_path()
            );
        } else {
            "neither AUTHORITY:code, WKT nor a PROJ string"
        }
    } else {
        "neither AUTHORITY:code, WKT nor a PROJ string"
    };
    kind.to_string()
}

/// PROJ's resource search path (where it looks for proj.db and grids), for messages.
fn search_path() -> String {
    match ProjBuilder::new().lib_info() {
        Ok(info) if !info.searchpath.is_empty() => info.searchpath,
        _ => "(unknown)".to_string(),
    }
}

fn reason(e: &ProjCreateError) -> String {
    match e {
        ProjCreateError::ArgumentNulError(_) => "the definition contains a NUL character".into(),
        ProjCreateError::ProjError(m) => m.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wgs84_to_mga50_axis_order_is_lon_lat() {
        // EPSG:4326 is officially (lat, lon); the transform must take (lon, lat). A point
        // on the zone-50 central meridian (117 E) maps to the false easting 500000 m.
        let t = ProjTransform::new("EPSG:4326", "EPSG:28350").expect("EPSG:4326 -> EPSG:28350");
        let (e, n) = t.apply(117.0, -30.0).unwrap();
        assert!((e - 500_000.0).abs() < 1e-6, "(117, -30) -> e = {e}");
        assert!(n > 6_600_000.0 && n < 6_700_000.0, "(117, -30) -> n = {n}");
    }

    #[test]
    fn proj_string_without_type_crs_is_a_crs() {
        let a = ProjTransform::new(
            "+proj=longlat +ellps=GRS80 +no_defs",
            "+proj=utm +zone=50 +south +ellps=GRS80",
        )
        .expect("PROJ strings");
        let b = ProjTransform::new("EPSG:4283", "EPSG:28350").unwrap();
        let (pa, pb) = (
            a.apply(116.5, -31.5).unwrap(),
            b.apply(116.5, -31.5).unwrap(),
        );
        assert!(
            (pa.0 - pb.0).abs() < 1e-6 && (pa.1 - pb.1).abs() < 1e-6,
            "PROJ strings {pa:?} vs EPSG:4283 -> 28350 {pb:?}"
        );
    }

    #[test]
    fn labels_name_wkt_and_cut_long_text() {
        assert_eq!(
            label(r#"PROJCS["GDA_1994_MGA_Zone_50",GEOGCS["GCS_GDA_1994"]]"#),
            "\"GDA_1994_MGA_Zone_50\" (WKT)"
        );
        assert_eq!(label(" EPSG:28350 "), "\"EPSG:28350\"");
        let long = format!("+proj=tmerc {}", "+x_0=0 ".repeat(30));
        assert_eq!(label(&long).chars().count(), 82, "{}", label(&long));
        assert_eq!(
            definition("+proj=utm +zone=50"),
            "+proj=utm +zone=50 +type=crs"
        );
        assert_eq!(definition("+proj=utm +type=crs"), "+proj=utm +type=crs");
        assert_eq!(definition("EPSG:4326"), "EPSG:4326");
    }

    #[test]
    fn non_finite_input_is_an_error_and_leaves_points_unchanged() {
        let t = ProjTransform::new("EPSG:4326", "EPSG:3857").unwrap();
        let e = t.apply(f64::NAN, 0.0).unwrap_err();
        assert!(
            e.contains("EPSG:4326") && e.contains("EPSG:3857") && e.contains("NaN"),
            "{e}"
        );
        let mut pts = [(10.0, 20.0), (f64::INFINITY, 1.0)];
        let e = t.apply_many(&mut pts).unwrap_err();
        assert!(e.starts_with("point 1:"), "{e}");
        assert_eq!(pts[0], (10.0, 20.0), "slice changed on error");
    }
}
