//! The one representation every CRS text is read into ([`CrsDef`]), its comparison
//! within stated tolerances, and its reading from / writing to PROJ strings.

use super::CrsError;

/// Tolerance on the semi-major axis and inverse flattening (relative).
pub const TOL_ELLIPSOID_REL: f64 = 1e-9;
/// Tolerance on angles: projection latitudes/longitudes, prime meridian (degrees).
pub const TOL_ANGLE_DEG: f64 = 1e-9;
/// Tolerance on false easting / northing (metres).
pub const TOL_FALSE_EN_M: f64 = 1e-3;
/// Tolerance on scale factors (absolute).
pub const TOL_SCALE: f64 = 1e-9;
/// Tolerance on the linear unit (relative).
pub const TOL_UNIT_REL: f64 = 1e-9;
/// Tolerance on TOWGS84 terms (metres, arc-seconds, ppm).
pub const TOL_TOWGS84: f64 = 1e-3;

/// Geographic (longitude/latitude) or projected (easting/northing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum CrsKind {
    /// Longitude/latitude on an ellipsoid.
    Geographic,
    /// A map projection: easting/northing in a linear unit.
    Projected,
}

/// An ellipsoid: semi-major axis (metres) and inverse flattening (0 for a sphere).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    /// Semi-major axis, metres.
    pub a: f64,
    /// Inverse flattening; 0 for a sphere.
    pub rf: f64,
}

impl Ellipsoid {
    /// WGS 84.
    pub const WGS84: Ellipsoid = Ellipsoid {
        a: 6378137.0,
        rf: 298.257223563,
    };

    fn from_ab(a: f64, b: f64) -> Ellipsoid {
        let rf = if (a - b).abs() < 1e-9 * a {
            0.0
        } else {
            a / (a - b)
        };
        Ellipsoid { a, rf }
    }

    /// Square of the first eccentricity.
    pub fn es(&self) -> f64 {
        if self.rf == 0.0 {
            0.0
        } else {
            let f = 1.0 / self.rf;
            f * (2.0 - f)
        }
    }

    fn same(&self, o: &Ellipsoid) -> bool {
        rel_eq(self.a, o.a, TOL_ELLIPSOID_REL) && rel_eq(self.rf, o.rf, TOL_ELLIPSOID_REL)
    }
}

/// The order of the axes as the definition states it. georibbon always works in
/// x = east (longitude), y = north (latitude): the axis order is recorded, not applied
/// (Shapefiles, GeoTIFFs and CSV columns are east/north whatever the EPSG axis order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum AxisOrder {
    /// East (or longitude) first.
    EastNorth,
    /// North (or latitude) first (EPSG:4326 in WKT2).
    NorthEast,
}

/// A map projection: a PROJ method name and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The PROJ name of the method (`tmerc`, `lcc`, `merc`, `webmerc`, `aea`, ...).
    pub method: String,
    /// Parameters by PROJ key (`lat_0`, `lon_0`, `lat_1`, `lat_2`, `k_0`, `x_0`, `y_0`,
    /// ...), sorted by key; angles in degrees, false easting/northing in metres.
    pub params: Vec<(String, f64)>,
}

impl Projection {
    /// A parameter's value.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.params.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    fn set(&mut self, key: &str, v: f64) {
        match self.params.iter_mut().find(|(k, _)| k == key) {
            Some(p) => p.1 = v,
            None => self.params.push((key.to_string(), v)),
        }
    }

    fn remove(&mut self, key: &str) -> Option<f64> {
        let i = self.params.iter().position(|(k, _)| k == key)?;
        Some(self.params.remove(i).1)
    }
}

