//! `georibbon._georibbon`: the Rust core of the `georibbon` Python package.
//!
//! Thin: every function converts its arguments, releases the GIL, calls the library
//! through [`adapter`] (the one place that names library signatures, so a change of
//! them at a merge is fixed there), and converts the result. Errors become
//! `georibbon.Error` subclasses carrying the command line's message text
//! ([`georibbon::message_of_error`]).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod adapter;

pyo3::create_exception!(
    _georibbon,
    Error,
    PyException,
    "Any error of georibbon; the message is the command line's."
);
pyo3::create_exception!(
    _georibbon,
    InputError,
    Error,
    "Bad arguments or input data given from Python (no geometry, a DEM array without transform, an unknown option value)."
);
pyo3::create_exception!(
    _georibbon,
    GisError,
    Error,
    "Reading GIS inputs (Shapefile, CSV, DEM), draping or tying failed."
);
pyo3::create_exception!(
    _georibbon,
    GocadError,
    Error,
    "Reading or writing GOCAD ASCII failed."
);
pyo3::create_exception!(
    _georibbon,
    CurveError,
    Error,
    "A curve could not be built or evaluated."
);
pyo3::create_exception!(
    _georibbon,
    PipelineError,
    Error,
    "A pipeline file or options were invalid, or a stage (orient, ribbon, skeleton) failed."
);
pyo3::create_exception!(
    _georibbon,
    SurfaceError,
    Error,
    "A triangle mesh was invalid, or smoothing it (DSI) failed."
);

/// Turn an adapter error into the Python exception of its area.
fn to_py(e: adapter::Failure) -> PyErr {
    use adapter::Area;
    match e.area {
        Area::Input => InputError::new_err(e.message),
        Area::Gis => GisError::new_err(e.message),
        Area::Gocad => GocadError::new_err(e.message),
        Area::Curve => CurveError::new_err(e.message),
        Area::Pipeline => PipelineError::new_err(e.message),
        Area::Surface => SurfaceError::new_err(e.message),
    }
}

/// `(n, 3)` array from points (one copy into a flat buffer, handed to NumPy without
/// another).
fn points_to_py<'py>(py: Python<'py>, pts: &[glam::DVec3]) -> Bound<'py, PyArray2<f64>> {
    flat_to_py(py, adapter::flatten(pts), 3)
}

fn flat_to_py<'py>(py: Python<'py>, flat: Vec<f64>, cols: usize) -> Bound<'py, PyArray2<f64>> {
    let rows = flat.len() / cols;
    Array2::from_shape_vec((rows, cols), flat)
        .expect("flat buffer of rows * cols values")
        .into_pyarray(py)
}

fn indices_to_py<'py, const K: usize>(
    py: Python<'py>,
    idx: &[[usize; K]],
) -> Bound<'py, PyArray2<u64>> {
    let flat: Vec<u64> = idx.iter().flatten().map(|&i| i as u64).collect();
    Array2::from_shape_vec((idx.len(), K), flat)
        .expect("flat buffer of rows * K values")
        .into_pyarray(py)
}

/// A map line from the x, y columns of an `(n, k >= 2)` array: straight from the
/// buffer when it is C-contiguous (the usual NumPy layout), else row by row.
fn line_of(v: &numpy::ndarray::ArrayView2<'_, f64>) -> geo::LineString<f64> {
    let k = v.ncols();
    if k < 2 {
        return geo::LineString(Vec::new());
    }
    let coords: Vec<geo::Coord<f64>> = match v.as_slice() {
        Some(flat) => flat
            .chunks_exact(k)
            .map(|r| geo::Coord { x: r[0], y: r[1] })
            .collect(),
        None => v
            .rows()
            .into_iter()
            .map(|r| geo::Coord { x: r[0], y: r[1] })
            .collect(),
    };
    geo::LineString(coords)
}

