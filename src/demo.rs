//! The synthetic demo model: a DEM with hills and valleys, a plunging, inclined
//! anticline–syncline pair (one limb overturned) and a fault, all defined analytically,
//! so that what georibbon reconstructs from the map can be measured against the truth.
//!
//! `cargo run --release --example make_demo` writes the demo data set
//! (`testdata/demo/`) from this model; the tests use the same model to measure how far
//! the ribbons are from the true horizons.
//!
//! # The horizons
//! Each horizon `h` is the zero set of a stratigraphic function
//!
//! ```text
//! F_h(x, y, z) = z - zref_h - A cos(k (x - xc - c (z - zc))) - p (y - yc)
//! ```
//!
//! which increases upward (towards younger beds), so `∇F` is the way-up normal. `k` is
//! 2π over the wavelength, `p` the tangent of the plunge (the fold axis trends north and
//! plunges south), and the shear `c` inclines the axial planes; where
//! `A k c sin(..) > 1` the limb is rotated past vertical (overturned: `∇F` points down).
//! The map trace of a horizon is where it meets the topography, `F_h(x, y, D(x, y)) = 0`,
//! found by marching squares on the DEM grid.
//!
//! The fault is a plane (no displacement: the demo's horizons are not offset by it).
//!
//! # The map sheets
//! The fold's wavelength (5 km) puts its synclines near the edges of the original 6 km
//! sheet, on which the anticline is mapped on both limbs but no syncline is. The DEM
//! runs 2 km further east, and on the eastern sheet (east of the anticline's axis to the
//! east edge) a third, younger horizon (`top_A`, index 2) is mapped: its eastern
//! syncline crops out on both limbs from the south edge to its closure, for the skeleton
//! (`[skeleton]` in `testdata/demo/pipeline.toml`), whose true depth line is
//! [`FoldModel::trough`]. `top_B`, `top_C` and the fault are mapped on the original
//! sheet only ([`DemoModel::sheet_cols`]), so their traces, stations and ribbons are
//! what they were before the strip was added.
//!
//! Random numbers come from SplitMix64 (a few lines written here, so the data set is
//! reproducible bit for bit forever, whatever a random-number crate does next).

use glam::DVec3;

use crate::orient::Orientation;

/// SplitMix64: a small, well-known generator; enough for synthetic test data.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[a, b)`.
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The analytic folded horizons (see the module docs for the formula).
#[derive(Debug, Clone, PartialEq)]
pub struct FoldModel {
    /// Map centre x (easting), metres.
    pub xc: f64,
    /// Map centre y (northing), metres.
    pub yc: f64,
    /// Reference elevation of the shear, metres.
    pub zc: f64,
    /// Reference elevation of each horizon at the centre line, metres.
    pub zref: Vec<f64>,
    /// Fold amplitude, metres.
    pub amplitude: f64,
    /// Fold wavelength, metres.
    pub wavelength: f64,
    /// Shear of the axial planes (horizontal metres per vertical metre).
    pub shear: f64,
    /// Tangent of the plunge; the horizons rise northward by this gradient.
    pub plunge_gradient: f64,
}

