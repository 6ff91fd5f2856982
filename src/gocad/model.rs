//! The in-memory model of GOCAD ASCII objects: [`VSet`], [`PLine`], [`TSurf`].
//!
//! Coordinates are always x = east, y = north, z = up (elevation) in memory: a file
//! whose coordinate system says `ZPOSITIVE Depth` has its z negated when read and
//! negated back when written. Vertices are stored once per object in `points`, in file
//! order; parts (`ILINE`, `TFACE`) own a contiguous range of them and refer to any
//! vertex of the object by index (0-based), never by the file's ids.

use std::ops::Range;

use glam::DVec3;

use super::GocadError;

/// The `HEADER { ... }` block of an object: its name and every other `key:value` line,
/// kept in file order.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct Header {
    /// The object's name (`name:` key).
    pub name: String,
    /// Every other key and value (colours, display flags, ...), in file order, values
    /// trimmed.
    pub entries: Vec<(String, String)>,
    /// How the file spelled the separator between a key (`name` included) and its
    /// value, for keys whose spelling is not the writer's default `:` (for example
    /// `": "` for `name: test`). Written back as read; empty for objects built in code.
    pub separators: Vec<(String, String)>,
}

impl Header {
    /// A header with only a name.
    pub fn new(name: &str) -> Self {
        Header {
            name: name.to_string(),
            entries: Vec::new(),
            separators: Vec::new(),
        }
    }

    /// The separator written between `key` and its value: the one read for it, else `:`.
    pub fn separator(&self, key: &str) -> &str {
        separator_of(&self.separators, key, ":")
    }

    /// The value of `key` (other than `name`), if present.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Set `key` to `value`, replacing an existing entry in place or appending.
    pub fn set(&mut self, key: &str, value: &str) {
        if key == "name" {
            self.name = value.to_string();
        } else if let Some(e) = self.entries.iter_mut().find(|(k, _)| k == key) {
            e.1 = value.to_string();
        } else {
            self.entries.push((key.to_string(), value.to_string()));
        }
    }
}

/// Which way the file's z axis points (`ZPOSITIVE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum ZPositive {
    /// z is elevation (up): stored as is.
    #[default]
    Elevation,
    /// z is depth (down): negated when read, negated back when written.
    Depth,
}

impl ZPositive {
    /// The keyword used in files: `Elevation` or `Depth`.
    pub fn as_str(self) -> &'static str {
        match self {
            ZPositive::Elevation => "Elevation",
            ZPositive::Depth => "Depth",
        }
    }
}

/// The `GOCAD_ORIGINAL_COORDINATE_SYSTEM` block.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CoordinateSystem {
    /// `NAME` (for example `Default`, `SKUA Local`).
    pub name: String,
    /// `AXIS_NAME`, three names.
    pub axis_name: [String; 3],
    /// `AXIS_UNIT`, three units.
    pub axis_unit: [String; 3],
    /// `ZPOSITIVE`: the file's z direction. In memory z is always up.
    pub zpositive: ZPositive,
    /// `PROJECTION`, if given.
    pub projection: Option<String>,
    /// `DATUM`, if given.
    pub datum: Option<String>,
    /// Every other key of the block with the rest of its line, in file order.
    pub extra: Vec<(String, String)>,
    /// `AXIS_NAME` was written with quoted names (`"X" "Y" "Z"`): written back quoted.
    /// `false` for objects built in code (a name is quoted only when it needs it).
    pub axis_name_quoted: bool,
    /// `AXIS_UNIT` was written with quoted units (`"m" "m" "m"`): written back quoted.
    pub axis_unit_quoted: bool,
}

impl CoordinateSystem {
    /// A coordinate system named `name` with axes `X Y Z` in `m m m`, `ZPOSITIVE
    /// Elevation`, no projection or datum.
    pub fn new(name: &str) -> Self {
        CoordinateSystem {
            name: name.to_string(),
            axis_name: ["X".into(), "Y".into(), "Z".into()],
            axis_unit: ["m".into(), "m".into(), "m".into()],
            zpositive: ZPositive::Elevation,
            projection: None,
            datum: None,
            extra: Vec::new(),
            axis_name_quoted: false,
            axis_unit_quoted: false,
        }
    }

