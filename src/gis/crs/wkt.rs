//! A small WKT reader: the bracket tree of ESRI WKT, OGC WKT1 and WKT2 (ISO 19162), and
//! its reading into a [`CrsDef`]. Written here because `proj4wkt` 0.1 reads OGC WKT1 and
//! WKT2 but not the ESRI spellings (`D_` datums, `GCS_`, ESRI method and parameter
//! names, parameters in the projected unit) that nearly every `.prj` uses.

use super::def::{unit_by_name, AxisOrder, CrsDef, CrsKind, Ellipsoid, Projection, DEGREE};

/// One value inside a WKT node.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Val {
    /// A quoted string.
    Str(String),
    /// A number.
    Num(f64),
    /// A bare word (WKT1 axis directions `NORTH`, WKT2 enumerations `east`).
    Word(String),
    /// A nested node.
    Node(Node),
}

/// A WKT node: `KEYWORD[value, ...]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Node {
    /// The keyword, upper case.
    pub kw: String,
    /// Its values.
    pub args: Vec<Val>,
}

impl Node {
    fn name(&self) -> Option<&str> {
        match self.args.first() {
            Some(Val::Str(s)) => Some(s),
            _ => None,
        }
    }
    fn num(&self, i: usize) -> Option<f64> {
        match self.args.get(i) {
            Some(Val::Num(v)) => Some(*v),
            _ => None,
        }
    }
    fn children(&self) -> impl Iterator<Item = &Node> {
        self.args.iter().filter_map(|a| match a {
            Val::Node(n) => Some(n),
            _ => None,
        })
    }
    fn child(&self, kws: &[&str]) -> Option<&Node> {
        self.children().find(|n| kws.contains(&n.kw.as_str()))
    }
    fn all<'a>(&'a self, kws: &'a [&str]) -> impl Iterator<Item = &'a Node> + 'a {
        self.children()
            .filter(move |n| kws.contains(&n.kw.as_str()))
    }
    fn find_deep(&self, kws: &[&str]) -> Option<&Node> {
        if let Some(n) = self.child(kws) {
            return Some(n);
        }
        self.children().find_map(|c| c.find_deep(kws))
    }
}

/// Parse WKT text into its node tree.
pub(crate) fn parse(text: &str) -> Result<Node, String> {
    let mut p = Parser {
        b: text.as_bytes(),
        i: 0,
    };
    p.ws();
    let n = p.node()?;
    p.ws();
    if p.i < p.b.len() {
        return Err(format!(
            "unexpected text after the closing bracket at byte {}",
            p.i
        ));
    }
    Ok(n)
}

struct Parser<'a> {
    b: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.b.len() && self.b[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn word(&mut self) -> String {
        let s = self.i;
        while self.i < self.b.len()
            && (self.b[self.i].is_ascii_alphanumeric() || self.b[self.i] == b'_')
        {
            self.i += 1;
        }
        String::from_utf8_lossy(&self.b[s..self.i]).into_owned()
    }
    fn node(&mut self) -> Result<Node, String> {
        let kw = self.word();
        if kw.is_empty() {
            return Err(format!("expected a WKT keyword at byte {}", self.i));
        }
        self.ws();
        let close = match self.b.get(self.i) {
            Some(b'[') => b']',
            Some(b'(') => b')',
            _ => return Err(format!("expected '[' after {kw} at byte {}", self.i)),
        };
        self.i += 1;
        let mut args = Vec::new();
        loop {
            self.ws();
            match self.b.get(self.i) {
                None => return Err(format!("{kw}[ is never closed")),
                Some(&c) if c == close && args.is_empty() => {
                    self.i += 1;
                    break;
                }
                _ => {}
            }
            args.push(self.value()?);
            self.ws();
            match self.b.get(self.i) {
                Some(b',') => self.i += 1,
                Some(&c) if c == close => {
                    self.i += 1;
                    break;
                }
                None => return Err(format!("{kw}[ is never closed")),
                Some(&c) => {
                    return Err(format!(
                        "expected ',' or '{}' in {kw}[ at byte {}, found '{}'",
                        close as char, self.i, c as char
                    ))
                }
            }
        }
        Ok(Node {
            kw: kw.to_ascii_uppercase(),
            args,
        })
    }
    fn value(&mut self) -> Result<Val, String> {
        match self.b.get(self.i) {
            Some(b'"') => {
                self.i += 1;
                let mut s = Vec::new();
                loop {
                    match self.b.get(self.i) {
                        None => return Err("a quoted string is never closed".into()),
                        Some(b'"') if self.b.get(self.i + 1) == Some(&b'"') => {
                            s.push(b'"');
                            self.i += 2;
                        }
                        Some(b'"') => {
                            self.i += 1;
                            break;
                        }
                        Some(&c) => {
                            s.push(c);
                            self.i += 1;
                        }
                    }
                }
                Ok(Val::Str(String::from_utf8_lossy(&s).into_owned()))
            }
            Some(c) if c.is_ascii_digit() || *c == b'-' || *c == b'+' || *c == b'.' => {
                let s = self.i;
                while self.i < self.b.len()
                    && matches!(
                        self.b[self.i],
                        b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E'
                    )
                {
                    self.i += 1;
                }
                let t = String::from_utf8_lossy(&self.b[s..self.i]).into_owned();
                t.parse::<f64>()
                    .map(Val::Num)
                    .map_err(|_| format!("{t:?} is not a number"))
            }
            Some(c) if c.is_ascii_alphabetic() => {
                let save = self.i;
                let w = self.word();
                self.ws();
                if matches!(self.b.get(self.i), Some(b'[') | Some(b'(')) {
                    self.i = save;
                    Ok(Val::Node(self.node()?))
                } else {
                    Ok(Val::Word(w))
                }
            }
            Some(c) => Err(format!("unexpected '{}' at byte {}", *c as char, self.i)),
            None => Err("the text ends inside a node".into()),
        }
    }
}