impl FoldModel {
    fn k(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.wavelength
    }
    fn phase(&self, p: DVec3) -> f64 {
        self.k() * (p.x - self.xc - self.shear * (p.z - self.zc))
    }
    /// The stratigraphic function of horizon `h` (zero on the horizon, positive above).
    pub fn scalar(&self, h: usize, p: DVec3) -> f64 {
        p.z - self.zref[h]
            - self.amplitude * self.phase(p).cos()
            - self.plunge_gradient * (p.y - self.yc)
    }
    /// Its gradient: the (unnormalised) way-up normal of the horizon through `p`.
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        let s = self.amplitude * self.k() * self.phase(p).sin();
        DVec3::new(s, -self.plunge_gradient, 1.0 - self.shear * s)
    }
    /// The true orientation (with polarity) of the horizons at `p`.
    pub fn orientation(&self, p: DVec3) -> Orientation {
        // The gradient never vanishes: its y component is the plunge gradient.
        Orientation::from_normal(self.gradient(p)).unwrap_or_else(|_| {
            Orientation::from_dip_direction_deg(0.0, 0.0).expect("a horizontal plane is valid")
        })
    }
    /// Distance from `p` to horizon `h`: Newton steps along the gradient reach a point of
    /// the horizon, and the distance to that point is returned. It is an upper bound of
    /// the true distance and equals it to first order; `None` if the iteration does not
    /// converge (far from the horizon).
    pub fn distance_to_horizon(&self, h: usize, p: DVec3) -> Option<f64> {
        let mut q = p;
        for _ in 0..50 {
            let f = self.scalar(h, q);
            if f.abs() < 1e-9 {
                return Some((q - p).length());
            }
            let g = self.gradient(q);
            q -= g * (f / g.length_squared());
        }
        None
    }
    /// The true trough line of horizon `h`'s syncline east of the centre (phase π, at
    /// `x = xc + wavelength / 2` on the shear's reference elevation) at northing `y`:
    /// the lowest point of the horizon across the fold, where `cos` is -1, so
    /// `z = zref_h - A + p (y - yc)` and `x = xc + wavelength / 2 + c (z - zc)`. Metres.
    pub fn trough(&self, h: usize, y: f64) -> DVec3 {
        let z = self.zref[h] - self.amplitude + self.plunge_gradient * (y - self.yc);
        let x = self.xc + self.wavelength / 2.0 + self.shear * (z - self.zc);
        DVec3::new(x, y, z)
    }
    /// The fold axis: the unit direction along which every horizon is invariant
    /// (perpendicular to every gradient `(s, -p, 1 - c s)`), pointing down the plunge:
    /// `-(c p, 1, p)` normalised. The shear turns it off north: trend
    /// `180° + atan(c p)`, plunge `atan(p / sqrt(1 + c² p²))`.
    pub fn axis(&self) -> DVec3 {
        let (c, p) = (self.shear, self.plunge_gradient);
        -DVec3::new(c * p, 1.0, p).normalize()
    }
}

/// A regular grid with the pixel-centre convention: `values[row * ncols + col]` is the
/// value at `(x0 + (col + 0.5) * cell, ytop - (row + 0.5) * cell)`, row 0 north.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Columns.
    pub ncols: usize,
    /// Rows.
    pub nrows: usize,
    /// West edge, metres.
    pub x0: f64,
    /// North edge, metres.
    pub ytop: f64,
    /// Cell size, metres.
    pub cell: f64,
    /// Row-major values, row 0 north.
    pub values: Vec<f64>,
}

impl Grid {
    /// The centre of cell `(row, col)`.
    pub fn centre(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.x0 + (col as f64 + 0.5) * self.cell,
            self.ytop - (row as f64 + 0.5) * self.cell,
        )
    }
    /// Bilinear interpolation between cell centres (None outside the centres' hull).
    pub fn bilinear(&self, x: f64, y: f64) -> Option<f64> {
        let fc = (x - self.x0) / self.cell - 0.5;
        let fr = (self.ytop - y) / self.cell - 0.5;
        if !(fc >= 0.0
            && fr >= 0.0
            && fc <= (self.ncols - 1) as f64
            && fr <= (self.nrows - 1) as f64)
        {
            return None;
        }
        let c = (fc.floor() as usize).min(self.ncols - 2);
        let r = (fr.floor() as usize).min(self.nrows - 2);
        let (tx, ty) = (fc - c as f64, fr - r as f64);
        let v = |r: usize, c: usize| self.values[r * self.ncols + c];
        Some(
            (v(r, c) * (1.0 - tx) + v(r, c + 1) * tx) * (1.0 - ty)
                + (v(r + 1, c) * (1.0 - tx) + v(r + 1, c + 1) * tx) * ty,
        )
    }
}

/// One map trace of the demo.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoTrace {
    /// Trace name, e.g. `top_B.1`.
    pub name: String,
    /// `contact` or `fault`.
    pub kind: String,
    /// The horizon index for contacts, `None` for the fault.
    pub horizon: Option<usize>,
    /// Map vertices (x, y).
    pub points: Vec<(f64, f64)>,
}

/// One strike/dip station of the demo.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoStation {
    /// Station id.
    pub id: String,
    /// Easting.
    pub x: f64,
    /// Northing.
    pub y: f64,
    /// Dip, degrees.
    pub dip: f64,
    /// Dip direction, degrees.
    pub dip_direction: f64,
    /// Overturned bedding.
    pub overturned: bool,
    /// The trace it was measured near (empty for the stray stations).
    pub near: String,
}