    /// Set `ZPOSITIVE`.
    pub fn with_zpositive(mut self, z: ZPositive) -> Self {
        self.zpositive = z;
        self
    }

    /// Set `PROJECTION`.
    pub fn with_projection(mut self, projection: &str) -> Self {
        self.projection = Some(projection.to_string());
        self
    }

    /// Set `DATUM`.
    pub fn with_datum(mut self, datum: &str) -> Self {
        self.datum = Some(datum.to_string());
        self
    }
}

impl Default for CoordinateSystem {
    fn default() -> Self {
        CoordinateSystem::new("Default")
    }
}

/// A vertex property (one column of `PROPERTIES`), scalar (`esize` 1) or vector.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Property {
    /// Property name (may contain spaces; written quoted then).
    pub name: String,
    /// Number of values per vertex (`ESIZES`), at least 1.
    pub esize: usize,
    /// `NO_DATA_VALUES` entry.
    pub no_data: Option<f64>,
    /// `UNITS` entry.
    pub unit: Option<String>,
    /// `PROPERTY_CLASSES` entry (links to a [`PropertyClassHeader`]).
    pub class: Option<String>,
    /// `PROPERTY_KINDS` entry.
    pub kind: Option<String>,
    /// `PROPERTY_SUBCLASSES` entry, its tokens (for example `QUANTITY Float`).
    pub subclass: Option<Vec<String>>,
    /// `PROP_LEGAL_RANGES` entry: minimum and maximum as written (`**none**` = open).
    pub legal_range: Option<[String; 2]>,
    /// Values, `esize` per vertex, vertex after vertex: `vertex_count * esize` values.
    pub values: Vec<f64>,
}

/// The no-data value gOcad (and the writer) uses for a property without one.
pub const DEFAULT_NO_DATA: f64 = -99999.0;
/// The property kind written for a property without one.
pub const DEFAULT_KIND: &str = "unknown";
/// The property subclass written for a property without one.
pub const DEFAULT_SUBCLASS: [&str; 2] = ["QUANTITY", "Float"];
/// The unit written for a property without one.
pub const DEFAULT_UNIT: &str = "none";

impl Property {
    /// This property with gOcad's defaults where it has no value — the declarations
    /// the writer writes for it: no-data -99999, class = its name, kind `unknown`,
    /// subclass `QUANTITY Float`, unit `none` (a legal range stays `**none**`). Reading
    /// a written file gives back `self.with_gocad_defaults()`.
    pub fn with_gocad_defaults(mut self) -> Self {
        self.no_data.get_or_insert(DEFAULT_NO_DATA);
        if self.class.is_none() {
            self.class = Some(self.name.clone());
        }
        self.kind.get_or_insert_with(|| DEFAULT_KIND.to_string());
        self.subclass
            .get_or_insert_with(|| DEFAULT_SUBCLASS.iter().map(|s| s.to_string()).collect());
        self.unit.get_or_insert_with(|| DEFAULT_UNIT.to_string());
        self
    }

    /// A property with only a name, element size and values.
    pub fn new(name: &str, esize: usize, values: Vec<f64>) -> Self {
        Property {
            name: name.to_string(),
            esize,
            no_data: None,
            unit: None,
            class: None,
            kind: None,
            subclass: None,
            legal_range: None,
            values,
        }
    }

    /// Set the no-data value.
    pub fn with_no_data(mut self, v: f64) -> Self {
        self.no_data = Some(v);
        self
    }

    /// Set the unit.
    pub fn with_unit(mut self, unit: &str) -> Self {
        self.unit = Some(unit.to_string());
        self
    }

    /// The values of vertex `i` (`esize` of them), if `i` is in range.
    pub fn get(&self, i: usize) -> Option<&[f64]> {
        self.values.get(i * self.esize..(i + 1) * self.esize)
    }

    /// The name of the property's class as a `PROPERTY_CLASS_HEADER` line spells it:
    /// the class (the property's name when it has none), trimmed (gOcad writes
    /// `PROPERTY_CLASSES " default property"` and `PROPERTY_CLASS_HEADER default property {`).
    pub fn class_name(&self) -> &str {
        self.class.as_deref().unwrap_or(&self.name).trim()
    }
}