/// Points from an `(n, 2)` or `(n, 3)` float array.
fn points_from_py(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<glam::DVec3>> {
    let v = a.as_array();
    let cols = v.ncols();
    if cols != 3 {
        return Err(InputError::new_err(format!(
            "{what}: an (n, 3) array of x, y, z is needed, got shape ({}, {cols})",
            v.nrows()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| glam::DVec3::new(r[0], r[1], r[2]))
        .collect())
}

/// A DEM held in memory: read once from a file (`Dem.open`) or built from an array
/// and its north-up transform (`Dem.from_array`).
#[pyclass(frozen, module = "georibbon._georibbon")]
struct Dem {
    inner: adapter::DemHandle,
}

#[pymethods]
impl Dem {
    /// Read a DEM file (ESRI ASCII grid `.asc`, GeoTIFF `.tif`) with the CLI's reader.
    #[staticmethod]
    fn open(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Dem> {
        let inner = py
            .detach(|| adapter::DemHandle::open(&path))
            .map_err(to_py)?;
        Ok(Dem { inner })
    }

    /// A DEM from a 2D array (row 0 = north) and the top-left corner `x0, y0` and cell
    /// sizes `dx > 0`, `dy < 0`.
    #[staticmethod]
    #[pyo3(signature = (array, x0, y0, dx, dy, nodata=None, crs_wkt=None, epsg=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_array(
        array: PyReadonlyArray2<'_, f64>,
        x0: f64,
        y0: f64,
        dx: f64,
        dy: f64,
        nodata: Option<f64>,
        crs_wkt: Option<String>,
        epsg: Option<u32>,
    ) -> PyResult<Dem> {
        let v = array.as_array();
        let (nrows, ncols) = (v.nrows(), v.ncols());
        let data: Vec<f64> = match v.as_slice() {
            Some(s) => s.to_vec(),
            None => v.iter().copied().collect(),
        };
        let inner = adapter::DemHandle::from_parts(
            ncols,
            nrows,
            [x0, y0, dx, dy],
            data,
            nodata,
            crs_wkt,
            epsg,
        )
        .map_err(to_py)?;
        Ok(Dem { inner })
    }

    /// `(ncols, nrows)`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        self.inner.shape()
    }

    /// `(x0, y0, dx, dy)`: the top-left corner and the cell sizes.
    #[getter]
    fn transform(&self) -> [f64; 4] {
        self.inner.transform()
    }

    /// The EPSG code, when known.
    #[getter]
    fn epsg(&self) -> Option<u32> {
        self.inner.epsg()
    }

    /// The CRS as WKT, when known.
    #[getter]
    fn crs_wkt(&self) -> Option<String> {
        self.inner.crs_wkt()
    }

    /// The file it was read from, or `None` for an array.
    #[getter]
    fn path(&self) -> Option<String> {
        self.inner.path.clone()
    }

    /// The name used in messages: the file, or `(array)`.
    #[getter]
    fn label(&self) -> String {
        self.inner.label()
    }

    /// For a tiled GeoTIFF opened by path (decoded tile by tile as traces touch it):
    /// `(tiles in the file, tiles decoded so far, most tiles held at once)`; `None` for
    /// a DEM held whole.
    #[getter]
    fn tiles(&self) -> Option<(usize, u64, usize)> {
        self.inner.tiles()
    }
}

/// Drape lines (each an `(n, 2)` or `(n, 3)` array of map coordinates) on a DEM.
/// Returns the draped pieces as `(m, 3)` arrays and, for each piece, the index of its
/// line (with `outside="split"` a line may give several pieces or none).
#[pyfunction]
#[allow(clippy::type_complexity)]
#[pyo3(signature = (lines, dem, labels=None, spacing=None, outside="error", sampling="bilinear", z_offset=0.0))]
#[allow(clippy::too_many_arguments)]
fn drape_lines<'py>(
    py: Python<'py>,
    lines: Vec<PyReadonlyArray2<'py, f64>>,
    dem: &Dem,
    labels: Option<Vec<String>>,
    spacing: Option<f64>,
    outside: &str,
    sampling: &str,
    z_offset: f64,
) -> PyResult<(Vec<Bound<'py, PyArray2<f64>>>, Vec<usize>, usize)> {
    let opts = adapter::drape_options(spacing, outside, sampling, z_offset).map_err(to_py)?;
    let mut geo_lines = Vec::with_capacity(lines.len());
    for (k, a) in lines.iter().enumerate() {
        let v = a.as_array();
        if v.ncols() < 2 {
            return Err(InputError::new_err(format!(
                "line {}: an (n, 2) array of x, y is needed, got shape ({}, {})",
                k + 1,
                v.nrows(),
                v.ncols()
            )));
        }
        geo_lines.push(line_of(&v));
    }
    let out = py
        .detach(|| adapter::drape_all(&dem.inner, &geo_lines, labels.as_deref(), &opts))
        .map_err(to_py)?;
    let arrays = out
        .pieces
        .into_iter()
        .map(|flat| flat_to_py(py, flat, 3))
        .collect();
    Ok((arrays, out.line_of_piece, out.dropped))
}

/// `georibbon drape` of a traces file in memory: pieces, each piece's
/// `(feature, part, piece)` (0-based), trace ids, warnings.
#[pyfunction]
#[pyo3(signature = (traces, dem, options=None))]
#[allow(clippy::type_complexity)]
fn drape_file<'py>(
    py: Python<'py>,
    traces: std::path::PathBuf,
    dem: std::path::PathBuf,
    options: Option<std::collections::HashMap<String, String>>,
) -> PyResult<(
    Vec<Bound<'py, PyArray2<f64>>>,
    Vec<(usize, usize, usize)>,
    Vec<String>,
    Vec<String>,
)> {
    let opts = options.unwrap_or_default();
    let d = py
        .detach(|| adapter::drape_file(&traces, &dem, &opts))
        .map_err(to_py)?;
    let arrays = d.pieces.into_iter().map(|f| flat_to_py(py, f, 3)).collect();
    Ok((arrays, d.at, d.ids, d.warnings))
}

