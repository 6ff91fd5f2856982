//! A synthetic geological map of any size, from a fixed seed: traces on a grid of
//! slots, strike/dip stations near them, and an analytic DEM under them. Used by the
//! national-scale workload (`examples/national.rs`), the scaling plot
//! (`examples/scaling_plot.rs`) and the tests that run the flow at size or cut a map
//! into tiles.
//!
//! Layout: the DEM covers a square of `dem_cells * cell` metres; the traces sit one per
//! slot of a `side x side` grid (`side = ceil(sqrt(traces))`), each a gently waving
//! line along x with vertices `step` apart (less than a cell, so draping at the cell
//! size adds no vertex). Slots are separated by gaps wider than twice the tie buffer,
//! and every station lies within `0.8 * buffer` of the trace it was made for, so a
//! station ties to that trace and no other: a map cut along slot columns gives the same
//! ties, ribbons and objects tile by tile as whole.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::demo::SplitMix64;
use crate::gis::dem::TiffSampleType;
use crate::gis::{self, AttrValue, Dem, GeoTransform, GisError, Trace};

fn io_err(path: &Path, source: std::io::Error) -> GisError {
    GisError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// EPSG code of the synthetic map's CRS (WGS 84 / UTM zone 32N).
pub const EPSG: u32 = 32632;

/// The size and seed of a synthetic map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSpec {
    /// Number of traces.
    pub traces: usize,
    /// Vertices per trace (at least 2).
    pub vertices: usize,
    /// Number of stations (spread evenly over the traces).
    pub stations: usize,
    /// DEM cells along each side.
    pub dem_cells: usize,
    /// DEM cell size, metres.
    pub cell: f64,
    /// The seed of every random choice.
    pub seed: u64,
}

impl MapSpec {
    /// The national-scale workload: 100,000 traces of 100 vertices (10 million
    /// vertices), 1 million stations, a 20,000 x 20,000 DEM of 25 m cells (500 km
    /// square).
    pub fn national() -> Self {
        MapSpec {
            traces: 100_000,
            vertices: 100,
            stations: 1_000_000,
            dem_cells: 20_000,
            cell: 25.0,
            seed: 13,
        }
    }

    /// The western corner of the DEM (x of its left edge), metres.
    pub fn x0(&self) -> f64 {
        400_000.0
    }

    /// The southern edge of the DEM, metres.
    pub fn y0(&self) -> f64 {
        5_000_000.0
    }

    /// The DEM's side, metres.
    pub fn extent(&self) -> f64 {
        self.dem_cells as f64 * self.cell
    }

    /// Slots along each side of the traces' grid.
    pub fn side(&self) -> usize {
        ((self.traces as f64).sqrt().ceil() as usize).max(1)
    }

    /// The side of one slot, metres (the DEM less a margin of 2 cells each side).
    pub fn slot(&self) -> f64 {
        (self.extent() - 4.0 * self.cell) / self.side() as f64
    }

    /// The distance between consecutive vertices of a trace, metres: at most 0.8 cell
    /// and at most 0.8 slot over the trace.
    pub fn step(&self) -> f64 {
        let n = (self.vertices.max(2) - 1) as f64;
        (0.8 * self.cell).min(0.8 * self.slot() / n)
    }

    /// The tie buffer, metres: 50, or less where the slots are small (always under a
    /// twentieth of a slot, so the gaps between traces are wider than twice it).
    pub fn buffer(&self) -> f64 {
        50.0_f64.min(0.05 * self.slot())
    }

    /// The slot column (0-based, west to east) of trace `i`.
    pub fn column_of(&self, i: usize) -> usize {
        i % self.side()
    }
}

/// The analytic elevation of the synthetic DEM at a map point, metres: long waves of
/// some hundred metres and a short ripple.
pub fn elevation(x: f64, y: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    600.0
        + 250.0 * (tau * x / 37_000.0).sin() * (tau * y / 53_000.0).cos()
        + 40.0 * (tau * (x + y) / 4_100.0).sin()
        + 6.0 * (tau * (x - 2.0 * y) / 900.0).cos()
}

/// One synthetic trace: its map vertices and the orientation of the beds along it.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticTrace {
    /// Map vertices (x east, y north).
    pub points: Vec<(f64, f64)>,
    /// Dip, degrees.
    pub dip: f64,
    /// Dip direction, degrees.
    pub dip_direction: f64,
}