/// A `PROPERTY_CLASS_HEADER name { ... }` block: display and unit metadata of a class.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PropertyClassHeader {
    /// The class name (after `PROPERTY_CLASS_HEADER`).
    pub name: String,
    /// `key: value` lines, in file order, values trimmed.
    pub entries: Vec<(String, String)>,
    /// How the file spelled the separator between a key and its value, for keys whose
    /// spelling is not the writer's default `": "` (for example `":"` for `is_z:on`).
    /// Written back as read; empty for blocks built in code.
    pub separators: Vec<(String, String)>,
}

impl PropertyClassHeader {
    /// An empty block for class `name`.
    pub fn new(name: &str) -> Self {
        PropertyClassHeader {
            name: name.to_string(),
            entries: Vec::new(),
            separators: Vec::new(),
        }
    }

    /// The separator written between `key` and its value: the one read for it, else
    /// `": "`.
    pub fn separator(&self, key: &str) -> &str {
        separator_of(&self.separators, key, ": ")
    }

    /// The block the writer gives a property whose class has none: `kind: <kind>` and
    /// `unit: <unit>` (the values of `PROPERTY_KINDS` and `UNITS`, gOcad's defaults
    /// [`DEFAULT_KIND`] and [`DEFAULT_UNIT`] when unset; trimmed, an empty one left
    /// out), as gOcad writes them (`PROPERTY_CLASS_HEADER vector3d {` `kind: Length`
    /// `unit: m` `}`).
    pub fn default_for(p: &Property) -> Self {
        let mut c = PropertyClassHeader::new(p.class_name());
        for (k, v) in [
            ("kind", p.kind.as_deref().unwrap_or(DEFAULT_KIND)),
            ("unit", p.unit.as_deref().unwrap_or(DEFAULT_UNIT)),
        ] {
            if !v.trim().is_empty() {
                c.entries.push((k.to_string(), v.trim().to_string()));
            }
        }
        c
    }
}

/// The property declaration keywords, in gOcad's order; the writer writes all of them
/// for an object with properties.
pub(crate) const DECLARATION_KEYWORDS: [&str; 8] = [
    "PROPERTIES",
    "PROP_LEGAL_RANGES",
    "NO_DATA_VALUES",
    "PROPERTY_CLASSES",
    "PROPERTY_KINDS",
    "PROPERTY_SUBCLASSES",
    "ESIZES",
    "UNITS",
];

/// Whether the unmodelled `line` is a property declaration that the writer's complete
/// declaration set replaces: a declaration line the reader could not match to the
/// properties (kept verbatim), in an object that has properties. Written as well, it
/// would give its keyword twice.
pub(crate) fn superseded_declaration(line: &str, has_properties: bool) -> bool {
    has_properties
        && line
            .split_ascii_whitespace()
            .next()
            .is_some_and(|k| DECLARATION_KEYWORDS.contains(&k))
}

/// The class headers the writer adds after `have`: one [`PropertyClassHeader::default_for`]
/// per class of `props` (in property order, each class once) that `have` lacks.
pub(crate) fn missing_class_headers(
    props: &[Property],
    have: &[PropertyClassHeader],
) -> Vec<PropertyClassHeader> {
    let mut out: Vec<PropertyClassHeader> = Vec::new();
    for p in props {
        let name = p.class_name();
        let known = |c: &PropertyClassHeader| c.name.trim() == name;
        if !have.iter().any(known) && !out.iter().any(known) {
            out.push(PropertyClassHeader::default_for(p));
        }
    }
    out
}

fn separator_of<'a>(seps: &'a [(String, String)], key: &str, default: &'a str) -> &'a str {
    seps.iter()
        .find(|(k, _)| k == key)
        .map_or(default, |(_, s)| s.as_str())
}

/// Object-level metadata that every kind can carry.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct Metadata {
    /// `GEOLOGICAL_FEATURE`.
    pub geological_feature: Option<String>,
    /// `GEOLOGICAL_TYPE` (top, fault, boundary, ...).
    pub geological_type: Option<String>,
    /// `STRATIGRAPHIC_POSITION` (rest of the line).
    pub stratigraphic_position: Option<String>,
    /// `PROPERTY_CLASS_HEADER` blocks, in file order.
    pub class_headers: Vec<PropertyClassHeader>,
    /// Object-level lines before the geometry that this model does not interpret,
    /// kept verbatim (trimmed) and written back after the modelled keywords.
    pub extra_lines: Vec<String>,
}