/// A CRS definition: what two CRS texts are compared by.
#[derive(Debug, Clone, PartialEq)]
pub struct CrsDef {
    /// Geographic or projected.
    pub kind: CrsKind,
    /// The ellipsoid.
    pub ellipsoid: Ellipsoid,
    /// The datum's name as written (for messages and to break ties when identifying).
    pub datum: Option<String>,
    /// The datum's shift to WGS 84 (`TOWGS84`, Bursa-Wolf: dx, dy, dz metres, rx, ry,
    /// rz arc-seconds, ds ppm), when stated or known for the datum.
    pub towgs84: Option<[f64; 7]>,
    /// A PROJ `nadgrids` value (datum shift grids), when the definition names one.
    pub nadgrids: Option<String>,
    /// Prime meridian, degrees east of Greenwich.
    pub prime_meridian: f64,
    /// The projection (projected CRSs).
    pub projection: Option<Projection>,
    /// Metres per linear unit (projected CRSs; 1 for geographic ones).
    pub linear_unit: f64,
    /// Radians per angular unit (0.0174532925199433 for degrees).
    pub angular_unit: f64,
    /// The axis order as stated.
    pub axis: AxisOrder,
}

/// Radians per degree.
pub const DEGREE: f64 = std::f64::consts::PI / 180.0;

fn rel_eq(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * a.abs().max(b.abs())
}

fn wrap_lon(l: f64) -> f64 {
    let mut l = (l + 180.0).rem_euclid(360.0) - 180.0;
    if l.abs() < 1e-12 {
        l = 0.0;
    }
    l
}

impl CrsDef {
    /// A geographic CRS in degrees on an ellipsoid.
    pub fn geographic(ellipsoid: Ellipsoid, towgs84: Option<[f64; 7]>) -> CrsDef {
        CrsDef {
            kind: CrsKind::Geographic,
            ellipsoid,
            datum: None,
            towgs84,
            nadgrids: None,
            prime_meridian: 0.0,
            projection: None,
            linear_unit: 1.0,
            angular_unit: DEGREE,
            axis: AxisOrder::EastNorth,
        }
    }

    /// Bring equivalent spellings to one form: default parameters filled in, UTM as
    /// Transverse Mercator, Mercator's standard parallel as a scale factor, a
    /// one-parallel Lambert conic with both parallels, longitudes in [-180, 180).
    pub(crate) fn normalize(&mut self) {
        if let Some(p) = &mut self.projection {
            for (k, d) in [("lat_0", 0.0), ("lon_0", 0.0), ("x_0", 0.0), ("y_0", 0.0)] {
                if p.get(k).is_none() {
                    p.set(k, d);
                }
            }
            if p.method == "webmerc" {
                // Spherical formulas on the WGS 84 axis: a standard parallel or scale
                // (ESRI's Standard_Parallel_1 = 0) changes nothing.
                p.params
                    .retain(|(k, _)| matches!(k.as_str(), "lat_0" | "lon_0" | "x_0" | "y_0"));
            } else if p.get("k_0").is_none() {
                p.set("k_0", 1.0);
            }
            match p.method.as_str() {
                "merc" => {
                    if let Some(ts) = p.remove("lat_ts") {
                        let es = self.ellipsoid.es();
                        let s = (ts * DEGREE).sin();
                        p.set("k_0", (ts * DEGREE).cos() / (1.0 - es * s * s).sqrt());
                    }
                }
                "lcc" => {
                    let lat0 = p.get("lat_0").unwrap_or(0.0);
                    let lat1 = p.get("lat_1").unwrap_or(lat0);
                    p.set("lat_1", lat1);
                    if p.get("lat_2").is_none() {
                        p.set("lat_2", lat1);
                    }
                }
                _ => {}
            }
            for (k, v) in &mut p.params {
                if k == "lon_0" || k == "lonc" {
                    *v = wrap_lon(*v);
                }
            }
            p.params.sort_by(|a, b| a.0.cmp(&b.0));
        }
        self.prime_meridian = wrap_lon(self.prime_meridian);
        if self.kind == CrsKind::Geographic {
            self.linear_unit = 1.0;
        }
        if self.towgs84.is_none() && self.nadgrids.is_none() {
            if let Some(d) = &self.datum {
                if datum_is_wgs84_compatible(d) {
                    self.towgs84 = Some([0.0; 7]);
                }
            }
        }
    }