fn norm(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect::<String>()
        .to_ascii_lowercase()
}

/// The PROJ method of an OGC, ESRI or EPSG (WKT2) projection name.
fn method_of(name: &str) -> Option<&'static str> {
    let n = norm(name);
    Some(match n.as_str() {
        "transversemercator" | "gausskruger" | "gaussschreibertransversemercator" => "tmerc",
        "mercator" | "mercator1sp" | "mercator2sp" | "mercatorvarianta" | "mercatorvariantb" => {
            "merc"
        }
        "popularvisualisationpseudomercator" | "mercatorauxiliarysphere" | "pseudomercator" => {
            "webmerc"
        }
        "lambertconformalconic"
        | "lambertconformalconic1sp"
        | "lambertconformalconic2sp"
        | "lambertconicconformal1sp"
        | "lambertconicconformal2sp" => "lcc",
        "albers" | "albersconicequalarea" | "albersequalarea" => "aea",
        "lambertazimuthalequalarea" => "laea",
        "polarstereographic"
        | "polarstereographicvarianta"
        | "polarstereographicvariantb"
        | "stereographic" => "stere",
        "obliquestereographic" | "doublestereographic" => "sterea",
        "cassinisoldner" | "cassini" => "cass",
        "equirectangular" | "equidistantcylindrical" | "platecarree" => "eqc",
        "newzealandmapgrid" => "nzmg",
        "polyconic" | "americanpolyconic" => "poly",
        "hotineobliquemercator"
        | "hotineobliquemercatorvarianta"
        | "hotineobliquemercatorvariantb"
        | "hotineobliquemercatorazimuthcenter"
        | "obliquemercator" => "omerc",
        "swissobliquemercator" | "swissobliquecylindrical" => "somerc",
        _ => return None,
    })
}

/// The PROJ key of a projection parameter name, for a method.
fn param_of(method: &str, name: &str) -> Option<&'static str> {
    let n = norm(name);
    Some(match n.as_str() {
        "latitudeoforigin"
        | "latitudeofnaturalorigin"
        | "latitudeofcenter"
        | "latitudeofcentre"
        | "latitudeoffalseorigin"
        | "latitudeofprojectioncentre"
        | "latitudeofprojectioncenter" => "lat_0",
        "longitudeofcenter"
        | "longitudeofcentre"
        | "longitudeofprojectioncentre"
        | "longitudeofprojectioncenter"
            if method == "omerc" =>
        {
            "lonc"
        }
        "centralmeridian"
        | "longitudeoforigin"
        | "longitudeofnaturalorigin"
        | "longitudeofcenter"
        | "longitudeofcentre"
        | "longitudeoffalseorigin"
        | "longitudeofprojectioncentre"
        | "longitudeofprojectioncenter" => "lon_0",
        "scalefactor" | "scalefactoratnaturalorigin" | "scalefactoroninitialline" => "k_0",
        "falseeasting" | "eastingatfalseorigin" | "eastingatprojectioncentre" => "x_0",
        "falsenorthing" | "northingatfalseorigin" | "northingatprojectioncentre" => "y_0",
        "standardparallel1" if method == "merc" => "lat_ts",
        "standardparallel1" | "latitudeof1ststandardparallel" => "lat_1",
        "standardparallel2" | "latitudeof2ndstandardparallel" => "lat_2",
        "latitudeofstandardparallel" | "standardparallel" => "lat_ts",
        "azimuth" | "azimuthofinitialline" => "alpha",
        "rectifiedgridangle" | "anglefromrectifiedtoskewgrid" => "gamma",
        _ => return None,
    })
}