/// A `REGION name rest` line of a [`TSurf`] (gOcad writes them between the vertices
/// and the triangles of a fault export, for example `REGION Region_1 0`).
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct Region {
    /// The region name (first token).
    pub name: String,
    /// The rest of the line, verbatim (trimmed).
    pub rest: String,
}

impl Region {
    /// A region line `REGION name rest`.
    pub fn new(name: &str, rest: &str) -> Self {
        Region {
            name: name.to_string(),
            rest: rest.to_string(),
        }
    }
}

/// An `ARI vertex_id rest` line of a `BEGIN_ATOM_REGION_INDICATORS` block.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct AtomRegionIndicator {
    /// The vertex (index into the object's `points`, mapped from the file's id).
    pub vertex: usize,
    /// The rest of the line after the id, verbatim (trimmed), for example `0`.
    pub rest: String,
}

impl AtomRegionIndicator {
    /// An indicator of vertex `vertex` with the text `rest`.
    pub fn new(vertex: usize, rest: &str) -> Self {
        AtomRegionIndicator {
            vertex,
            rest: rest.to_string(),
        }
    }
}

/// The `REGION` lines and the atom-region-indicator block of a [`TSurf`], and where
/// they stand: after the vertices (and atoms) of part `part`, before its triangles.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct Regions {
    /// The part (index into `TSurf::parts`) after whose vertices they are written.
    pub part: usize,
    /// `REGION` lines, in file order.
    pub regions: Vec<Region>,
    /// The `BEGIN_ATOM_REGION_INDICATORS` ... `END_ATOM_REGION_INDICATORS` block's `ARI`
    /// lines, in file order; `None` when the file had no such block.
    pub indicators: Option<Vec<AtomRegionIndicator>>,
}

/// An `ILINE` part of a [`PLine`].
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct ILine {
    /// The vertices this part declares (a range of the object's `points`).
    pub vertices: Range<usize>,
    /// Segments as pairs of vertex indices into the object's `points` (any part's).
    pub segments: Vec<[usize; 2]>,
}

impl ILine {
    /// A part owning `vertices` with `segments`.
    pub fn new(vertices: Range<usize>, segments: Vec<[usize; 2]>) -> Self {
        ILine { vertices, segments }
    }
}

/// A `TFACE` part of a [`TSurf`].
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct TFace {
    /// The vertices this part declares (a range of the object's `points`).
    pub vertices: Range<usize>,
    /// Triangles as vertex indices into the object's `points` (any part's), in the
    /// file's winding order.
    pub triangles: Vec<[usize; 3]>,
}

impl TFace {
    /// A part owning `vertices` with `triangles`.
    pub fn new(vertices: Range<usize>, triangles: Vec<[usize; 3]>) -> Self {
        TFace {
            vertices,
            triangles,
        }
    }
}

/// A `BORDER` record of a [`TSurf`]: a border edge from vertex `from` to its neighbour
/// `to` along the border (indices into `points`; the file's border id is not kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Border {
    /// Index of the border vertex.
    pub from: usize,
    /// Index of the next vertex along the border.
    pub to: usize,
}

/// A GOCAD `VSet`: a set of points with properties.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct VSet {
    /// The `HEADER` block.
    pub header: Header,
    /// The coordinate system block, if the file had one.
    pub crs: Option<CoordinateSystem>,
    /// Vertices, z up.
    pub points: Vec<DVec3>,
    /// Vertex properties (`PVRTX`).
    pub properties: Vec<Property>,
    /// Geology keywords, property class headers, unmodelled lines.
    pub meta: Metadata,
}

/// A GOCAD `PLine`: polylines made of segments, in one or several `ILINE` parts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PLine {
    /// The `HEADER` block.
    pub header: Header,
    /// The coordinate system block, if the file had one.
    pub crs: Option<CoordinateSystem>,
    /// Vertices of all parts, z up.
    pub points: Vec<DVec3>,
    /// Vertex properties (`PVRTX`).
    pub properties: Vec<Property>,
    /// `ILINE` parts; their vertex ranges tile `0..points.len()` in order, and the
    /// segments of part `k` use only vertices of parts `0..=k` (GOCAD declares a vertex
    /// before it is used; other parts' vertices are written as `ATOM`s).
    pub parts: Vec<ILine>,
    /// Geology keywords, property class headers, unmodelled lines.
    pub meta: Metadata,
}