    /// Whether two definitions are the same CRS within the tolerances of this module:
    /// same kind, ellipsoid, prime meridian, linear unit, projection method and
    /// parameters; TOWGS84 is compared when both state it. Names and axis order are
    /// not compared.
    pub fn matches(&self, o: &CrsDef) -> bool {
        if self.kind != o.kind
            || !self.ellipsoid.same(&o.ellipsoid)
            || (self.prime_meridian - o.prime_meridian).abs() > TOL_ANGLE_DEG
            || !rel_eq(self.linear_unit, o.linear_unit, TOL_UNIT_REL)
            || !rel_eq(self.angular_unit, o.angular_unit, TOL_UNIT_REL)
        {
            return false;
        }
        if let (Some(a), Some(b)) = (&self.towgs84, &o.towgs84) {
            if a.iter().zip(b).any(|(x, y)| (x - y).abs() > TOL_TOWGS84) {
                return false;
            }
        }
        if self.nadgrids.is_some() != o.nadgrids.is_some()
            && self.towgs84.is_some() == o.towgs84.is_some()
        {
            return false;
        }
        match (&self.projection, &o.projection) {
            (None, None) => true,
            (Some(p), Some(q)) => {
                p.method == q.method
                    && p.params.len() == q.params.len()
                    && p.params.iter().all(|(k, v)| {
                        let Some(w) = q.get(k) else { return false };
                        let tol = match k.as_str() {
                            "x_0" | "y_0" => TOL_FALSE_EN_M,
                            "k_0" => TOL_SCALE,
                            _ => TOL_ANGLE_DEG,
                        };
                        (v - w).abs() <= tol
                    })
            }
            _ => false,
        }
    }

    /// Whether the datum shift from `self` to `o` is known (both state a TOWGS84 or a
    /// grid) or not needed (same ellipsoid and the same or no stated shift).
    pub(crate) fn datum_shift_known(&self, o: &CrsDef) -> bool {
        let stated = |d: &CrsDef| d.towgs84.is_some() || d.nadgrids.is_some();
        if stated(self) && stated(o) {
            return true;
        }
        if !stated(self) && !stated(o) {
            return self.ellipsoid.same(&o.ellipsoid);
        }
        false
    }

    /// The PROJ string of this definition (for proj4rs): the method and parameters,
    /// `+a`/`+rf`, `+towgs84` or `+nadgrids`, `+pm`, `+to_meter`. No `+axis`: georibbon
    /// works east/north.
    pub fn proj4(&self) -> String {
        let mut s = String::new();
        match &self.projection {
            None => s.push_str("+proj=longlat"),
            Some(p) => {
                s.push_str("+proj=");
                s.push_str(&p.method);
                for (k, v) in &p.params {
                    // proj4rs reads the scale factor as `k` (or `k0`), not `k_0`.
                    let k = if k == "k_0" { "k" } else { k.as_str() };
                    s.push_str(&format!(" +{k}={}", fmt_num(*v)));
                }
            }
        }
        if self.ellipsoid.rf == 0.0 {
            s.push_str(&format!(" +R={}", fmt_num(self.ellipsoid.a)));
        } else {
            s.push_str(&format!(
                " +a={} +rf={}",
                fmt_num(self.ellipsoid.a),
                fmt_num(self.ellipsoid.rf)
            ));
        }
        if let Some(g) = &self.nadgrids {
            s.push_str(&format!(" +nadgrids={g}"));
        } else if let Some(t) = &self.towgs84 {
            let v: Vec<String> = t.iter().map(|x| fmt_num(*x)).collect();
            s.push_str(&format!(" +towgs84={}", v.join(",")));
        }
        if self.prime_meridian != 0.0 {
            s.push_str(&format!(" +pm={}", fmt_num(self.prime_meridian)));
        }
        if self.kind == CrsKind::Projected {
            s.push_str(&format!(" +to_meter={}", fmt_num(self.linear_unit)));
        }
        s.push_str(" +no_defs");
        s
    }
}

