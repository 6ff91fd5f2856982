//! CRS text from `.prj` files (ESRI WKT1, OGC WKT1 or WKT2): kept verbatim, with a name
//! and an EPSG code extracted for messages and GOCAD CRS blocks. No reprojection yet.

use std::path::Path;

use super::error::{GisError, IoContext};

/// A coordinate reference system as read from a `.prj` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Crs {
    /// The WKT text, trimmed.
    pub wkt: String,
    /// The name of the outermost CRS (`PROJCS["name"`, `GEOGCS["name"`, WKT2
    /// `PROJCRS`/`GEOGCRS`/...), if found.
    pub name: Option<String>,
    /// The EPSG code of the outermost CRS (`AUTHORITY["EPSG","32611"]` or WKT2
    /// `ID["EPSG",32611]` directly inside it), if present.
    pub epsg: Option<u32>,
}

/// The root keywords that name a CRS.
const ROOTS: &[&str] = &[
    "PROJCS",
    "GEOGCS",
    "GEOCCS",
    "COMPD_CS",
    "VERT_CS",
    "LOCAL_CS",
    "PROJCRS",
    "GEOGCRS",
    "GEODCRS",
    "COMPOUNDCRS",
    "VERTCRS",
    "ENGCRS",
    "BOUNDCRS",
];

impl Crs {
    /// Parse WKT text (never fails: unknown text is kept with no name or code).
    pub fn from_wkt(wkt: &str) -> Crs {
        let wkt = wkt.trim().trim_start_matches('\u{feff}').to_string();
        let name = root_name(&wkt);
        let epsg = root_epsg(&wkt);
        Crs { wkt, name, epsg }
    }

    /// Read a `.prj` file.
    pub fn read_prj(path: &Path) -> Result<Crs, GisError> {
        let bytes = std::fs::read(path).at(path)?;
        Ok(Crs::from_wkt(&String::from_utf8_lossy(&bytes)))
    }

    /// The `.prj` beside a data file (`x.shp` -> `x.prj`), if there is one.
    pub fn beside(path: &Path) -> Result<Option<Crs>, GisError> {
        match super::shp::sidecar(path, "prj") {
            Some(p) => Crs::read_prj(&p).map(Some),
            None => Ok(None),
        }
    }

    /// A short label for messages: `name (EPSG:code)`, the name, `EPSG:code` or `unknown`.
    pub fn label(&self) -> String {
        match (&self.name, self.epsg) {
            (Some(n), Some(e)) => format!("{n} (EPSG:{e})"),
            (Some(n), None) => n.clone(),
            (None, Some(e)) => format!("EPSG:{e}"),
            (None, None) => "unknown".into(),
        }
    }
}

fn root_name(wkt: &str) -> Option<String> {
    let head = wkt.trim_start();
    let open = head.find(['[', '('])?;
    let kw = head[..open].trim().to_ascii_uppercase();
    if !ROOTS.contains(&kw.as_str()) {
        return None;
    }
    let rest = head[open + 1..].trim_start();
    let rest = rest.strip_prefix('"')?;
    let end = rest.find('"')?;
    Some(rest[..end].to_string())
}

/// The EPSG code of an AUTHORITY/ID node directly inside the root node.
fn root_epsg(wkt: &str) -> Option<u32> {
    let b = wkt.as_bytes();
    let mut depth = 0i32;
    let mut in_str = false;
    let mut start_of_token = 0usize;
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'"' => in_str = !in_str,
            _ if in_str => {}
            b'[' | b'(' => {
                if depth == 1 {
                    let kw = wkt[start_of_token..i].trim().to_ascii_uppercase();
                    if kw == "AUTHORITY" || kw == "ID" {
                        let inner = &wkt[i + 1..];
                        let close = inner.find([']', ')'])?;
                        let mut parts = inner[..close]
                            .split(',')
                            .map(|p| p.trim().trim_matches('"'));
                        if parts.next().is_some_and(|a| a.eq_ignore_ascii_case("EPSG")) {
                            if let Some(code) = parts.next().and_then(|c| c.parse::<u32>().ok()) {
                                return Some(code);
                            }
                        }
                    }
                }
                depth += 1;
                start_of_token = i + 1;
            }
            b']' | b')' => {
                depth -= 1;
                start_of_token = i + 1;
            }
            b',' => start_of_token = i + 1,
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crs_epsg_is_the_root_authority_not_an_inner_one() {
        let w = r#"PROJCS["WGS 84 / UTM zone 11N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433],AUTHORITY["EPSG","4326"]],PROJECTION["Transverse_Mercator"],UNIT["metre",1],AUTHORITY["EPSG","32611"]]"#;
        let c = Crs::from_wkt(w);
        assert_eq!(c.name.as_deref(), Some("WGS 84 / UTM zone 11N"));
        assert_eq!(c.epsg, Some(32611), "{w}");
        assert_eq!(c.label(), "WGS 84 / UTM zone 11N (EPSG:32611)");
    }

    #[test]
    fn crs_esri_wkt_without_authority() {
        let c = Crs::from_wkt(
            r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#,
        );
        assert_eq!((c.name.as_deref(), c.epsg), (Some("GCS_WGS_1984"), None));
    }

    #[test]
    fn crs_wkt2_id() {
        let c = Crs::from_wkt(
            r#"PROJCRS["ETRS89 / UTM zone 32N",BASEGEOGCRS["ETRS89",ID["EPSG",4258]],CONVERSION["UTM zone 32N",ID["EPSG",16032]],ID["EPSG",25832]]"#,
        );
        assert_eq!(
            (c.name.as_deref(), c.epsg),
            (Some("ETRS89 / UTM zone 32N"), Some(25832))
        );
    }

    #[test]
    fn crs_garbage_kept_without_name() {
        let c = Crs::from_wkt("  hello ");
        assert_eq!((c.wkt.as_str(), c.name, c.epsg), ("hello", None, None));
    }
}