/// A GOCAD `TSurf`: a triangulated surface in one or several `TFACE` parts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TSurf {
    /// The `HEADER` block.
    pub header: Header,
    /// The coordinate system block, if the file had one.
    pub crs: Option<CoordinateSystem>,
    /// Vertices of all parts, z up.
    pub points: Vec<DVec3>,
    /// Vertex properties (`PVRTX`).
    pub properties: Vec<Property>,
    /// `TFACE` parts; their vertex ranges tile `0..points.len()` in order, and the
    /// triangles of part `k` use only vertices of parts `0..=k` (GOCAD declares a
    /// vertex before it is used; other parts' vertices are written as `ATOM`s).
    pub parts: Vec<TFace>,
    /// `BSTONE` vertices (indices into `points`).
    pub bstones: Vec<usize>,
    /// `BORDER` records.
    pub borders: Vec<Border>,
    /// `REGION` lines and the atom-region-indicator block, if the file had them.
    pub regions: Option<Regions>,
    /// Geology keywords, property class headers, unmodelled lines.
    pub meta: Metadata,
}

fn check_property(
    object: &str,
    n: usize,
    props: &[Property],
    name: &str,
    esize: usize,
    values: &[f64],
) -> Result<(), GocadError> {
    let invalid = |message: String| GocadError::Invalid {
        object: object.to_string(),
        message,
    };
    if esize == 0 {
        return Err(invalid(format!(
            "property '{name}': esize must be at least 1"
        )));
    }
    if props.iter().any(|p| p.name == name) {
        return Err(invalid(format!("property '{name}' already exists")));
    }
    let expected = n.saturating_mul(esize);
    if values.len() != expected {
        return Err(invalid(format!(
            "property '{name}': {} values given, expected {n} vertices x esize {esize} = {expected}",
            values.len()
        )));
    }
    Ok(())
}

macro_rules! common_impl {
    ($t:ty) => {
        impl $t {
            /// Add a vertex property with `esize` values per vertex; `values` must hold
            /// exactly `points.len() * esize` numbers and the name must be new.
            pub fn add_property(
                &mut self,
                name: &str,
                esize: usize,
                values: Vec<f64>,
            ) -> Result<(), GocadError> {
                check_property(
                    &self.header.name,
                    self.points.len(),
                    &self.properties,
                    name,
                    esize,
                    &values,
                )?;
                self.properties.push(Property::new(name, esize, values));
                Ok(())
            }

            /// The property named `name`, if any.
            pub fn property(&self, name: &str) -> Option<&Property> {
                self.properties.iter().find(|p| p.name == name)
            }

            /// Set the coordinate system.
            pub fn with_crs(mut self, crs: CoordinateSystem) -> Self {
                self.crs = Some(crs);
                self
            }
        }
    };
}

common_impl!(VSet);
common_impl!(PLine);
common_impl!(TSurf);

impl VSet {
    /// A point set named `name`.
    pub fn new(name: &str, points: Vec<DVec3>) -> Self {
        VSet {
            header: Header::new(name),
            crs: None,
            points,
            properties: Vec::new(),
            meta: Metadata::default(),
        }
    }
}

impl PLine {
    /// An empty line set named `name`.
    pub fn new(name: &str) -> Self {
        PLine {
            header: Header::new(name),
            crs: None,
            points: Vec::new(),
            properties: Vec::new(),
            parts: Vec::new(),
            meta: Metadata::default(),
        }
    }

    /// One `ILINE` per polyline, each with its own vertices joined by consecutive
    /// segments (a polyline of one point gives a part without segments).
    pub fn from_polylines(name: &str, lines: &[Vec<DVec3>]) -> Self {
        let mut pl = PLine::new(name);
        for line in lines {
            pl.push_polyline(line);
        }
        pl
    }