fn fmt_num(v: f64) -> String {
    let mut b = ryu::Buffer::new();
    let s = b.format(v);
    s.strip_suffix(".0").unwrap_or(s).to_string()
}

/// Datums whose shift to WGS 84 is null at the metre level (PROJ's own definitions
/// give them `+towgs84=0,0,0`): WGS 84, GDA94, GDA2020, NAD83, ETRS89, NZGD2000,
/// SIRGAS, ITRF realisations.
fn datum_is_wgs84_compatible(name: &str) -> bool {
    let n: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect::<String>()
        .to_ascii_lowercase();
    // ESRI writes datum names with a `D_` prefix.
    let esri = n.strip_prefix('d').unwrap_or("");
    [
        "wgs1984",
        "wgs84",
        "worldgeodeticsystem1984",
        "gda1994",
        "gda94",
        "geocentricdatumofaustralia1994",
        "gda2020",
        "geocentricdatumofaustralia2020",
        "northamericandatum1983",
        "nad1983",
        "nad83",
        "etrs1989",
        "etrs89",
        "europeanterrestrialreferencesystem1989",
        "nzgd2000",
        "newzealandgeodeticdatum2000",
    ]
    .iter()
    .any(|k| n == *k || esri == *k)
        || n.starts_with("worldgeodeticsystem1984")
        || n.starts_with("sirgas")
        || n.starts_with("itrf")
        || n.starts_with("internationalterrestrialreferenceframe")
}

/// (name, a, rf) of the PROJ ellipsoid names used by the EPSG definitions.
const ELLIPSOIDS: &[(&str, f64, f64)] = &[
    ("GRS80", 6378137.0, 298.257222101),
    ("WGS84", 6378137.0, 298.257223563),
    ("WGS72", 6378135.0, 298.26),
    ("WGS66", 6378145.0, 298.25),
    ("krass", 6378245.0, 298.3),
    ("intl", 6378388.0, 297.0),
    ("bessel", 6377397.155, 299.1528128),
    ("bess_nam", 6377483.865, 299.1528128),
    ("clrk80", 6378249.145, 293.4663),
    ("clrk80ign", 6378249.2, 293.4660212936269),
    ("clrk66", 6378206.4, 294.978698213898),
    ("aust_SA", 6378160.0, 298.25),
    ("GRS67", 6378160.0, 298.247167427),
    ("helmert", 6378200.0, 298.3),
    ("evrstSS", 6377298.556, 300.8017),
    ("evrst30", 6377276.345, 300.8017),
    ("airy", 6377563.396, 299.3249646),
    ("mod_airy", 6377340.189, 299.3249646),
    ("NWL9D", 6378145.0, 298.25),
    ("GSK2011", 6378136.5, 298.2564151),
    ("sphere", 6370997.0, 0.0),
];

/// (datum, ellipsoid, towgs84) of PROJ's `+datum` names.
const DATUMS: &[(&str, &str, Option<[f64; 7]>)] = &[
    ("WGS84", "WGS84", Some([0.0; 7])),
    ("NAD83", "GRS80", Some([0.0; 7])),
    (
        "GGRS87",
        "GRS80",
        Some([-199.87, 74.79, 246.62, 0.0, 0.0, 0.0, 0.0]),
    ),
    ("NAD27", "clrk66", None),
    (
        "OSGB36",
        "airy",
        Some([446.448, -125.157, 542.06, 0.15, 0.247, 0.842, -20.489]),
    ),
    (
        "carthage",
        "clrk80ign",
        Some([-263.0, 6.0, 431.0, 0.0, 0.0, 0.0, 0.0]),
    ),
    (
        "hermannskogel",
        "bessel",
        Some([577.326, 90.129, 463.919, 5.137, 1.474, 5.297, 2.4232]),
    ),
    (
        "ire65",
        "mod_airy",
        Some([482.530, -130.596, 564.557, -1.042, -0.214, -0.631, 8.15]),
    ),
    (
        "nzgd49",
        "intl",
        Some([59.47, -5.04, 187.44, 0.47, -0.1, 1.024, -4.5993]),
    ),
    (
        "potsdam",
        "bessel",
        Some([598.1, 73.7, 418.2, 0.202, 0.045, -2.455, 6.7]),
    ),
];