/// The whole demo: DEM, fold, fault, and how to make traces and stations.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoModel {
    /// The fold.
    pub fold: FoldModel,
    /// A point on the fault plane.
    pub fault_point: DVec3,
    /// The fault plane's orientation.
    pub fault: Orientation,
    /// Grid columns.
    pub ncols: usize,
    /// Grid rows.
    pub nrows: usize,
    /// Cell size, metres.
    pub cell: f64,
    /// West edge.
    pub x0: f64,
    /// North edge.
    pub ytop: f64,
    /// Columns of the original sheet (from the west edge) on which `top_B`, `top_C` and
    /// the fault are mapped.
    pub sheet_cols: usize,
    /// First column of the eastern sheet, on which the skeleton horizon is mapped (to the
    /// east edge): east of the anticline's axis, so only the eastern syncline's limbs.
    pub east_col0: usize,
    /// The horizon mapped on the eastern sheet for the skeleton (index into `zref`).
    pub skeleton_horizon: usize,
    /// Random seed.
    pub seed: u64,
}

impl Default for DemoModel {
    fn default() -> Self {
        let (ncols, nrows, cell) = (400, 250, 20.0);
        let sheet_cols = 300;
        let x0 = 500_000.0;
        let ytop = 4_105_000.0;
        // The centre of the original sheet.
        let xc = x0 + sheet_cols as f64 * cell / 2.0;
        let yc = ytop - nrows as f64 * cell / 2.0;
        Self {
            fold: FoldModel {
                xc,
                yc,
                zc: 1100.0,
                zref: vec![1150.0, 1000.0, 1500.0],
                amplitude: 800.0,
                wavelength: 5000.0,
                shear: 1.1,
                plunge_gradient: 25f64.to_radians().tan(),
            },
            fault_point: DVec3::new(xc + 1500.0, yc, 1100.0),
            fault: Orientation::from_dip_direction_deg(75.0, 120.0)
                .expect("a valid fault orientation"),
            ncols,
            nrows,
            cell,
            x0,
            ytop,
            sheet_cols,
            east_col0: sheet_cols / 2,
            skeleton_horizon: 2,
            seed: 20_261_213,
        }
    }
}

/// Names of the demo's horizons, by index (`top_A`, the youngest, was added last).
pub const HORIZON_NAMES: [&str; 3] = ["top_B", "top_C", "top_A"];

impl DemoModel {
    /// The analytic topography before it is gridded (metres above datum).
    pub fn topography(&self, x: f64, y: f64) -> f64 {
        let (xc, yc) = (self.fold.xc, self.fold.yc);
        let (u, v) = (x - xc, y - yc);
        let gauss = |cx: f64, cy: f64, sx: f64, sy: f64, a: f64| {
            a * (-(((u - cx) / sx).powi(2) + ((v - cy) / sy).powi(2)) / 2.0).exp()
        };
        let mut z = 1120.0 + 0.015 * v - 0.01 * u;
        z += gauss(-1600.0, 900.0, 700.0, 500.0, 180.0);
        z += gauss(1200.0, -700.0, 900.0, 600.0, 140.0);
        z += gauss(300.0, 1500.0, 500.0, 800.0, 110.0);
        z += gauss(-900.0, -1400.0, 600.0, 400.0, 90.0);
        // A river valley winding west to east.
        let river_y = -200.0 + 350.0 * (u / 900.0).sin() + 120.0 * (u / 330.0).cos();
        z -= 110.0 * (-((v - river_y) / 260.0).powi(2) / 2.0).exp();
        // Small-scale roughness: a few fixed sinusoids.
        z += 9.0 * (u / 137.0 + 0.3).sin() * (v / 173.0).cos()
            + 5.0 * (u / 61.0).cos() * (v / 79.0 + 1.1).sin();
        z
    }

    /// The gridded DEM (pixel-centre values), quantised to 1/64 m so that both f32
    /// GeoTIFF and text grids hold it exactly.
    pub fn dem(&self) -> Grid {
        let mut values = Vec::with_capacity(self.ncols * self.nrows);
        let mut g = Grid {
            ncols: self.ncols,
            nrows: self.nrows,
            x0: self.x0,
            ytop: self.ytop,
            cell: self.cell,
            values: Vec::new(),
        };
        for r in 0..self.nrows {
            for c in 0..self.ncols {
                let (x, y) = g.centre(r, c);
                values.push((self.topography(x, y) * 64.0).round() / 64.0);
            }
        }
        g.values = values;
        g
    }