/// The rows of `georibbon tie` as columns (a dict of lists).
#[pyfunction]
#[pyo3(signature = (traces, stations, buffer, dem=None, max_angle=None, all=false, options=None))]
#[allow(clippy::too_many_arguments)]
fn tie_table<'py>(
    py: Python<'py>,
    traces: std::path::PathBuf,
    stations: std::path::PathBuf,
    buffer: f64,
    dem: Option<std::path::PathBuf>,
    max_angle: Option<f64>,
    all: bool,
    options: Option<std::collections::HashMap<String, String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options.unwrap_or_default();
    let t = py
        .detach(|| {
            adapter::tie_table(
                &traces,
                &stations,
                dem.as_deref(),
                buffer,
                max_angle,
                all,
                &opts,
            )
        })
        .map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("station_id", t.station_id)?;
    d.set_item("trace_id", t.trace_id)?;
    d.set_item("part", t.part)?;
    d.set_item("piece", t.piece)?;
    d.set_item("s", t.s)?;
    d.set_item("distance", t.distance)?;
    d.set_item("side", t.side)?;
    d.set_item("angle", t.angle)?;
    d.set_item("x", t.x)?;
    d.set_item("y", t.y)?;
    d.set_item("foot_x", t.foot_x)?;
    d.set_item("foot_y", t.foot_y)?;
    d.set_item("foot_z", t.foot_z)?;
    d.set_item("warnings", t.warnings)?;
    Ok(d)
}

/// A GOCAD-like object as a dict: kind, name, vertices, triangles / segments,
/// properties (name -> (n, esize) array).
fn object_to_py<'py>(py: Python<'py>, o: &adapter::Obj) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", o.kind)?;
    d.set_item("name", &o.name)?;
    d.set_item("vertices", points_to_py(py, &o.points))?;
    if let Some(t) = &o.triangles {
        d.set_item("triangles", indices_to_py(py, t))?;
    }
    if let Some(s) = &o.segments {
        d.set_item("segments", indices_to_py(py, s))?;
    }
    let props = PyDict::new(py);
    for (name, esize, values) in &o.properties {
        props.set_item(name, flat_to_py(py, values.clone(), *esize))?;
    }
    d.set_item("properties", props)?;
    Ok(d)
}

fn objects_to_py<'py>(py: Python<'py>, objs: &[adapter::Obj]) -> PyResult<Vec<Bound<'py, PyDict>>> {
    objs.iter().map(|o| object_to_py(py, o)).collect()
}