/// Parameters that are lengths (converted to metres); the others are angles or scales.
fn is_length(key: &str) -> bool {
    matches!(key, "x_0" | "y_0")
}

/// A unit node's factor (`UNIT["metre",1]`, `LENGTHUNIT[...]`, `ANGLEUNIT[...]`).
fn unit_factor(n: &Node) -> Option<f64> {
    n.num(1)
        .filter(|v| *v > 0.0)
        .or_else(|| n.name().and_then(unit_by_name))
}

fn axis_order(axes: &[&Node]) -> AxisOrder {
    let dir = |n: &Node| {
        n.args.iter().find_map(|a| match a {
            Val::Word(w) => Some(w.to_ascii_lowercase()),
            _ => None,
        })
    };
    match axes.first().and_then(|a| dir(a)) {
        Some(d) if d == "north" || d == "south" => AxisOrder::NorthEast,
        _ => AxisOrder::EastNorth,
    }
}

const GEOG_KWS: &[&str] = &[
    "GEOGCS",
    "GEOGCRS",
    "GEODCRS",
    "GEOGRAPHICCRS",
    "GEODETICCRS",
    "BASEGEOGCRS",
    "BASEGEODCRS",
];
const PROJ_KWS: &[&str] = &["PROJCS", "PROJCRS", "PROJECTEDCRS"];

/// Read a WKT node tree into a definition.
pub(crate) fn to_def(root: &Node) -> Result<CrsDef, String> {
    match root.kw.as_str() {
        "COMPD_CS" | "COMPOUNDCRS" => {
            let h = root
                .children()
                .find(|c| PROJ_KWS.contains(&c.kw.as_str()) || GEOG_KWS.contains(&c.kw.as_str()))
                .ok_or("a compound CRS with no horizontal (projected or geographic) part")?;
            to_def(h)
        }
        "BOUNDCRS" => {
            let src = root
                .child(&["SOURCECRS"])
                .and_then(|s| s.children().next())
                .ok_or("BOUNDCRS without SOURCECRS")?;
            let mut w = to_def(src)?;
            if let Some(t) = root.child(&["ABRIDGEDTRANSFORMATION"]) {
                if let Some(v) = helmert(t) {
                    w.towgs84 = Some(v);
                }
            }
            Ok(w)
        }
        k if PROJ_KWS.contains(&k) => projected(root),
        k if GEOG_KWS.contains(&k) => geographic(root),
        "GEOCCS" => Err("a geocentric (x, y, z) CRS is not a map CRS".into()),
        "LOCAL_CS" | "ENGCRS" | "ENGINEERINGCRS" => {
            Err("a local (engineering) CRS has no datum or projection to transform".into())
        }
        "VERT_CS" | "VERTCRS" | "VERTICALCRS" => {
            Err("a vertical CRS alone has no horizontal coordinates".into())
        }
        other => Err(format!("{other}[ is not a CRS keyword")),
    }
}

/// TOWGS84 from a WKT2 abridged (Helmert) transformation's parameters.
fn helmert(t: &Node) -> Option<[f64; 7]> {
    let mut v = [0.0; 7];
    let mut any = false;
    for p in t.all(&["PARAMETER"]) {
        let i = match norm(p.name()?).as_str() {
            "xaxistranslation" => 0,
            "yaxistranslation" => 1,
            "zaxistranslation" => 2,
            "xaxisrotation" => 3,
            "yaxisrotation" => 4,
            "zaxisrotation" => 5,
            "scaledifference" => 6,
            _ => continue,
        };
        v[i] = p.num(1)?;
        any = true;
    }
    any.then_some(v)
}