    /// The columns `cols` of `dem` (clamped to the grid) as a grid of their own.
    pub fn sheet(&self, dem: &Grid, cols: std::ops::Range<usize>) -> Grid {
        let (c0, c1) = (cols.start.min(dem.ncols), cols.end.min(dem.ncols));
        let c0 = c0.min(c1);
        let mut values = Vec::with_capacity((c1 - c0) * dem.nrows);
        for row in dem.values.chunks(dem.ncols) {
            values.extend_from_slice(&row[c0..c1]);
        }
        Grid {
            ncols: c1 - c0,
            x0: dem.x0 + c0 as f64 * dem.cell,
            values,
            ..dem.clone()
        }
    }

    /// The map traces: each horizon's and the fault's intersection with the DEM, as
    /// polylines (pieces shorter than 300 m dropped). `top_B`, `top_C` and the fault are
    /// mapped on the original sheet, then the skeleton horizon on the eastern sheet (last,
    /// so the other traces and their stations do not depend on it).
    pub fn traces(&self, dem: &Grid) -> Vec<DemoTrace> {
        let sheet = self.sheet(dem, 0..self.sheet_cols);
        let east = self.sheet(dem, self.east_col0..dem.ncols);
        let mut out = Vec::new();
        let contacts = |h: usize, grid: &Grid, out: &mut Vec<DemoTrace>| {
            let f = |x: f64, y: f64, z: f64| self.fold.scalar(h, DVec3::new(x, y, z));
            for (i, line) in zero_contours(grid, f).into_iter().enumerate() {
                out.push(DemoTrace {
                    name: format!(
                        "{}.{}",
                        HORIZON_NAMES.get(h).copied().unwrap_or("horizon"),
                        i + 1
                    ),
                    kind: "contact".into(),
                    horizon: Some(h),
                    points: line,
                });
            }
        };
        for h in (0..HORIZON_NAMES.len()).filter(|&h| h != self.skeleton_horizon) {
            contacts(h, &sheet, &mut out);
        }
        let n = self.fault.normal();
        let p0 = self.fault_point;
        let f = |x: f64, y: f64, z: f64| (DVec3::new(x, y, z) - p0).dot(n);
        for (i, line) in zero_contours(&sheet, f).into_iter().enumerate() {
            out.push(DemoTrace {
                name: format!("fault_F1.{}", i + 1),
                kind: "fault".into(),
                horizon: None,
                points: line,
            });
        }
        contacts(self.skeleton_horizon, &east, &mut out);
        out
    }

    /// The true trough line of the skeleton horizon's eastern syncline
    /// ([`FoldModel::trough`]) at `count` northings evenly spaced from the grid's south
    /// edge to its north edge (`count` >= 2). North of the syncline's closure the trough
    /// is above ground (the horizon is eroded there); the skeleton's planes lie within
    /// the traces' extent, so only the part below ground is used.
    pub fn depth_line(&self, count: usize) -> Vec<DVec3> {
        let count = count.max(2);
        let ybot = self.ytop - self.nrows as f64 * self.cell;
        (0..count)
            .map(|i| {
                let y = ybot + (self.ytop - ybot) * i as f64 / (count - 1) as f64;
                self.fold.trough(self.skeleton_horizon, y)
            })
            .collect()
    }