/// (name, degrees east of Greenwich) of PROJ's `+pm` names.
const PRIME_MERIDIANS: &[(&str, f64)] = &[
    ("greenwich", 0.0),
    ("lisbon", -9.131906111111),
    ("paris", 2.337229166667),
    ("bogota", -74.080916666667),
    ("madrid", -3.687938888889),
    ("rome", 12.452333333333),
    ("bern", 7.439583333333),
    ("jakarta", 106.807719444444),
    ("ferro", -17.666666666667),
    ("brussels", 4.367975),
    ("stockholm", 18.058277777778),
    ("athens", 23.7163375),
    ("oslo", 10.722916666667),
];

/// (PROJ unit name, metres).
const UNITS: &[(&str, f64)] = &[
    ("m", 1.0),
    ("km", 1000.0),
    ("dm", 0.1),
    ("cm", 0.01),
    ("ft", 0.3048),
    ("us-ft", 1200.0 / 3937.0),
    ("yd", 0.9144),
    ("us-yd", 3600.0 / 3937.0),
    ("ind-ft", 0.30479841),
    ("ind-yd", 0.91439523),
    ("link", 0.201168),
    ("us-ch", 79200.0 / 3937.0),
    ("ch", 20.1168),
    ("fath", 1.8288),
    ("mi", 1609.344),
    ("us-mi", 6336000.0 / 3937.0),
    ("kmi", 1852.0),
];

fn bad(text: &str, reason: impl Into<String>) -> CrsError {
    CrsError::Unreadable {
        text: super::excerpt(text),
        reason: reason.into(),
    }
}