    /// Append one polyline as a new `ILINE` part.
    pub fn push_polyline(&mut self, line: &[DVec3]) {
        let start = self.points.len();
        self.points.extend_from_slice(line);
        let end = self.points.len();
        let segments = (start..end.saturating_sub(1)).map(|i| [i, i + 1]).collect();
        self.parts.push(ILine::new(start..end, segments));
    }
}

impl TSurf {
    /// An empty surface named `name`.
    pub fn new(name: &str) -> Self {
        TSurf {
            header: Header::new(name),
            crs: None,
            points: Vec::new(),
            properties: Vec::new(),
            parts: Vec::new(),
            bstones: Vec::new(),
            borders: Vec::new(),
            regions: None,
            meta: Metadata::default(),
        }
    }

    /// A surface with one `TFACE` holding all points and triangles.
    pub fn from_triangles(name: &str, points: Vec<DVec3>, triangles: Vec<[usize; 3]>) -> Self {
        let n = points.len();
        let mut ts = TSurf::new(name);
        ts.points = points;
        ts.parts.push(TFace::new(0..n, triangles));
        ts
    }
}

/// One GOCAD object of a file.
#[derive(Debug, Clone, PartialEq)]
pub enum Object {
    /// A point set.
    VSet(VSet),
    /// A line set.
    PLine(PLine),
    /// A triangulated surface.
    TSurf(TSurf),
}

impl Object {
    /// The object with gOcad's defaults filled into every property
    /// ([`Property::with_gocad_defaults`]), a default class header for each property
    /// without one ([`PropertyClassHeader::default_for`], after the existing ones),
    /// unmodelled property declaration lines dropped when it has properties (the
    /// complete set written replaces them), its recorded separator spellings reduced
    /// to the ones a file keeps (defaults, unused keys and trailing spaces before an
    /// empty value dropped), and an empty `TSurf::regions` made `None`: what reading
    /// its written file gives back.
    pub fn with_gocad_defaults(mut self) -> Self {
        let props = match &mut self {
            Object::VSet(o) => &mut o.properties,
            Object::PLine(o) => &mut o.properties,
            Object::TSurf(o) => &mut o.properties,
        };
        for p in props.iter_mut() {
            *p = p.clone().with_gocad_defaults();
        }
        let (header, meta, props) = match &mut self {
            Object::VSet(o) => (&mut o.header, &mut o.meta, &o.properties),
            Object::PLine(o) => (&mut o.header, &mut o.meta, &o.properties),
            Object::TSurf(o) => (&mut o.header, &mut o.meta, &o.properties),
        };
        // A property without a class header gets the writer's default one.
        let missing = missing_class_headers(props, &meta.class_headers);
        meta.class_headers.extend(missing);
        // Declaration lines kept verbatim give way to the complete set written.
        let has_properties = !props.is_empty();
        meta.extra_lines
            .retain(|l| !superseded_declaration(l, has_properties));
        let name = header.name.clone();
        let values: Vec<(String, String)> = std::iter::once(("name".to_string(), name))
            .chain(header.entries.iter().cloned())
            .collect();
        normalise_separators(&mut header.separators, &values, ":");
        for c in &mut meta.class_headers {
            let values = c.entries.clone();
            normalise_separators(&mut c.separators, &values, ": ");
        }
        if let Object::TSurf(t) = &mut self {
            if t.regions
                .as_ref()
                .is_some_and(|r| r.regions.is_empty() && r.indicators.is_none())
            {
                t.regions = None;
            }
        }
        self
    }
}

/// The separators a written file reads back as: the default and unused keys dropped,
/// trailing spaces dropped where the value is empty (the line is trimmed on read), the
/// first of a key given twice.
fn normalise_separators(
    seps: &mut Vec<(String, String)>,
    values: &[(String, String)],
    default: &str,
) {
    let mut out: Vec<(String, String)> = Vec::new();
    for (k, sep) in seps.iter() {
        let Some((_, v)) = values.iter().find(|(key, _)| key == k) else {
            continue;
        };
        let sep = if v.is_empty() {
            sep.trim_end().to_string()
        } else {
            sep.clone()
        };
        if sep != default && !out.iter().any(|(key, _)| key == k) {
            out.push((k.clone(), sep));
        }
    }
    *seps = out;
}