/// Build the model of a pipeline configuration (TOML text, paths relative to
/// `base_dir`) in memory, writing nothing: a dict with `ribbons`, `solids`, `traces`,
/// `stations`, `skeleton` (dict or None) and `report` (JSON text).
#[pyfunction]
#[pyo3(signature = (toml_text, base_dir, name))]
fn build_model<'py>(
    py: Python<'py>,
    toml_text: String,
    base_dir: std::path::PathBuf,
    name: std::path::PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let m = py
        .detach(|| adapter::build_model(&toml_text, &base_dir, &name))
        .map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("ribbons", objects_to_py(py, &m.ribbons)?)?;
    d.set_item("ribbon_traces", m.ribbon_traces)?;
    d.set_item("solids", objects_to_py(py, &m.solids)?)?;
    d.set_item("traces", object_to_py(py, &m.traces)?)?;
    d.set_item("stations", object_to_py(py, &m.stations)?)?;
    match &m.skeleton {
        Some(objs) => d.set_item("skeleton", objects_to_py(py, objs)?)?,
        None => d.set_item("skeleton", py.None())?,
    }
    d.set_item("report", m.report_json)?;
    Ok(d)
}

/// Run a pipeline file (as `georibbon run FILE [--out-dir DIR]`), or TOML text whose
/// paths are relative to `base_dir`; writes the outputs and returns the report as JSON.
#[pyfunction]
#[pyo3(signature = (path=None, toml_text=None, base_dir=None, out_dir=None))]
fn run_pipeline(
    py: Python<'_>,
    path: Option<std::path::PathBuf>,
    toml_text: Option<String>,
    base_dir: Option<std::path::PathBuf>,
    out_dir: Option<std::path::PathBuf>,
) -> PyResult<String> {
    py.detach(|| {
        adapter::run_pipeline(
            path.as_deref(),
            toml_text.as_deref(),
            base_dir.as_deref(),
            out_dir.as_deref(),
        )
    })
    .map_err(to_py)
}

/// Read every object of a GOCAD ASCII file.
#[pyfunction]
fn gocad_read<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let objs = py.detach(|| adapter::gocad_read(&path)).map_err(to_py)?;
    objects_to_py(py, &objs)
}

/// One object for [`gocad_write`] / [`dsi`]: kind, name, vertices, triangles or
/// segments, properties.
#[derive(FromPyObject)]
struct ObjIn<'py> {
    #[pyo3(item)]
    kind: String,
    #[pyo3(item)]
    name: String,
    #[pyo3(item)]
    vertices: PyReadonlyArray2<'py, f64>,
    #[pyo3(item)]
    elements: Option<PyReadonlyArray2<'py, i64>>,
    #[pyo3(item)]
    properties: Vec<(String, PyReadonlyArray2<'py, f64>)>,
}

fn obj_from_py(o: &ObjIn<'_>) -> PyResult<adapter::Obj> {
    let points = points_from_py(&o.vertices, &format!("object {:?} vertices", o.name))?;
    let mut obj = adapter::Obj {
        kind: "VSet",
        name: o.name.clone(),
        points,
        triangles: None,
        segments: None,
        properties: Vec::new(),
    };
    let elements = |k: usize| -> PyResult<Vec<Vec<usize>>> {
        let Some(e) = &o.elements else {
            return Err(InputError::new_err(format!(
                "object {:?} ({}): needs its {}",
                o.name,
                o.kind,
                if k == 3 { "triangles" } else { "segments" }
            )));
        };
        let v = e.as_array();
        if v.ncols() != k {
            return Err(InputError::new_err(format!(
                "object {:?}: an (m, {k}) index array is needed, got shape ({}, {})",
                o.name,
                v.nrows(),
                v.ncols()
            )));
        }
        let n = obj.points.len();
        v.rows()
            .into_iter()
            .enumerate()
            .map(|(r, row)| {
                row.iter()
                    .map(|&i| {
                        usize::try_from(i).ok().filter(|&i| i < n).ok_or_else(|| {
                            InputError::new_err(format!(
                                "object {:?}, element {}: vertex index {i} is not in 0..{n}",
                                o.name,
                                r + 1
                            ))
                        })
                    })
                    .collect()
            })
            .collect()
    };
    match o.kind.as_str() {
        "TSurf" => {
            obj.kind = "TSurf";
            obj.triangles = Some(elements(3)?.iter().map(|t| [t[0], t[1], t[2]]).collect());
        }
        "PLine" => {
            obj.kind = "PLine";
            obj.segments = Some(elements(2)?.iter().map(|s| [s[0], s[1]]).collect());
        }
        "VSet" => {}
        other => {
            return Err(InputError::new_err(format!(
                "object {:?}: kind {other:?} is not one of TSurf, PLine, VSet",
                o.name
            )))
        }
    }
    for (name, a) in &o.properties {
        let v = a.as_array();
        if v.nrows() != obj.points.len() {
            return Err(InputError::new_err(format!(
                "object {:?}, property {name:?}: {} rows for {} vertices",
                o.name,
                v.nrows(),
                obj.points.len()
            )));
        }
        obj.properties
            .push((name.clone(), v.ncols(), v.iter().copied().collect()));
    }
    Ok(obj)
}