/// Read a PROJ string (`+proj=utm +zone=50 +south +ellps=GRS80 ...`).
pub(crate) fn parse_proj4(text: &str) -> Result<CrsDef, CrsError> {
    let mut kv: Vec<(String, Option<String>)> = Vec::new();
    for tok in text.split_whitespace() {
        let tok = tok.strip_prefix('+').unwrap_or(tok);
        match tok.split_once('=') {
            Some((k, v)) => kv.push((k.to_string(), Some(v.to_string()))),
            None => kv.push((tok.to_string(), None)),
        }
    }
    let get = |k: &str| {
        kv.iter()
            .find(|(kk, _)| kk == k)
            .map(|(_, v)| v.clone().unwrap_or_default())
    };
    let num = |k: &str| -> Result<Option<f64>, CrsError> {
        match get(k) {
            None => Ok(None),
            Some(v) => v
                .parse::<f64>()
                .map(Some)
                .map_err(|_| bad(text, format!("+{k}={v} is not a number"))),
        }
    };
    let proj = get("proj").ok_or_else(|| bad(text, "no +proj="))?;
    // Datum and ellipsoid.
    let mut towgs84 = None;
    let mut ellipsoid = None;
    let mut datum = None;
    if let Some(d) = get("datum") {
        let (_, e, t) = DATUMS
            .iter()
            .find(|(n, _, _)| n.eq_ignore_ascii_case(&d))
            .ok_or_else(|| bad(text, format!("unknown +datum={d}")))?;
        ellipsoid = Some(named_ellipsoid(e).expect("datum table names known ellipsoids"));
        towgs84 = *t;
        if d.eq_ignore_ascii_case("NAD27") {
            // PROJ's NAD27 shift is a grid.
            datum = Some("NAD27".to_string());
        } else {
            datum = Some(d.clone());
        }
    }
    if let Some(e) = get("ellps") {
        ellipsoid =
            Some(named_ellipsoid(&e).ok_or_else(|| bad(text, format!("unknown +ellps={e}")))?);
    }
    if let Some(r) = num("R")? {
        ellipsoid = Some(Ellipsoid { a: r, rf: 0.0 });
    } else if let Some(a) = num("a")? {
        let e = if let Some(b) = num("b")? {
            Ellipsoid::from_ab(a, b)
        } else if let Some(rf) = num("rf")? {
            Ellipsoid { a, rf }
        } else if let Some(f) = num("f")? {
            Ellipsoid {
                a,
                rf: if f == 0.0 { 0.0 } else { 1.0 / f },
            }
        } else {
            Ellipsoid { a, rf: 0.0 }
        };
        ellipsoid = Some(e);
    }
    let ellipsoid = ellipsoid.unwrap_or(Ellipsoid::WGS84);
    if let Some(t) = get("towgs84") {
        towgs84 = Some(
            parse_towgs84(&t)
                .ok_or_else(|| bad(text, format!("+towgs84={t} is not 3 or 7 numbers")))?,
        );
    }
    let mut nadgrids = get("nadgrids");
    if datum.as_deref() == Some("NAD27") && nadgrids.is_none() && towgs84.is_none() {
        nadgrids = Some("@conus,@alaska,@ntv2_0.gsb,@ntv1_can.dat".to_string());
    }
    let prime_meridian = match get("pm") {
        None => 0.0,
        Some(p) => match PRIME_MERIDIANS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&p))
        {
            Some((_, v)) => *v,
            None => p
                .parse()
                .map_err(|_| bad(text, format!("unknown +pm={p}")))?,
        },
    };
    let linear_unit = match (num("to_meter")?, get("units")) {
        (Some(m), _) => m,
        (None, Some(u)) => UNITS
            .iter()
            .find(|(n, _)| *n == u)
            .map(|(_, m)| *m)
            .ok_or_else(|| bad(text, format!("unknown +units={u}")))?,
        (None, None) => 1.0,
    };
    let axis = match get("axis") {
        Some(a) if a.starts_with('n') => AxisOrder::NorthEast,
        _ => AxisOrder::EastNorth,
    };
    let mut def = CrsDef {
        kind: CrsKind::Projected,
        ellipsoid,
        datum,
        towgs84,
        nadgrids,
        prime_meridian,
        projection: None,
        linear_unit,
        angular_unit: DEGREE,
        axis,
    };
    match proj.as_str() {
        "longlat" | "latlong" | "lonlat" | "latlon" => {
            def.kind = CrsKind::Geographic;
        }
        "geocent" | "cart" => {
            return Err(CrsError::Unsupported {
                crs: super::excerpt(text),
                reason: "a geocentric (x, y, z) CRS is not a map CRS".into(),
            })
        }
        m => {
            let mut p = Projection {
                method: m.to_string(),
                params: Vec::new(),
            };
            if m == "utm" {
                let zone: f64 = num("zone")?.ok_or_else(|| bad(text, "+proj=utm without +zone"))?;
                p.method = "tmerc".into();
                p.set("lon_0", 6.0 * zone - 183.0);
                p.set("k_0", 0.9996);
                p.set("x_0", 500000.0);
                p.set(
                    "y_0",
                    if get("south").is_some() {
                        10_000_000.0
                    } else {
                        0.0
                    },
                );
            } else if m == "etmerc" {
                p.method = "tmerc".into();
            }
            for key in [
                "lat_0", "lon_0", "lat_1", "lat_2", "lat_ts", "k_0", "x_0", "y_0", "alpha",
                "gamma", "lonc",
            ] {
                if let Some(v) = num(key)? {
                    p.set(key, v);
                }
            }
            if p.get("k_0").is_none() {
                if let Some(k) = num("k")? {
                    p.set("k_0", k);
                }
            }
            for flag in ["no_uoff", "no_off"] {
                if get(flag).is_some() {
                    p.set("no_uoff", 1.0);
                }
            }
            if m != "utm" {
                // False easting/northing in PROJ strings are metres already.
            }
            // EPSG:3857 as proj4js writes it: a spherical Mercator with no datum shift.
            if p.method == "merc"
                && def.ellipsoid.rf == 0.0
                && (def.ellipsoid.a - 6378137.0).abs() < 1e-6
                && def.nadgrids.as_deref() == Some("@null")
            {
                p.method = "webmerc".into();
                def.ellipsoid = Ellipsoid::WGS84;
                def.nadgrids = None;
                def.towgs84 = Some([0.0; 7]);
            }
            def.projection = Some(p);
        }
    }
    def.normalize();
    Ok(def)
}