impl From<VSet> for Object {
    fn from(v: VSet) -> Self {
        Object::VSet(v)
    }
}
impl From<PLine> for Object {
    fn from(v: PLine) -> Self {
        Object::PLine(v)
    }
}
impl From<TSurf> for Object {
    fn from(v: TSurf) -> Self {
        Object::TSurf(v)
    }
}

impl Object {
    /// The header of the object.
    pub fn header(&self) -> &Header {
        match self {
            Object::VSet(o) => &o.header,
            Object::PLine(o) => &o.header,
            Object::TSurf(o) => &o.header,
        }
    }

    /// The object's name.
    pub fn name(&self) -> &str {
        &self.header().name
    }

    /// The GOCAD type word: `VSet`, `PLine` or `TSurf`.
    pub fn kind(&self) -> &'static str {
        match self {
            Object::VSet(_) => "VSet",
            Object::PLine(_) => "PLine",
            Object::TSurf(_) => "TSurf",
        }
    }

    /// The vertices (z up).
    pub fn points(&self) -> &[DVec3] {
        match self {
            Object::VSet(o) => &o.points,
            Object::PLine(o) => &o.points,
            Object::TSurf(o) => &o.points,
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.points().len()
    }

    /// The coordinate system, if any.
    pub fn crs(&self) -> Option<&CoordinateSystem> {
        match self {
            Object::VSet(o) => o.crs.as_ref(),
            Object::PLine(o) => o.crs.as_ref(),
            Object::TSurf(o) => o.crs.as_ref(),
        }
    }

    /// The vertex properties.
    pub fn properties(&self) -> &[Property] {
        match self {
            Object::VSet(o) => &o.properties,
            Object::PLine(o) => &o.properties,
            Object::TSurf(o) => &o.properties,
        }
    }

    /// The metadata block.
    pub fn meta(&self) -> &Metadata {
        match self {
            Object::VSet(o) => &o.meta,
            Object::PLine(o) => &o.meta,
            Object::TSurf(o) => &o.meta,
        }
    }

    /// Number of segments (0 unless a PLine).
    pub fn segment_count(&self) -> usize {
        match self {
            Object::PLine(o) => o.parts.iter().map(|p| p.segments.len()).sum(),
            _ => 0,
        }
    }

    /// Number of triangles (0 unless a TSurf).
    pub fn triangle_count(&self) -> usize {
        match self {
            Object::TSurf(o) => o.parts.iter().map(|p| p.triangles.len()).sum(),
            _ => 0,
        }
    }

    /// Number of parts (`ILINE`s or `TFACE`s; 0 for a VSet).
    pub fn part_count(&self) -> usize {
        match self {
            Object::VSet(_) => 0,
            Object::PLine(o) => o.parts.len(),
            Object::TSurf(o) => o.parts.len(),
        }
    }

    /// Axis-aligned extent `(min, max)` of the vertices, `None` when there are none.
    pub fn extent(&self) -> Option<(DVec3, DVec3)> {
        let pts = self.points();
        let first = *pts.first()?;
        Some(
            pts.iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pline_from_polylines_consecutive_segments() {
        let a = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let b = vec![DVec3::Z, DVec3::ONE];
        let pl = PLine::from_polylines("l", &[a, b]);
        assert_eq!(pl.parts.len(), 2);
        assert_eq!(pl.parts[0].vertices, 0..3);
        assert_eq!(pl.parts[0].segments, vec![[0, 1], [1, 2]]);
        assert_eq!(pl.parts[1].vertices, 3..5);
        assert_eq!(pl.parts[1].segments, vec![[3, 4]]);
        assert_eq!(Object::PLine(pl).segment_count(), 3);
    }

    #[test]
    fn add_property_checks_length_and_name() {
        let mut v = VSet::new("v", vec![DVec3::ZERO; 4]);
        assert!(v.add_property("dip", 1, vec![1.0; 4]).is_ok());
        assert!(v.add_property("dip", 1, vec![1.0; 4]).is_err(), "duplicate");
        assert!(v.add_property("n", 3, vec![1.0; 11]).is_err(), "11 != 12");
        assert!(v.add_property("n", 0, vec![]).is_err(), "esize 0");
        assert!(v.add_property("n", 3, vec![1.0; 12]).is_ok());
        assert_eq!(v.property("n").and_then(|p| p.get(3)), Some(&[1.0; 3][..]));
    }
}