/// Write objects to a GOCAD ASCII file (atomically).
#[pyfunction]
fn gocad_write<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    objects: Vec<ObjIn<'py>>,
) -> PyResult<()> {
    let objs: Vec<adapter::Obj> = objects.iter().map(obj_from_py).collect::<PyResult<_>>()?;
    py.detach(|| adapter::gocad_write(&path, &objs))
        .map_err(to_py)
}

/// Smooth a triangle mesh by Discrete Smooth Interpolation; returns the new vertices.
#[pyfunction]
#[pyo3(signature = (mesh, options=None))]
fn dsi<'py>(
    py: Python<'py>,
    mesh: ObjIn<'py>,
    options: Option<std::collections::HashMap<String, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let obj = obj_from_py(&mesh)?;
    let opts = options.unwrap_or_default();
    let pts = py.detach(|| adapter::dsi(&obj, &opts)).map_err(to_py)?;
    Ok(points_to_py(py, &pts))
}

/// A fitted curve (Bézier, rational Bézier, C1, C2, rational C2, G2).
#[pyclass(frozen, module = "georibbon._georibbon")]
struct Curve {
    inner: adapter::CurveHandle,
}

#[pymethods]
impl Curve {
    /// Fit a curve of `kind` through `nodes` ((n, 3)); `options` as in `georibbon curve`.
    #[new]
    #[pyo3(signature = (nodes, kind, closed=false, options=None, weights=None, tension=None, bias=None, continuity=None, start_tangent=None, end_tangent=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        nodes: PyReadonlyArray2<'_, f64>,
        kind: &str,
        closed: bool,
        options: Option<std::collections::HashMap<String, String>>,
        weights: Option<PyReadonlyArray1<'_, f64>>,
        tension: Option<PyReadonlyArray1<'_, f64>>,
        bias: Option<PyReadonlyArray1<'_, f64>>,
        continuity: Option<PyReadonlyArray1<'_, f64>>,
        start_tangent: Option<[f64; 3]>,
        end_tangent: Option<[f64; 3]>,
    ) -> PyResult<Curve> {
        let pts = points_from_py(&nodes, "nodes")?;
        let v = |a: &Option<PyReadonlyArray1<'_, f64>>| a.as_ref().map(|a| a.as_array().to_vec());
        let spec = adapter::CurveSpec {
            kind: kind.to_string(),
            closed,
            options: options.unwrap_or_default(),
            weights: v(&weights),
            tension: v(&tension),
            bias: v(&bias),
            continuity: v(&continuity),
            start_tangent,
            end_tangent,
        };
        let inner = adapter::CurveHandle::build(&pts, &spec).map_err(to_py)?;
        Ok(Curve { inner })
    }

    /// The parameter domain `(t0, t1)`.
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    /// Whether the curve is closed.
    fn is_closed(&self) -> bool {
        self.inner.is_closed()
    }

    /// Points at the parameters `t` (a 1D array): an `(n, 3)` array.
    fn eval_many<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray2<f64>> {
        let ts = t.as_array().to_vec();
        let pts = py.detach(|| self.inner.eval_many(&ts));
        points_to_py(py, &pts)
    }

    /// Derivatives of `order` at the parameters `t`: an `(n, 3)` array.
    fn derivative_many<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        order: usize,
    ) -> Bound<'py, PyArray2<f64>> {
        let ts = t.as_array().to_vec();
        let pts = self.inner.derivative_many(&ts, order);
        points_to_py(py, &pts)
    }

    /// `(t, points)` of `georibbon curve --samples n [--by-arc-length]`, or with
    /// `tolerance`, of `--tolerance T`.
    #[pyo3(signature = (n=None, by_arc_length=false, tolerance=None))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        n: Option<usize>,
        by_arc_length: bool,
        tolerance: Option<f64>,
    ) -> PyResult<(Vec<f64>, Bound<'py, PyArray2<f64>>)> {
        let (t, pts) = py
            .detach(|| self.inner.sample(n, by_arc_length, tolerance))
            .map_err(to_py)?;
        Ok((t, points_to_py(py, &pts)))
    }

    /// Arc length to `accuracy`.
    #[pyo3(signature = (accuracy=1e-9))]
    fn length(&self, accuracy: f64) -> PyResult<f64> {
        self.inner.length(accuracy).map_err(to_py)
    }

    /// The intermediate (phantom) Bézier nodes, `(m, 3)`.
    fn intermediate_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_py(py, &self.inner.intermediate_nodes())
    }

    /// The exact NURBS: `(degree, knots, control_points (m, 3), weights (m,))`.
    fn to_nurbs<'py>(
        &self,
        py: Python<'py>,
    ) -> (usize, Vec<f64>, Bound<'py, PyArray2<f64>>, Vec<f64>) {
        let n = self.inner.to_nurbs();
        (n.0, n.1, points_to_py(py, &n.2), n.3)
    }
}