    /// Strike/dip stations: measured near the traces (within 60 m) every ~450 m, with
    /// noise (dip sd 2°, dip direction sd 3°), overturned where the truth is; plus a few
    /// stray stations on the original sheet far (> 400 m) from every trace.
    pub fn stations(&self, dem: &Grid, traces: &[DemoTrace]) -> Vec<DemoStation> {
        let mut rng = SplitMix64::new(self.seed);
        let mut out = Vec::new();
        for tr in traces {
            let cum = cumulative_2d(&tr.points);
            let len = *cum.last().unwrap_or(&0.0);
            let count = ((len / 450.0).round() as usize).max(1);
            for k in 0..count {
                let s = (k as f64 + rng.range(0.25, 0.75)) * len / count as f64;
                let (px, py, tx, ty) = point_at(&tr.points, &cum, s);
                let off = rng.range(-60.0, 60.0);
                let (x, y) = (px - ty * off, py + tx * off);
                let Some(z) = dem.bilinear(px, py) else {
                    continue;
                };
                let truth = match tr.horizon {
                    Some(_) => self.fold.orientation(DVec3::new(px, py, z)),
                    None => self.fault,
                };
                let dip = (truth.dip_deg() + 2.0 * rng.normal()).clamp(0.0, 90.0);
                let dd = (truth.dip_direction_deg() + 3.0 * rng.normal()).rem_euclid(360.0);
                out.push(DemoStation {
                    id: format!("S{:03}", out.len() + 1),
                    x,
                    y,
                    dip: (dip * 10.0).round() / 10.0,
                    dip_direction: ((dd * 10.0).round() / 10.0) % 360.0,
                    overturned: truth.is_overturned(),
                    near: tr.name.clone(),
                });
            }
        }
        // Stray stations, far from every trace.
        let mut strays = 0;
        let mut tries = 0;
        while strays < 6 && tries < 10_000 {
            tries += 1;
            let x = rng.range(
                self.x0 + 200.0,
                self.x0 + self.sheet_cols.min(self.ncols) as f64 * self.cell - 200.0,
            );
            let y = rng.range(
                self.ytop - self.nrows as f64 * self.cell + 200.0,
                self.ytop - 200.0,
            );
            let far = traces.iter().all(|t| {
                t.points
                    .windows(2)
                    .all(|w| seg_dist(x, y, w[0], w[1]) > 400.0)
            });
            if !far {
                continue;
            }
            let Some(z) = dem.bilinear(x, y) else {
                continue;
            };
            let truth = self.fold.orientation(DVec3::new(x, y, z));
            out.push(DemoStation {
                id: format!("S{:03}", out.len() + 1),
                x,
                y,
                dip: (truth.dip_deg() * 10.0).round() / 10.0,
                dip_direction: ((truth.dip_direction_deg() * 10.0).round() / 10.0) % 360.0,
                overturned: truth.is_overturned(),
                near: String::new(),
            });
            strays += 1;
        }
        out
    }
}