fn geographic(g: &Node) -> Result<CrsDef, String> {
    let datum = g
        .child(&["DATUM", "GEODETICDATUM", "TRF", "ENSEMBLE"])
        .ok_or_else(|| format!("{}[ has no DATUM", g.kw))?;
    let sph = datum
        .child(&["SPHEROID", "ELLIPSOID"])
        .or_else(|| g.child(&["ELLIPSOID", "SPHEROID"]))
        .ok_or("DATUM has no SPHEROID/ELLIPSOID")?;
    let mut a = sph.num(1).ok_or("SPHEROID without a semi-major axis")?;
    let rf = sph.num(2).ok_or("SPHEROID without an inverse flattening")?;
    if let Some(u) = sph.child(&["LENGTHUNIT", "UNIT"]).and_then(unit_factor) {
        a *= u;
    }
    if !(a.is_finite() && a > 0.0 && rf.is_finite() && rf >= 0.0) {
        return Err(format!("SPHEROID[{a}, {rf}] is not an ellipsoid"));
    }
    if matches!(g.child(&["CS"]).and_then(|c| c.args.first()), Some(Val::Word(w)) if w.eq_ignore_ascii_case("cartesian"))
    {
        return Err("a geocentric (x, y, z) CRS is not a map CRS".into());
    }
    let mut def = CrsDef::geographic(Ellipsoid { a, rf }, None);
    def.datum = datum.name().map(str::to_string);
    if let Some(t) = datum.child(&["TOWGS84"]) {
        let v: Vec<f64> = t
            .args
            .iter()
            .filter_map(|x| match x {
                Val::Num(v) => Some(*v),
                _ => None,
            })
            .collect();
        def.towgs84 = super::def::parse_towgs84(
            &v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    let angle = g
        .child(&["UNIT", "ANGLEUNIT"])
        .or_else(|| g.child(&["CS"]).and_then(|c| c.child(&["ANGLEUNIT"])))
        .or_else(|| g.all(&["AXIS"]).find_map(|a| a.child(&["ANGLEUNIT"])))
        .and_then(unit_factor)
        .unwrap_or(DEGREE);
    def.angular_unit = angle;
    if let Some(pm) = g.child(&["PRIMEM", "PRIMEMERIDIAN"]) {
        let v = pm.num(1).unwrap_or(0.0);
        // WKT2 gives the prime meridian its own unit; WKT1 writers (GDAL, ESRI) write
        // degrees.
        def.prime_meridian = match pm.child(&["ANGLEUNIT", "UNIT"]).and_then(unit_factor) {
            Some(u) => v * u / DEGREE,
            None => v,
        };
    }
    let axes: Vec<&Node> = g.all(&["AXIS"]).collect();
    def.axis = axis_order(&axes);
    Ok(def)
}

fn projected(p: &Node) -> Result<CrsDef, String> {
    // GDAL writes `EXTENSION["PROJ4","..."]` where WKT1 cannot say what PROJ does
    // (EPSG:3857's spherical Mercator): the PROJ string is the definition.
    if let Some(ext) = p.child(&["EXTENSION"]) {
        if let (Some(n), Some(Val::Str(proj))) = (ext.name(), ext.args.get(1)) {
            if n.eq_ignore_ascii_case("PROJ4") {
                return super::def::parse_proj4(proj).map_err(|e| e.to_string());
            }
        }
    }
    let g = p
        .child(GEOG_KWS)
        .ok_or_else(|| format!("{}[ has no GEOGCS/BASEGEOGCRS", p.kw))?;
    let mut def = geographic(g)?;
    def.kind = CrsKind::Projected;
    def.angular_unit = DEGREE;
    let wkt2 = p.kw != "PROJCS";
    // Linear unit: WKT1 UNIT directly inside PROJCS; WKT2 LENGTHUNIT at the end, in
    // CS or in each AXIS.
    let unit = p
        .child(&["UNIT", "LENGTHUNIT"])
        .or_else(|| p.child(&["CS"]).and_then(|c| c.child(&["LENGTHUNIT"])))
        .or_else(|| {
            p.all(&["AXIS"])
                .find_map(|a| a.child(&["LENGTHUNIT", "UNIT"]))
        })
        .and_then(unit_factor)
        .unwrap_or(1.0);
    def.linear_unit = unit;
    let (method_name, params_parent) = if wkt2 {
        let conv = p
            .child(&["CONVERSION", "DERIVINGCONVERSION"])
            .ok_or("PROJCRS[ has no CONVERSION")?;
        let m = conv
            .child(&["METHOD", "PROJECTION"])
            .and_then(Node::name)
            .ok_or("CONVERSION[ has no METHOD")?;
        (m.to_string(), conv)
    } else {
        let m = p
            .child(&["PROJECTION"])
            .and_then(Node::name)
            .ok_or("PROJCS[ has no PROJECTION")?;
        (m.to_string(), p)
    };
    let method = method_of(&method_name)
        .ok_or_else(|| format!("projection method {method_name:?} is not known to georibbon"))?;
    let mut proj = Projection {
        method: method.to_string(),
        params: Vec::new(),
    };
    for par in params_parent.all(&["PARAMETER"]) {
        let Some(name) = par.name() else { continue };
        let Some(v) = par.num(1) else {
            return Err(format!("PARAMETER[{name:?}] has no number"));
        };
        let Some(key) = param_of(method, name) else {
            let n = norm(name);
            if n == "auxiliaryspheretype" || n.starts_with("option") {
                continue;
            }
            return Err(format!(
                "parameter {name:?} of {method_name:?} is not known to georibbon"
            ));
        };
        let value = if is_length(key) {
            match par.child(&["LENGTHUNIT", "UNIT"]).and_then(unit_factor) {
                Some(u) => v * u,
                None => v * unit,
            }
        } else {
            match par.child(&["ANGLEUNIT"]).and_then(unit_factor) {
                Some(u) => v * u / DEGREE,
                None => v,
            }
        };
        proj.params.push((key.to_string(), value));
    }
    if method == "stere" {
        // Polar stereographic: PROJ's lat_0 is the pole, lat_ts the standard parallel.
        let lat0 = proj.get("lat_0").unwrap_or(90.0);
        if (lat0.abs() - 90.0).abs() > 1e-9 {
            proj.params.retain(|(k, _)| k != "lat_0");
            proj.params.push(("lat_ts".into(), lat0));
            proj.params.push(("lat_0".into(), 90f64.copysign(lat0)));
        }
    }
    def.projection = Some(proj);
    let axes: Vec<&Node> = p.all(&["AXIS"]).collect();
    let axes = if axes.is_empty() {
        p.child(&["CS"])
            .map(|c| c.all(&["AXIS"]).collect())
            .unwrap_or_default()
    } else {
        axes
    };
    def.axis = axis_order(&axes);
    Ok(def)
}

/// The name of the datum of a WKT tree, for tie-breaking between EPSG candidates.
pub(crate) fn datum_name(root: &Node) -> Option<String> {
    root.find_deep(&["DATUM", "GEODETICDATUM", "TRF", "ENSEMBLE"])
        .and_then(Node::name)
        .map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_reads_quotes_words_numbers_and_both_brackets() {
        let n = parse(r#"A["x ""y""",1.5e3,-2,NORTH,B(3)]"#).unwrap();
        assert_eq!(n.kw, "A");
        assert_eq!(n.args[0], Val::Str("x \"y\"".into()));
        assert_eq!(n.args[1], Val::Num(1500.0));
        assert_eq!(n.args[2], Val::Num(-2.0));
        assert_eq!(n.args[3], Val::Word("NORTH".into()));
        assert!(matches!(&n.args[4], Val::Node(b) if b.kw == "B" && b.args == vec![Val::Num(3.0)]));
    }

    #[test]
    fn tree_errors_say_where() {
        assert!(parse("PROJCS[\"a\"").unwrap_err().contains("never closed"));
        assert!(parse("hello").unwrap_err().contains("expected '['"));
    }

    #[test]
    fn esri_false_easting_is_in_the_projected_unit() {
        let w = r#"PROJCS["X",GEOGCS["GCS_North_American_1983",DATUM["D_North_American_1983",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",1000.0],PARAMETER["Central_Meridian",-100.0],UNIT["Foot_US",0.3048006096012192]]"#;
        let d = to_def(&parse(w).unwrap()).unwrap();
        let x0 = d.projection.as_ref().unwrap().get("x_0").unwrap();
        assert!((x0 - 304.8006096012192).abs() < 1e-9, "{x0}");
        assert_eq!(d.linear_unit, 0.3048006096012192);
    }
}