/// Seconds of each of `repeats` calls of the Rust drape alone (the lines converted
/// once, outside the timing), for comparing the cost of a call from Python with the
/// Rust-side time (`python/examples/bench_drape.py`).
#[pyfunction]
#[pyo3(signature = (lines, dem, spacing=None, repeats=5))]
fn _time_drape_rust(
    py: Python<'_>,
    lines: Vec<PyReadonlyArray2<'_, f64>>,
    dem: &Dem,
    spacing: Option<f64>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    let opts = adapter::drape_options(spacing, "error", "bilinear", 0.0).map_err(to_py)?;
    let geo_lines: Vec<geo::LineString<f64>> =
        lines.iter().map(|a| line_of(&a.as_array())).collect();
    py.detach(|| {
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let t0 = std::time::Instant::now();
            let n = adapter::drape_points_only(&dem.inner, &geo_lines, &opts)?;
            times.push(t0.elapsed().as_secs_f64());
            std::hint::black_box(n);
        }
        Ok(times)
    })
    .map_err(to_py)
}

/// The library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _georibbon(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("GisError", py.get_type::<GisError>())?;
    m.add("GocadError", py.get_type::<GocadError>())?;
    m.add("CurveError", py.get_type::<CurveError>())?;
    m.add("PipelineError", py.get_type::<PipelineError>())?;
    m.add("SurfaceError", py.get_type::<SurfaceError>())?;
    m.add_class::<Dem>()?;
    m.add_class::<Curve>()?;
    m.add_function(wrap_pyfunction!(drape_lines, m)?)?;
    m.add_function(wrap_pyfunction!(tie_table, m)?)?;
    m.add_function(wrap_pyfunction!(drape_file, m)?)?;
    m.add_function(wrap_pyfunction!(build_model, m)?)?;
    m.add_function(wrap_pyfunction!(run_pipeline, m)?)?;
    m.add_function(wrap_pyfunction!(gocad_read, m)?)?;
    m.add_function(wrap_pyfunction!(gocad_write, m)?)?;
    m.add_function(wrap_pyfunction!(dsi, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(_time_drape_rust, m)?)?;
    Ok(())
}