fn seg_dist(x: f64, y: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((x - a.0) * dx + (y - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - a.0 - t * dx).hypot(y - a.1 - t * dy)
}

fn cumulative_2d(p: &[(f64, f64)]) -> Vec<f64> {
    let mut c = vec![0.0; p.len()];
    for i in 1..p.len() {
        c[i] = c[i - 1] + (p[i].0 - p[i - 1].0).hypot(p[i].1 - p[i - 1].1);
    }
    c
}

/// Point and unit tangent at arc length `s`.
fn point_at(p: &[(f64, f64)], cum: &[f64], s: f64) -> (f64, f64, f64, f64) {
    let j = cum.partition_point(|&c| c <= s).clamp(1, p.len() - 1);
    let seg = cum[j] - cum[j - 1];
    let t = if seg > 0.0 {
        (s - cum[j - 1]) / seg
    } else {
        0.0
    };
    let (a, b) = (p[j - 1], p[j]);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l = dx.hypot(dy).max(1e-300);
    (a.0 + t * dx, a.1 + t * dy, dx / l, dy / l)
}

/// The zero set of `f(x, y, dem(x, y))` on the grid's cell centres, by marching squares
/// with linear interpolation along cell edges, chained into polylines (open ones run
/// from border to border; closed ones repeat their first vertex). Pieces shorter than
/// 300 m are dropped. Written here rather than taken from a contouring crate because the
/// crates close every line along the grid border, which is no map trace.
pub fn zero_contours(dem: &Grid, f: impl Fn(f64, f64, f64) -> f64) -> Vec<Vec<(f64, f64)>> {
    let (nr, nc) = (dem.nrows, dem.ncols);
    let mut g = vec![0.0; nr * nc];
    for r in 0..nr {
        for c in 0..nc {
            let (x, y) = dem.centre(r, c);
            let v = f(x, y, dem.values[r * nc + c]);
            g[r * nc + c] = if v == 0.0 { 1e-12 } else { v };
        }
    }
    // Edge ids: horizontal edge (r, c)-(r, c+1) = r * nc + c; vertical edge
    // (r, c)-(r+1, c) = nr * nc + r * nc + c.
    let hid = |r: usize, c: usize| r * nc + c;
    let vid = |r: usize, c: usize| nr * nc + r * nc + c;
    let crossing = |id: usize| -> (f64, f64) {
        let (a, b) = if id < nr * nc {
            let (r, c) = (id / nc, id % nc);
            ((r, c), (r, c + 1))
        } else {
            let k = id - nr * nc;
            let (r, c) = (k / nc, k % nc);
            ((r, c), (r + 1, c))
        };
        let (ga, gb) = (g[a.0 * nc + a.1], g[b.0 * nc + b.1]);
        let t = ga / (ga - gb);
        let (xa, ya) = dem.centre(a.0, a.1);
        let (xb, yb) = dem.centre(b.0, b.1);
        (xa + t * (xb - xa), ya + t * (yb - ya))
    };
    let mut adj: std::collections::HashMap<usize, Vec<usize>> = std::collections::HashMap::new();
    let mut link = |a: usize, b: usize| {
        adj.entry(a).or_default().push(b);
        adj.entry(b).or_default().push(a);
    };
    for r in 0..nr - 1 {
        for c in 0..nc - 1 {
            let v = [
                g[r * nc + c],
                g[r * nc + c + 1],
                g[(r + 1) * nc + c + 1],
                g[(r + 1) * nc + c],
            ];
            // Edges in order: top (0-1), right (1-2), bottom (3-2), left (0-3).
            let e = [hid(r, c), vid(r, c + 1), hid(r + 1, c), vid(r, c)];
            let crosses = [
                (v[0] > 0.0) != (v[1] > 0.0),
                (v[1] > 0.0) != (v[2] > 0.0),
                (v[3] > 0.0) != (v[2] > 0.0),
                (v[0] > 0.0) != (v[3] > 0.0),
            ];
            let ids: Vec<usize> = (0..4).filter(|&i| crosses[i]).collect();
            match ids.len() {
                2 => link(e[ids[0]], e[ids[1]]),
                4 => {
                    // Saddle: decide by the centre value.
                    let centre = (v[0] + v[1] + v[2] + v[3]) / 4.0;
                    if (centre > 0.0) == (v[0] > 0.0) {
                        link(e[0], e[1]);
                        link(e[2], e[3]);
                    } else {
                        link(e[0], e[3]);
                        link(e[1], e[2]);
                    }
                }
                _ => {}
            }
        }
    }
    let mut keys: Vec<usize> = adj.keys().copied().collect();
    keys.sort_unstable();
    let mut used = std::collections::HashSet::new();
    let mut lines = Vec::new();
    // Open lines first (start at an end: a crossing with one neighbour), then rings.
    let starts: Vec<usize> = keys
        .iter()
        .copied()
        .filter(|k| adj[k].len() == 1)
        .chain(keys.iter().copied())
        .collect();
    for start in starts {
        if used.contains(&start) {
            continue;
        }
        let mut line = vec![start];
        used.insert(start);
        let mut cur = start;
        loop {
            let next = adj[&cur].iter().copied().find(|n| !used.contains(n));
            match next {
                Some(n) => {
                    used.insert(n);
                    line.push(n);
                    cur = n;
                }
                None => {
                    if line.len() > 2 && adj[&cur].contains(&start) {
                        line.push(start);
                    }
                    break;
                }
            }
        }
        let pts: Vec<(f64, f64)> = line.iter().map(|&id| crossing(id)).collect();
        let len = cumulative_2d(&pts).last().copied().unwrap_or(0.0);
        if len >= 300.0 {
            lines.push(pts);
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_gradient_matches_finite_differences() {
        let m = DemoModel::default();
        let p = DVec3::new(m.fold.xc + 321.0, m.fold.yc - 123.0, 1080.0);
        let g = m.fold.gradient(p);
        let h = 1e-4;
        for (axis, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
            let fd = (m.fold.scalar(0, p + e * h) - m.fold.scalar(0, p - e * h)) / (2.0 * h);
            assert!(
                (fd - g[axis]).abs() < 1e-6,
                "axis {axis}: fd {fd} vs {}",
                g[axis]
            );
        }
    }

    #[test]
    fn fold_distance_is_zero_on_the_horizon_and_grows_off_it() {
        let m = DemoModel::default();
        let p = DVec3::new(m.fold.xc + 100.0, m.fold.yc, 900.0);
        let d0 = m.fold.distance_to_horizon(0, p).unwrap();
        // Walk to the horizon and back off along the normal.
        let mut q = p;
        for _ in 0..50 {
            let g = m.fold.gradient(q);
            q -= g * (m.fold.scalar(0, q) / g.length_squared());
        }
        assert!(m.fold.scalar(0, q).abs() < 1e-9);
        assert!(m.fold.distance_to_horizon(0, q).unwrap() < 1e-9);
        let n = m.fold.gradient(q).normalize();
        let off = m.fold.distance_to_horizon(0, q + n * 5.0).unwrap();
        assert!(
            (off - 5.0).abs() < 0.05,
            "5 m off along the normal measured {off}"
        );
        assert!(d0 > 0.0);
    }

    #[test]
    fn demo_has_overturned_limb_and_traces_on_the_horizon() {
        let m = DemoModel::default();
        let dem = m.dem();
        let traces = m.traces(&dem);
        let contacts = traces.iter().filter(|t| t.horizon.is_some()).count();
        assert!(contacts >= 2, "{contacts} contact traces");
        assert!(traces.iter().any(|t| t.horizon.is_none()), "no fault trace");
        for t in &traces {
            for &(x, y) in &t.points {
                let z = dem.bilinear(x, y).unwrap();
                let p = DVec3::new(x, y, z);
                let resid = match t.horizon {
                    Some(h) => m.fold.scalar(h, p) / m.fold.gradient(p).length(),
                    None => (p - m.fault_point).dot(m.fault.normal()),
                };
                // Linear interpolation along a 20 m cell edge of a smooth function.
                assert!(resid.abs() < 3.0, "{} at ({x}, {y}): {resid} m off", t.name);
            }
        }
        let st = m.stations(&dem, &traces);
        assert!(st.len() >= 30 && st.len() <= 90, "{} stations", st.len());
        assert!(st.iter().any(|s| s.overturned), "no overturned station");
        assert!(st.iter().any(|s| s.near.is_empty()), "no stray station");
    }
    #[test]
    fn fold_trough_is_the_lowest_point_across_the_fold() {
        let m = DemoModel::default();
        let h = m.skeleton_horizon;
        for y in [m.fold.yc - 2000.0, m.fold.yc, m.fold.yc + 700.0] {
            let t = m.fold.trough(h, y);
            assert!(
                m.fold.scalar(h, t).abs() < 1e-9,
                "trough {t:?} at y {y} is off the horizon"
            );
            // Down from every point 1 m above the trough's level, across the syncline,
            // the horizon is never crossed: nothing of it lies lower than the trough.
            for k in -200..=200 {
                let q = DVec3::new(t.x + 10.0 * k as f64, y, t.z - 1.0);
                assert!(
                    m.fold.scalar(h, q) < 0.0,
                    "the horizon is below the trough {t:?} at x {} (y {y})",
                    q.x
                );
            }
        }
    }

    #[test]
    fn fold_axis_is_perpendicular_to_every_gradient() {
        let m = DemoModel::default();
        let a = m.fold.axis();
        assert!((a.length() - 1.0).abs() < 1e-12 && a.z < 0.0, "axis {a:?}");
        for i in 0..50 {
            let p = DVec3::new(
                m.fold.xc + 97.0 * i as f64 - 2400.0,
                m.fold.yc + 31.0 * i as f64,
                600.0 + 13.0 * i as f64,
            );
            let g = m.fold.gradient(p).normalize();
            assert!(
                g.dot(a).abs() < 1e-12,
                "gradient {g:?} at {p:?} vs axis {a:?}"
            );
        }
        // The trough line runs along the axis.
        let (t0, t1) = (
            m.fold.trough(0, m.fold.yc - 1000.0),
            m.fold.trough(0, m.fold.yc + 1000.0),
        );
        let d = (t0 - t1).normalize();
        assert!(
            d.dot(a) > 1.0 - 1e-12,
            "trough direction {d:?} vs axis {a:?}"
        );
    }
}