/// One synthetic station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticStation {
    /// The trace it was made for.
    pub trace: usize,
    /// Map position.
    pub x: f64,
    /// Map position.
    pub y: f64,
    /// Dip, degrees.
    pub dip: f64,
    /// Dip direction, degrees.
    pub dip_direction: f64,
}

/// The traces of `spec`, in order (trace `i` in slot row `i / side`, column
/// `i % side`).
pub fn traces(spec: &MapSpec) -> Vec<SyntheticTrace> {
    let mut rng = SplitMix64::new(spec.seed);
    let side = spec.side();
    let slot = spec.slot();
    let step = spec.step();
    let n = spec.vertices.max(2);
    let length = step * (n - 1) as f64;
    (0..spec.traces)
        .map(|i| {
            let (row, col) = (i / side, i % side);
            let sx = spec.x0() + 2.0 * spec.cell + col as f64 * slot;
            let sy = spec.y0() + 2.0 * spec.cell + row as f64 * slot;
            // Start within the slot so that the whole trace and its wave fit.
            let x_start = sx + rng.range(0.05, 0.95 - length / slot).max(0.05) * slot;
            let y_mid = sy + rng.range(0.3, 0.7) * slot;
            let amp = rng.range(0.02, 0.08) * slot;
            let waves = rng.range(0.5, 2.0);
            let phase = rng.range(0.0, std::f64::consts::TAU);
            let points = (0..n)
                .map(|k| {
                    let t = k as f64 / (n - 1) as f64;
                    let y = y_mid + amp * (std::f64::consts::TAU * waves * t + phase).sin();
                    (x_start + step * k as f64, y)
                })
                .collect();
            let dip = rng.range(15.0, 70.0);
            // Beds dip roughly north or south, across the traces.
            let dip_direction =
                if rng.uniform() < 0.5 { 0.0 } else { 180.0 } + rng.range(-25.0, 25.0);
            SyntheticTrace {
                points,
                dip,
                dip_direction: dip_direction.rem_euclid(360.0),
            }
        })
        .collect()
}

/// The stations of `spec`: station `j` belongs to trace `j % traces`, at a random
/// vertex of it, moved across it by at most `0.8 * buffer`, with the trace's
/// orientation give or take 5 degrees.
pub fn stations(spec: &MapSpec, traces: &[SyntheticTrace]) -> Vec<SyntheticStation> {
    let mut rng = SplitMix64::new(spec.seed ^ 0x5747_4154_494f_4e53);
    let b = 0.8 * spec.buffer();
    (0..spec.stations)
        .map(|j| {
            let ti = j % traces.len().max(1);
            let t = &traces[ti];
            let k = (rng.uniform() * t.points.len() as f64) as usize;
            let k = k.min(t.points.len() - 1);
            let (x, y) = t.points[k];
            SyntheticStation {
                trace: ti,
                x: x + rng.range(-0.3, 0.3) * b,
                y: y + rng.range(-0.9, 0.9) * b,
                dip: (t.dip + rng.range(-5.0, 5.0)).clamp(1.0, 89.0),
                dip_direction: (t.dip_direction + rng.range(-5.0, 5.0)).rem_euclid(360.0),
            }
        })
        .collect()
}

/// The DEM of `spec` in memory (cell centres sampled from [`elevation`]).
pub fn dem(spec: &MapSpec) -> Result<Dem, GisError> {
    let n = spec.dem_cells;
    let t = GeoTransform {
        x0: spec.x0(),
        y0: spec.y0() + spec.extent(),
        dx: spec.cell,
        dy: -spec.cell,
    };
    let mut data = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            let (x, y) = t.cell_centre(r, c);
            data.push(elevation(x, y));
        }
    }
    Ok(Dem::new(n, n, t, data)?.with_epsg(Some(EPSG)))
}

/// The WKT of [`EPSG`], for `.prj` files.
pub fn prj() -> Option<String> {
    gis::Crs::from_epsg(EPSG).ok().map(|c| c.wkt)
}

/// Which traces to write: all, or those whose slot column is in a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tile {
    /// The whole map.
    All,
    /// Slot columns `from..to` (west to east).
    Columns(usize, usize),
}

impl Tile {
    fn holds(self, spec: &MapSpec, trace: usize) -> bool {
        match self {
            Tile::All => true,
            Tile::Columns(a, b) => (a..b).contains(&spec.column_of(trace)),
        }
    }
}