fn named_ellipsoid(name: &str) -> Option<Ellipsoid> {
    ELLIPSOIDS
        .iter()
        .find(|(n, _, _)| n.eq_ignore_ascii_case(name))
        .map(|(_, a, rf)| Ellipsoid { a: *a, rf: *rf })
}

pub(crate) fn parse_towgs84(t: &str) -> Option<[f64; 7]> {
    let v: Result<Vec<f64>, _> = t.split(',').map(|x| x.trim().parse::<f64>()).collect();
    let v = v.ok()?;
    match v.len() {
        3 => Some([v[0], v[1], v[2], 0.0, 0.0, 0.0, 0.0]),
        7 => Some([v[0], v[1], v[2], v[3], v[4], v[5], v[6]]),
        _ => None,
    }
}

/// Metres per unit of a WKT unit name, for the few `.prj` writers that give a name and
/// a wrong or missing factor.
pub(crate) fn unit_by_name(name: &str) -> Option<f64> {
    let n: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect::<String>()
        .to_ascii_lowercase();
    Some(match n.as_str() {
        "metre" | "meter" | "m" | "metres" | "meters" => 1.0,
        "footus" | "ussurveyfoot" | "usfoot" | "ftus" => 1200.0 / 3937.0,
        "foot" | "ft" | "internationalfoot" | "footinternational" => 0.3048,
        "kilometre" | "kilometer" => 1000.0,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utm_south_is_tmerc_with_its_zone_parameters() {
        let d = parse_proj4(
            "+proj=utm +zone=50 +south +ellps=GRS80 +towgs84=0,0,0,0,0,0,0 +units=m +no_defs",
        )
        .unwrap();
        let p = d.projection.as_ref().unwrap();
        assert_eq!(p.method, "tmerc");
        assert_eq!(p.get("lon_0"), Some(117.0));
        assert_eq!(p.get("k_0"), Some(0.9996));
        assert_eq!(p.get("x_0"), Some(500000.0));
        assert_eq!(p.get("y_0"), Some(10_000_000.0));
        assert_eq!(p.get("lat_0"), Some(0.0));
        let again = parse_proj4(&d.proj4()).unwrap();
        assert!(again.matches(&d), "{} -> {:?}", d.proj4(), again);
    }

    #[test]
    fn mercator_standard_parallel_is_a_scale_factor() {
        // k0 = cos(φ) / sqrt(1 - e² sin² φ) on the ellipsoid.
        let a = parse_proj4("+proj=merc +lat_ts=30 +ellps=WGS84").unwrap();
        let es = Ellipsoid::WGS84.es();
        let s = (30.0 * DEGREE).sin();
        let k = (30.0 * DEGREE).cos() / (1.0 - es * s * s).sqrt();
        assert!((a.projection.unwrap().get("k_0").unwrap() - k).abs() < 1e-15);
    }

    #[test]
    fn us_feet_and_metres_differ() {
        let m = parse_proj4("+proj=tmerc +lon_0=-100 +ellps=GRS80 +units=m").unwrap();
        let f = parse_proj4("+proj=tmerc +lon_0=-100 +ellps=GRS80 +units=us-ft").unwrap();
        assert!(!m.matches(&f));
        assert!((f.linear_unit - 0.3048006096012192).abs() < 1e-15);
    }
}