/// Write the traces of `tile` as a Polyline Shapefile `traces.shp` (field `id`:
/// `T{i}`, plus `dip` and `dip_dir` for reference) and its stations as `stations.csv`
/// (`id,x,y,dip,dip_direction`), both with a `.prj`, into `dir`. Returns the paths.
pub fn write_vectors(
    dir: &Path,
    spec: &MapSpec,
    traces: &[SyntheticTrace],
    stations: &[SyntheticStation],
    tile: Tile,
) -> Result<(PathBuf, PathBuf), GisError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let prj = prj();
    let shp = dir.join("traces.shp");
    let recs: Vec<Trace> = traces
        .iter()
        .enumerate()
        .filter(|(i, _)| tile.holds(spec, *i))
        .map(|(i, t)| Trace {
            id: format!("T{i}"),
            feature: i,
            part: 0,
            attrs: vec![
                ("id".to_string(), AttrValue::Text(format!("T{i}"))),
                ("dip".to_string(), AttrValue::Number(t.dip.round())),
                (
                    "dip_dir".to_string(),
                    AttrValue::Number(t.dip_direction.round()),
                ),
            ],
            line: geo::LineString::from(t.points.clone()),
            z: None,
        })
        .collect();
    gis::write_traces(&shp, &recs, prj.as_deref())?;
    drop(recs);
    let csv = dir.join("stations.csv");
    crate::fsutil::write_atomic::<GisError, _>(&csv, |f| {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
        let io = |e| io_err(&csv, e);
        w.write_all(b"id,x,y,dip,dip_direction\n").map_err(io)?;
        let mut line = Vec::with_capacity(96);
        for (j, s) in stations.iter().enumerate() {
            if !tile.holds(spec, s.trace) {
                continue;
            }
            line.clear();
            line.extend_from_slice(format!("S{j},").as_bytes());
            for (k, v) in [s.x, s.y, s.dip, s.dip_direction].into_iter().enumerate() {
                if k > 0 {
                    line.push(b',');
                }
                // Millimetres and hundredths of a degree: what a survey gives.
                let scale = if k < 2 { 1e3 } else { 1e2 };
                line.extend_from_slice(format!("{}", (v * scale).round() / scale).as_bytes());
            }
            line.push(b'\n');
            w.write_all(&line).map_err(io)?;
        }
        w.flush().map_err(io)
    })?;
    if let Some(p) = &prj {
        std::fs::write(dir.join("stations.prj"), p).map_err(|e| io_err(dir, e))?;
    }
    Ok((shp, csv))
}

/// Write the DEM of `spec` as a float32 GeoTIFF (held whole in memory while written:
/// for small maps; the national workload writes a tiled one).
pub fn write_dem_geotiff(path: &Path, spec: &MapSpec) -> Result<(), GisError> {
    dem(spec)?.write_geotiff_with(path, TiffSampleType::F32)
}

/// Write the DEM of `spec` as a tiled, deflate-compressed float32 GeoTIFF of 256 x 256
/// tiles, computed tile by tile (one tile in memory at a time, any size of DEM).
pub fn write_dem_tiled(path: &Path, spec: &MapSpec) -> Result<(), GisError> {
    let t = GeoTransform {
        x0: spec.x0(),
        y0: spec.y0() + spec.extent(),
        dx: spec.cell,
        dy: -spec.cell,
    };
    let layout = gis::TiledLayout::new(spec.dem_cells, spec.dem_cells, t)
        .with_tile(256)
        .with_compression(gis::TiffCompression::Deflate)
        .with_epsg(Some(EPSG));
    gis::write_geotiff_tiled(path, &layout, |r0, c0, w, h, buf| {
        for r in 0..h {
            for c in 0..w {
                let (x, y) = t.cell_centre(r0 + r, c0 + c);
                buf[r * w + c] = elevation(x, y) as f32;
            }
        }
        Ok(())
    })
}

/// The pipeline file of a synthetic map: stations tied within [`MapSpec::buffer`],
/// ribbons 100 m down the dip in 5 rows (25 m apart), every output in `out`.
pub fn pipeline_toml(spec: &MapSpec, dem: &Path) -> String {
    format!(
        "# A synthetic map (georibbon::synthetic), seed {seed}.\n\
         name = \"synthetic\"\n\n\
         [inputs]\n\
         traces = \"traces.shp\"\n\
         stations = \"stations.csv\"\n\
         dem = {dem:?}\n\n\
         [tie]\n\
         buffer = {buffer}\n\n\
         [ribbon]\n\
         width = 100.0\n\
         row_spacing = 25.0\n\n\
         [output]\n\
         dir = \"out\"\n",
        seed = spec.seed,
        dem = dem.display().to_string(),
        buffer = spec.buffer(),
    )
}
