//! Building the triangulated strip.

use glam::DVec3;

use super::polarity::extension_directions;
use super::RibbonError;
use crate::orient::Orientation;

/// How far the ribbon extends from its trace, within the local plane.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Extent {
    /// Down-dip only, to this distance in metres (the default, 500 m).
    DownDip(f64),
    /// Up-dip only (into the air above an eroded fold, say), in metres.
    UpDip(f64),
    /// Both ways: `up` metres up-dip and `down` metres down-dip.
    Both {
        /// Up-dip distance, metres.
        up: f64,
        /// Down-dip distance, metres.
        down: f64,
    },
}

impl Default for Extent {
    fn default() -> Self {
        Extent::DownDip(500.0)
    }
}

/// The direction in which the rows of a ribbon leave the trace, within the local plane
/// (`dip` or `across-trace` in the pipeline file and on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Sweep {
    /// Along the plane's dip vector, the line of steepest descent (the default). This is
    /// what the station says about where the bed goes at depth. Rows of neighbouring
    /// columns are parallel wherever the orientation is, so the small wiggles a map
    /// trace has from topography never fold the ribbon; vertical planes extend straight
    /// down.
    #[default]
    #[serde(rename = "dip")]
    #[cfg_attr(feature = "cli", value(name = "dip"))]
    DipVector,
    /// Perpendicular to the trace's tangent (projected into the plane), towards depth
    /// on balance. It gives a strip of constant width even where the trace runs down the
    /// dip, but folds on the inside of any bend tighter than the ribbon is wide.
    ///
    /// See [`extension_directions`](super::extension_directions).
    AcrossTrace,
}

/// How the distances of an [`Extent`] are measured (`along-dip` or `depth` in the
/// pipeline file and on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum WidthMode {
    /// Within the plane, along each column's direction (the default): row `r` lies
    /// `offsets[r]` metres from its trace vertex, whatever the dip, so the ribbon has
    /// the same in-plane width everywhere.
    #[default]
    AlongDip,
    /// As vertical depth: row `r` lies `offsets[r]` metres below its trace vertex
    /// (above it, for up-dip rows), so every row is a level line and the ribbon's lower
    /// edge is at one depth below the trace whatever the dip. A column needs an in-plane
    /// length of depth / sin(plunge of its direction): the depth itself on a vertical
    /// plane, without bound as the direction becomes horizontal. Each side of a column
    /// is therefore capped at `RibbonOptions::max_length` (by default
    /// `DEFAULT_MAX_LENGTH_FACTOR` times that side's extent); capped columns keep
    /// their rows evenly spaced along the capped length, do not reach the depth, and
    /// are listed in `Ribbon::capped_columns`.
    Depth,
}

/// The default spacing of the rows of vertices across a ribbon, metres.
pub const DEFAULT_ROW_SPACING: f64 = 50.0;

/// In [`WidthMode::Depth`], the default cap on the in-plane length of each side of a
/// column, as a multiple of that side's extent: 10, so columns whose direction plunges
/// less than asin(1/10) = 5.74 degrees are capped.
pub const DEFAULT_MAX_LENGTH_FACTOR: f64 = 10.0;

/// Planes dipping less than this (degrees) are horizontal: they have no dip direction,
/// and the ribbon extends across the trace there (see [`build_ribbon`]).
///
/// The test is on the normal's horizontal component, `hypot(nx, ny) < sin(1e-6 deg)`
/// = 1.7e-8. The dip direction of a unit normal is computed from that component, whose
/// round-off is about 1e-16, so below ~1e-13 degrees the dip direction is noise (and
/// [`Orientation::dip_vector`] points north by convention at exactly zero). The
/// threshold keeps eight orders of magnitude above round-off, so every plane whose dip
/// direction is numerically meaningful keeps it, and it is five orders below any dip
/// a clinometer or a plane fit resolves (0.1 degree), so a plane a geologist calls
/// dipping is never treated as horizontal.
pub const HORIZONTAL_DIP_DEG: f64 = 1e-6;

/// Options of [`build_ribbon`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RibbonOptions {
    /// How far the ribbon reaches from the trace.
    pub extent: Extent,
    /// Which direction the rows take.
    pub sweep: Sweep,
    /// Spacing of the rows of vertices across the ribbon, metres (default 50 m),
    /// measured like the extent (in the plane, or vertically in
    /// [`WidthMode::Depth`]). The outermost row is always at the full extent.
    pub row_spacing: f64,
    /// Whether the extent is an in-plane distance or a vertical depth.
    pub width_mode: WidthMode,
    /// In [`WidthMode::Depth`], the longest in-plane length of each side (down-dip,
    /// up-dip) of a column, metres; `None` (the default) means
    /// [`DEFAULT_MAX_LENGTH_FACTOR`] times that side's extent. Ignored along the dip,
    /// but checked: it must be finite and > 0.
    pub max_length: Option<f64>,
}

impl Default for RibbonOptions {
    fn default() -> Self {
        Self {
            extent: Extent::default(),
            sweep: Sweep::default(),
            row_spacing: DEFAULT_ROW_SPACING,
            width_mode: WidthMode::default(),
            max_length: None,
        }
    }
}

impl RibbonOptions {
    /// Set the extent.
    pub fn with_extent(mut self, extent: Extent) -> Self {
        self.extent = extent;
        self
    }
    /// Set the sweep direction.
    pub fn with_sweep(mut self, sweep: Sweep) -> Self {
        self.sweep = sweep;
        self
    }
    /// Set the row spacing in metres.
    pub fn with_row_spacing(mut self, spacing: f64) -> Self {
        self.row_spacing = spacing;
        self
    }
    /// Set how the extent is measured.
    pub fn with_width_mode(mut self, mode: WidthMode) -> Self {
        self.width_mode = mode;
        self
    }
    /// Cap the in-plane length of each side of a column at `metres` in
    /// [`WidthMode::Depth`].
    pub fn with_max_length(mut self, metres: f64) -> Self {
        self.max_length = Some(metres);
        self
    }
}

/// A structural ribbon: `columns` x `rows` vertices, column `c` being trace vertex `c`
/// and row `r` lying `down_dip[c * rows + r]` metres along the column's direction
/// (negative up-dip). Vertex `(c, r)` is `points[c * rows + r]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ribbon {
    /// Vertices, column-major (all rows of column 0 first).
    pub points: Vec<DVec3>,
    /// Triangles as vertex indices; wound so that their normals follow the way-up of
    /// the orientations (counter-clockwise seen from the younger side).
    pub triangles: Vec<[usize; 3]>,
    /// Number of columns (trace vertices).
    pub columns: usize,
    /// Number of rows of vertices across the ribbon.
    pub rows: usize,
    /// The nominal signed distance of each row from the trace, metres (negative =
    /// up-dip): in [`WidthMode::AlongDip`] the in-plane distance of the row in every
    /// column (equal to `down_dip`); in [`WidthMode::Depth`] the row's depth below its
    /// trace vertex (negative: height above), which every column reaches except the
    /// capped ones.
    pub offsets: Vec<f64>,
    /// The signed in-plane distance of each vertex from its trace vertex along the
    /// column's direction, metres (negative up-dip), indexed like `points`:
    /// vertex `i` of column `c` is `trace[c] + directions[c] * down_dip[i]`.
    pub down_dip: Vec<f64>,
    /// The orientation at each column.
    pub orientations: Vec<Orientation>,
    /// The unit direction in which the rows leave each trace vertex (down-dip, or
    /// across the trace; horizontal and across the trace at horizontal columns).
    pub directions: Vec<DVec3>,
    /// Columns whose down-dip direction points upward by more than 10 degrees: where
    /// the orientations' polarity disagrees with the rest of the ribbon (an unmarked
    /// overturned station, say). Empty for consistent data.
    pub upward_columns: Vec<usize>,
    /// Columns whose plane is horizontal (dip below [`HORIZONTAL_DIP_DEG`]): they have
    /// no dip direction and extend horizontally across the trace instead.
    pub horizontal_columns: Vec<usize>,
    /// In [`WidthMode::Depth`], the columns whose in-plane length was capped at
    /// [`RibbonOptions::max_length`] on either side, so they do not reach the depth
    /// (nearly horizontal and horizontal columns). Empty along the dip.
    pub capped_columns: Vec<usize>,
    /// Triangles (indices into `triangles`) that face away from the way-up side: where
    /// the trace bends more tightly than the ribbon is wide, neighbouring rows cross on
    /// the inside of the bend and the strip folds over itself. Empty when the trace's
    /// radius of curvature exceeds the ribbon's extent everywhere. See
    /// [`trim_folds`](super::trim_folds) to remove them and the overlaps they come with.
    pub folded_triangles: Vec<usize>,
}

impl Ribbon {
    /// Index of vertex `(column, row)`.
    pub fn index(&self, column: usize, row: usize) -> usize {
        column * self.rows + row
    }
}

/// True when triangle `t` faces away from the way-up `normal` (or is degenerate).
pub(crate) fn faces_away(points: &[DVec3], t: [usize; 3], normal: DVec3) -> bool {
    let nrm = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]);
    nrm.dot(normal) <= 0.0
}

/// Build a ribbon from a 3D trace and one orientation per trace vertex.
///
/// At each vertex the ribbon extends within the local plane — down its dip vector, or
/// across the trace (see [`Sweep`]) — as a straight row of vertices at `row_spacing`,
/// to the extent measured in the plane or as depth (see [`WidthMode`]); each quad
/// between two columns and two rows is split into two triangles along the same
/// diagonal. The triangles are wound once for the whole ribbon so that they face the
/// way-up side on balance; any that still face away are listed in
/// [`Ribbon::folded_triangles`].
///
/// # Horizontal planes
/// A plane dipping less than [`HORIZONTAL_DIP_DEG`] has no dip direction. Such columns
/// (in either sweep) extend horizontally, perpendicular to the trace's horizontal
/// tangent, on the side that continues the directions of the nearest non-horizontal
/// columns before and after the run of horizontal ones (the sum of the cosines with
/// both decides); when every column is horizontal, or the neighbours are vertical, on
/// the right-hand side of the trace's direction of travel. They are listed in
/// [`Ribbon::horizontal_columns`]; in [`WidthMode::Depth`] they never reach depth and
/// are capped.
///
/// ```
/// use georibbon::orient::Orientation;
/// use georibbon::ribbon::{build_ribbon, Extent, RibbonOptions};
/// use glam::DVec3;
/// let trace: Vec<DVec3> = (0..4).map(|i| DVec3::new(0.0, 10.0 * i as f64, 100.0)).collect();
/// let o = Orientation::from_dip_direction_deg(30.0, 90.0)?; // dips 30 east
/// let opts = RibbonOptions::default().with_extent(Extent::DownDip(100.0)).with_row_spacing(50.0);
/// let r = build_ribbon(&trace, &[o; 4], &opts)?;
/// assert_eq!((r.columns, r.rows, r.triangles.len()), (4, 3, 12));
/// let deep = r.points[r.index(0, 2)];
/// assert!((deep.z - (100.0 - 50.0)).abs() < 1e-9); // 100 m down a 30-degree dip
/// # Ok::<_, georibbon::Error>(())
/// ```
///
/// # Errors
/// [`RibbonError::InvalidOption`] for a negative or non-finite extent (`width`,
/// `up_width`), row spacing or `max_length`; [`RibbonError::TooShort`],
/// [`RibbonError::LengthMismatch`], [`RibbonError::NonFinite`] for a bad trace;
/// [`RibbonError::NoDirection`] when no column has a direction to extend in.
pub fn build_ribbon(
    trace: &[DVec3],
    orientations: &[Orientation],
    opts: &RibbonOptions,
) -> Result<Ribbon, RibbonError> {
    if trace.len() != orientations.len() {
        return Err(RibbonError::LengthMismatch {
            vertices: trace.len(),
            orientations: orientations.len(),
        });
    }
    if let Some((i, p)) = trace.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(RibbonError::NonFinite {
            index: i,
            x: p.x,
            y: p.y,
            z: p.z,
        });
    }
    let distinct =
        trace.windows(2).filter(|w| w[0] != w[1]).count() + usize::from(!trace.is_empty());
    if trace.len() < 2 || distinct < 2 {
        return Err(RibbonError::TooShort(distinct.min(trace.len())));
    }
    let (up, down) = match opts.extent {
        Extent::DownDip(d) => (0.0, d),
        Extent::UpDip(u) => (u, 0.0),
        Extent::Both { up, down } => (up, down),
    };
    for (option, v) in [("up_width", up), ("width", down)] {
        if !v.is_finite() || v < 0.0 {
            return Err(RibbonError::InvalidOption {
                option,
                value: v.to_string(),
                reason: "must be a finite distance >= 0 metres",
            });
        }
    }
    if up + down <= 0.0 {
        return Err(RibbonError::InvalidOption {
            option: "width",
            value: "0".into(),
            reason: "the ribbon must extend some distance from its trace",
        });
    }
    if !opts.row_spacing.is_finite() || opts.row_spacing <= 0.0 {
        return Err(RibbonError::InvalidOption {
            option: "row_spacing",
            value: opts.row_spacing.to_string(),
            reason: "must be a finite distance > 0 metres",
        });
    }
    if let Some(m) = opts.max_length {
        if !m.is_finite() || m <= 0.0 {
            return Err(RibbonError::InvalidOption {
                option: "max_length",
                value: m.to_string(),
                reason: "must be a finite distance > 0 metres",
            });
        }
    }
    let steps = |len: f64| -> usize {
        if len <= 0.0 {
            0
        } else {
            ((len / opts.row_spacing).ceil() as usize).max(1)
        }
    };
    let (nu, nd) = (steps(up), steps(down));
    if nu + nd > 100_000 {
        return Err(RibbonError::InvalidOption {
            option: "row_spacing",
            value: opts.row_spacing.to_string(),
            reason: "gives more than 100000 rows across the ribbon",
        });
    }
    let mut offsets = Vec::with_capacity(nu + nd + 1);
    for k in (1..=nu).rev() {
        offsets.push(-up * k as f64 / nu as f64);
    }
    offsets.push(0.0);
    for k in 1..=nd {
        offsets.push(down * k as f64 / nd as f64);
    }

    // Horizontal planes: the horizontal part of the normal is below sin(threshold).
    let sin_h = HORIZONTAL_DIP_DEG.to_radians().sin();
    let horizontal: Vec<bool> = orientations
        .iter()
        .map(|o| {
            let n = o.normal();
            n.x * n.x + n.y * n.y < sin_h * sin_h
        })
        .collect();
    let mut directions: Vec<DVec3> = match opts.sweep {
        Sweep::DipVector => {
            // dip_vector() costs some trig; runs of equal orientations (a trace with one
            // station) reuse it.
            let mut last: Option<(Orientation, DVec3)> = None;
            orientations
                .iter()
                .zip(&horizontal)
                .map(|(o, &h)| {
                    if h {
                        return DVec3::ZERO;
                    }
                    match last {
                        Some((lo, ld)) if lo == *o => ld,
                        _ => {
                            let d = o.dip_vector();
                            last = Some((*o, d));
                            d
                        }
                    }
                })
                .collect()
        }
        Sweep::AcrossTrace => extension_directions(trace, orientations)?,
    };
    let horizontal_columns: Vec<usize> = (0..trace.len()).filter(|&i| horizontal[i]).collect();
    if !horizontal_columns.is_empty() {
        horizontal_directions(trace, &horizontal, &mut directions)?;
    }

    let rows = offsets.len();
    let columns = trace.len();
    let mut points = Vec::with_capacity(rows * columns);
    let mut down_dip = Vec::with_capacity(rows * columns);
    let mut capped_columns = Vec::new();
    match opts.width_mode {
        WidthMode::AlongDip => {
            for (p, d) in trace.iter().zip(&directions) {
                for &o in &offsets {
                    points.push(*p + *d * o);
                }
                down_dip.extend_from_slice(&offsets);
            }
        }
        WidthMode::Depth => {
            let max_up = opts.max_length.unwrap_or(DEFAULT_MAX_LENGTH_FACTOR * up);
            let max_down = opts.max_length.unwrap_or(DEFAULT_MAX_LENGTH_FACTOR * down);
            for (c, (p, d)) in trace.iter().zip(&directions).enumerate() {
                // Metres of depth per metre along the direction; a side reaches its
                // extent within its cap when extent / rate <= cap.
                let rate = -d.z;
                let reaches = |ext: f64, cap: f64| ext <= 0.0 || (rate > 0.0 && ext / rate <= cap);
                let cap_up = !reaches(up, max_up);
                let cap_down = !reaches(down, max_down);
                if cap_up || cap_down {
                    capped_columns.push(c);
                }
                for &o in &offsets {
                    let s = if o < 0.0 {
                        if cap_up {
                            o * (max_up / up)
                        } else {
                            o / rate
                        }
                    } else if o > 0.0 {
                        if cap_down {
                            o * (max_down / down)
                        } else {
                            o / rate
                        }
                    } else {
                        0.0
                    };
                    points.push(*p + *d * s);
                    down_dip.push(s);
                }
            }
        }
    }

    // Winding: one choice for the whole ribbon, the one whose triangle normals agree
    // with the way-up normals on balance.
    let mut agree = 0.0;
    for c in 0..columns - 1 {
        let nsum = orientations[c].normal() + orientations[c + 1].normal();
        for r in 0..rows - 1 {
            let v00 = c * rows + r;
            let v10 = v00 + rows;
            let nrm = (points[v10] - points[v00]).cross(points[v10 + 1] - points[v00]);
            agree += nrm.dot(nsum);
        }
    }
    let flip = agree < 0.0;
    let mut tris = Vec::with_capacity(2 * (rows - 1) * (columns - 1));
    let mut folded_triangles = Vec::new();
    for c in 0..columns - 1 {
        let n = orientations[c].normal();
        for r in 0..rows - 1 {
            let v00 = c * rows + r;
            let v01 = v00 + 1;
            let v10 = v00 + rows;
            let v11 = v10 + 1;
            let pair = if flip {
                [[v00, v11, v10], [v00, v01, v11]]
            } else {
                [[v00, v10, v11], [v00, v11, v01]]
            };
            for t in pair {
                if faces_away(&points, t, n) {
                    folded_triangles.push(tris.len());
                }
                tris.push(t);
            }
        }
    }
    let up_limit = 10f64.to_radians().sin();
    let upward_columns = directions
        .iter()
        .enumerate()
        .filter(|(_, d)| d.z > up_limit)
        .map(|(i, _)| i)
        .collect();
    Ok(Ribbon {
        points,
        triangles: tris,
        columns,
        rows,
        offsets,
        down_dip,
        orientations: orientations.to_vec(),
        directions,
        upward_columns,
        horizontal_columns,
        capped_columns,
        folded_triangles,
    })
}

/// Replace the directions of the horizontal columns by the horizontal perpendicular to
/// the trace, on the side of the neighbouring non-horizontal columns (see
/// [`build_ribbon`]).
fn horizontal_directions(
    trace: &[DVec3],
    horizontal: &[bool],
    directions: &mut [DVec3],
) -> Result<(), RibbonError> {
    let n = trace.len();
    // The right-hand horizontal perpendicular of the trace's (central) tangent; None
    // where the trace is vertical or repeats a vertex.
    let right = |i: usize| -> Option<DVec3> {
        let t = trace[(i + 1).min(n - 1)] - trace[i.saturating_sub(1)];
        let h = t.x.hypot(t.y);
        (h > 1e-12 * t.length() && h > 0.0).then(|| DVec3::new(t.y / h, -t.x / h, 0.0))
    };
    let nearest_right = |i: usize| -> Option<DVec3> {
        (0..n).find_map(|k| {
            let below = i.checked_sub(k).and_then(right);
            below.or_else(|| (i + k < n).then(|| right(i + k)).flatten())
        })
    };
    let mut a = 0;
    while a < n {
        if !horizontal[a] {
            a += 1;
            continue;
        }
        let mut b = a;
        while b + 1 < n && horizontal[b + 1] {
            b += 1;
        }
        let mut across = Vec::with_capacity(b - a + 1);
        for i in a..=b {
            across.push(nearest_right(i).ok_or(RibbonError::NoDirection)?);
        }
        // The side: the one the bounding non-horizontal columns point to.
        let mut score = 0.0;
        for (nb, own) in [
            (a.checked_sub(1), across[0]),
            ((b + 1 < n).then_some(b + 1), across[b - a]),
        ] {
            if let Some(j) = nb {
                let d = directions[j];
                let h = d.x.hypot(d.y);
                if h > 0.0 {
                    score += own.dot(d) / h;
                }
            }
        }
        let sign = if score < 0.0 { -1.0 } else { 1.0 };
        for (k, v) in across.into_iter().enumerate() {
            directions[a + k] = v * sign;
        }
        a = b + 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_normal(r: &Ribbon, t: [usize; 3]) -> DVec3 {
        (r.points[t[1]] - r.points[t[0]]).cross(r.points[t[2]] - r.points[t[0]])
    }

    #[test]
    fn ribbon_lies_in_plane_and_faces_way_up() {
        let o = Orientation::from_dip_direction_deg(35.0, 120.0).unwrap();
        let strike = o.strike_vector();
        let trace: Vec<DVec3> = (0..6)
            .map(|i| DVec3::new(500000.0, 4.1e6, 800.0) + strike * (i as f64 * 25.0))
            .collect();
        for overturned in [false, true] {
            let oo = o.with_overturned(overturned);
            let opts = RibbonOptions::default()
                .with_extent(Extent::Both {
                    up: 40.0,
                    down: 200.0,
                })
                .with_row_spacing(30.0);
            let r = build_ribbon(&trace, &[oo; 6], &opts).unwrap();
            assert_eq!(r.offsets.first().copied(), Some(-40.0));
            assert_eq!(r.offsets.last().copied(), Some(200.0));
            for p in &r.points {
                let dist = (*p - trace[0]).dot(o.normal());
                assert!(
                    dist.abs() < 1e-6,
                    "off plane by {dist} (overturned {overturned})"
                );
            }
            for t in &r.triangles {
                let n = tri_normal(&r, *t);
                assert!(
                    n.dot(oo.normal()) > 0.0,
                    "triangle {t:?} faces away (overturned {overturned})"
                );
            }
            // The down-dip row is deeper than the trace by offset * sin(dip).
            let deep = r.points[r.index(2, r.rows - 1)];
            let want = 800.0 - 200.0 * 35f64.to_radians().sin();
            assert!((deep.z - want).abs() < 1e-6, "z {} want {want}", deep.z);
            assert!(r.upward_columns.is_empty());
            assert!(r.folded_triangles.is_empty());
        }
    }

    #[test]
    fn ribbon_folding_on_a_tight_bend_is_reported() {
        // A trace turning through the northern half of a circle of radius 50 m, on a
        // plane dipping gently south (so the ribbon extends nearly horizontally, towards
        // the circle's centre): 200 m of ribbon on the inside of a 50 m bend must cross
        // itself.
        let o = Orientation::from_dip_direction_deg(5.0, 180.0).unwrap();
        let trace: Vec<DVec3> = (0..=10)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 10.0;
                DVec3::new(50.0 * a.cos(), 50.0 * a.sin(), 0.0)
            })
            .collect();
        let opts = RibbonOptions::default().with_extent(Extent::DownDip(200.0));
        let r = build_ribbon(&trace, &[o; 11], &opts.with_sweep(Sweep::AcrossTrace)).unwrap();
        assert!(!r.folded_triangles.is_empty(), "no fold reported");
        // Down the dip vector the rows are parallel: nothing folds.
        let r = build_ribbon(&trace, &[o; 11], &opts).unwrap();
        assert!(r.folded_triangles.is_empty());
        let straight: Vec<DVec3> = (0..=10)
            .map(|i| DVec3::new(10.0 * i as f64, 0.0, 0.0))
            .collect();
        let r = build_ribbon(&straight, &[o; 11], &RibbonOptions::default()).unwrap();
        assert!(r.folded_triangles.is_empty());
    }

    #[test]
    fn ribbon_unmarked_polarity_flip_is_reported() {
        // Same plane, but the middle stations' normals reversed without a mark.
        let o = Orientation::from_dip_direction_deg(40.0, 90.0).unwrap();
        let trace: Vec<DVec3> = (0..5)
            .map(|i| DVec3::new(0.0, i as f64 * 10.0, 0.0))
            .collect();
        let seq = [o, o, o.reversed(), o, o];
        let across = RibbonOptions::default().with_sweep(Sweep::AcrossTrace);
        let r = build_ribbon(&trace, &seq, &across).unwrap();
        assert_eq!(r.upward_columns, vec![2]);
        // Swept down the dip vector the ribbon still goes down, but the triangles next to
        // the reversed column face away from its way-up.
        let r = build_ribbon(&trace, &seq, &RibbonOptions::default()).unwrap();
        assert!(r.upward_columns.is_empty());
        assert!(!r.folded_triangles.is_empty());
    }

    #[test]
    fn ribbon_rejects_bad_input() {
        let o = Orientation::from_dip_direction_deg(40.0, 90.0).unwrap();
        let p = DVec3::new(1.0, 2.0, 3.0);
        assert!(matches!(
            build_ribbon(&[p, p], &[o, o], &RibbonOptions::default()),
            Err(RibbonError::TooShort(_))
        ));
        assert!(build_ribbon(&[p], &[o, o], &RibbonOptions::default()).is_err());
        let q = DVec3::new(f64::NAN, 0.0, 0.0);
        assert!(build_ribbon(&[p, q], &[o, o], &RibbonOptions::default()).is_err());
        let bad = RibbonOptions::default().with_row_spacing(0.0);
        assert!(build_ribbon(&[p, p + DVec3::Y], &[o, o], &bad).is_err());
        let bad = RibbonOptions::default().with_extent(Extent::DownDip(-5.0));
        assert!(build_ribbon(&[p, p + DVec3::Y], &[o, o], &bad).is_err());
    }

    /// A trace of `n` vertices 20 m apart heading along azimuth `az` (degrees).
    fn straight(n: usize, az: f64) -> Vec<DVec3> {
        let (sa, ca) = az.to_radians().sin_cos();
        (0..n)
            .map(|i| {
                DVec3::new(500_000.0, 4_100_000.0, 800.0)
                    + DVec3::new(sa, ca, 0.0) * (20.0 * i as f64)
            })
            .collect()
    }

    #[test]
    fn ribbon_options_bad_values_are_named() {
        let o = Orientation::from_dip_direction_deg(40.0, 90.0).unwrap();
        let tr = straight(3, 0.0);
        let cases = [
            (
                RibbonOptions::default().with_extent(Extent::UpDip(-5.0)),
                "up_width",
                "-5",
            ),
            (
                RibbonOptions::default().with_extent(Extent::DownDip(f64::NAN)),
                "width",
                "NaN",
            ),
            (
                RibbonOptions::default().with_extent(Extent::Both {
                    up: 10.0,
                    down: -1.5,
                }),
                "width",
                "-1.5",
            ),
            (
                RibbonOptions::default().with_extent(Extent::Both {
                    up: f64::INFINITY,
                    down: 1.0,
                }),
                "up_width",
                "inf",
            ),
            (
                RibbonOptions::default().with_max_length(f64::NAN),
                "max_length",
                "NaN",
            ),
            (
                RibbonOptions::default().with_max_length(-20.0),
                "max_length",
                "-20",
            ),
            (
                RibbonOptions::default()
                    .with_width_mode(WidthMode::Depth)
                    .with_max_length(0.0),
                "max_length",
                "0",
            ),
        ];
        for (opts, name, value) in cases {
            match build_ribbon(&tr, &[o; 3], &opts) {
                Err(e @ RibbonError::InvalidOption { option, .. }) => {
                    assert_eq!(option, name, "{opts:?}: {e}");
                    let msg = e.to_string();
                    assert!(msg.contains(name) && msg.contains(value), "{opts:?}: {msg}");
                }
                other => panic!("{opts:?}: expected InvalidOption {name}, got {other:?}"),
            }
        }
    }

    #[test]
    fn ribbon_along_dip_vertices_are_at_the_offsets() {
        let o = Orientation::from_dip_direction_deg(35.0, 120.0).unwrap();
        let tr = straight(5, 30.0);
        let opts = RibbonOptions::default().with_extent(Extent::Both {
            up: 40.0,
            down: 130.0,
        });
        let r = build_ribbon(&tr, &[o; 5], &opts).unwrap();
        for c in 0..r.columns {
            assert_eq!(
                &r.down_dip[c * r.rows..(c + 1) * r.rows],
                &r.offsets[..],
                "column {c}"
            );
            for k in 0..r.rows {
                assert_eq!(
                    r.points[r.index(c, k)],
                    tr[c] + r.directions[c] * r.offsets[k]
                );
            }
        }
        assert!(r.capped_columns.is_empty() && r.horizontal_columns.is_empty());
    }

    #[test]
    fn ribbon_depth_mode_reaches_the_depth_whatever_the_dip() {
        let tr = straight(4, 0.0);
        for dip in [10.0, 30.0, 60.0, 90.0] {
            let o = Orientation::from_dip_direction_deg(dip, 90.0).unwrap();
            for sweep in [Sweep::DipVector, Sweep::AcrossTrace] {
                let opts = RibbonOptions::default()
                    .with_extent(Extent::Both {
                        up: 60.0,
                        down: 230.0,
                    })
                    .with_row_spacing(50.0)
                    .with_width_mode(WidthMode::Depth)
                    .with_sweep(sweep);
                let r = build_ribbon(&tr, &[o; 4], &opts).unwrap();
                assert_eq!(r.offsets.first().copied(), Some(-60.0));
                assert_eq!(r.offsets.last().copied(), Some(230.0));
                assert!(
                    r.capped_columns.is_empty(),
                    "dip {dip}: {:?}",
                    r.capped_columns
                );
                let sd = dip.to_radians().sin();
                for c in 0..r.columns {
                    for k in 0..r.rows {
                        let q = r.points[r.index(c, k)];
                        let depth = tr[c].z - q.z;
                        let want = r.offsets[k];
                        assert!(
                            (depth - want).abs() <= 1e-9 * want.abs(),
                            "dip {dip} {sweep:?} column {c} row {k}: depth {depth} want {want}"
                        );
                        // In-plane length depth / sin(dip), on the plane.
                        let along = r.down_dip[r.index(c, k)];
                        assert!(
                            (along - want / sd).abs() <= 1e-9 * along.abs(),
                            "dip {dip}: along {along} want {}",
                            want / sd
                        );
                        assert!((q - tr[c]).dot(o.normal()).abs() < 1e-9);
                    }
                }
                if dip == 90.0 {
                    // Vertical: the in-plane length is the depth exactly.
                    assert_eq!(&r.down_dip[..r.rows], &r.offsets[..], "{sweep:?}");
                }
            }
        }
    }

    #[test]
    fn ribbon_depth_mode_caps_near_horizontal_columns() {
        let tr = straight(3, 0.0);
        let flat = Orientation::from_dip_direction_deg(0.1, 90.0).unwrap();
        let steep = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
        let depth = RibbonOptions::default()
            .with_extent(Extent::DownDip(100.0))
            .with_width_mode(WidthMode::Depth);
        // 100 m of depth down a 0.1-degree dip needs 57 km: capped at 10 x 100 m.
        let r = build_ribbon(&tr, &[flat, steep, steep], &depth).unwrap();
        assert_eq!(r.capped_columns, vec![0]);
        let last = r.rows - 1;
        assert!((r.down_dip[r.index(0, last)] - 1000.0).abs() < 1e-9);
        let d = r.points[r.index(0, last)] - tr[0];
        assert!((d.length() - 1000.0).abs() < 1e-9);
        assert!(
            (-d.z - 1000.0 * 0.1f64.to_radians().sin()).abs() < 1e-9,
            "{d:?}"
        );
        // Rows stay evenly spaced along the capped length.
        for k in 0..r.rows {
            let want = r.offsets[k] * 10.0;
            assert!((r.down_dip[r.index(0, k)] - want).abs() < 1e-9, "row {k}");
        }
        // Uncapped columns reach 100 m.
        assert!((tr[1].z - r.points[r.index(1, last)].z - 100.0).abs() < 1e-9);
        // An explicit cap.
        let r = build_ribbon(&tr, &[flat; 3], &depth.with_max_length(300.0)).unwrap();
        assert_eq!(r.capped_columns, vec![0, 1, 2]);
        assert!((r.down_dip[r.index(2, last)] - 300.0).abs() < 1e-9);
        // Along the dip nothing is capped.
        let r = build_ribbon(&tr, &[flat; 3], &depth.with_width_mode(WidthMode::AlongDip)).unwrap();
        assert!(r.capped_columns.is_empty());
    }

    #[test]
    fn ribbon_horizontal_plane_extends_across_the_trace() {
        let flat = Orientation::from_dip_direction_deg(0.0, 0.0).unwrap();
        for az in [0.0, 30.0, 200.0] {
            let tr = straight(5, az);
            let t = (tr[1] - tr[0]).normalize();
            for mode in [WidthMode::AlongDip, WidthMode::Depth] {
                for sweep in [Sweep::DipVector, Sweep::AcrossTrace] {
                    let opts = RibbonOptions::default()
                        .with_extent(Extent::DownDip(100.0))
                        .with_width_mode(mode)
                        .with_sweep(sweep);
                    let r = build_ribbon(&tr, &[flat; 5], &opts).unwrap();
                    let ctx = format!("azimuth {az} {mode:?} {sweep:?}");
                    assert_eq!(r.horizontal_columns, vec![0, 1, 2, 3, 4], "{ctx}");
                    let cap = if mode == WidthMode::Depth {
                        1000.0
                    } else {
                        100.0
                    };
                    if mode == WidthMode::Depth {
                        assert_eq!(r.capped_columns, vec![0, 1, 2, 3, 4], "{ctx}");
                    }
                    // The right-hand side of the direction of travel (to the round-off of
                    // UTM coordinates: 1e-9 m in 20 m).
                    let right = DVec3::new(t.y, -t.x, 0.0);
                    for c in 0..r.columns {
                        assert!(
                            (r.directions[c] - right).length() < 1e-9,
                            "{ctx}: {:?}",
                            r.directions[c]
                        );
                        for k in 0..r.rows {
                            let q = r.points[r.index(c, k)];
                            assert!(
                                (q.z - tr[c].z).abs() <= 1e-12,
                                "{ctx}: z {} at ({c}, {k})",
                                q.z
                            );
                            let d = q - tr[c];
                            assert!(
                                d.dot(t).abs() <= 1e-9 * d.length(),
                                "{ctx}: row not perpendicular: {d:?}"
                            );
                        }
                        let far = r.points[r.index(c, r.rows - 1)] - tr[c];
                        assert!((far.length() - cap).abs() < 1e-9, "{ctx}: {}", far.length());
                    }
                    assert!(r.folded_triangles.is_empty(), "{ctx}");
                }
            }
        }
    }

    #[test]
    fn ribbon_horizontal_columns_follow_the_neighbours_side() {
        // A trace heading north; right-hand is east. Dipping west on both sides of a
        // horizontal stretch, the horizontal columns extend west.
        let tr = straight(7, 0.0);
        let flat = Orientation::from_dip_direction_deg(0.0, 0.0).unwrap();
        for (dd, want) in [(270.0, DVec3::NEG_X), (90.0, DVec3::X)] {
            let o = Orientation::from_dip_direction_deg(30.0, dd).unwrap();
            for sweep in [Sweep::DipVector, Sweep::AcrossTrace] {
                let opts = RibbonOptions::default().with_sweep(sweep);
                let seqs = [
                    [o, o, flat, flat, flat, o, o],
                    // Only one neighbour: at the ends of the trace.
                    [flat, flat, o, o, o, o, o],
                    [o, o, o, o, o, flat, flat],
                ];
                for seq in seqs {
                    let r = build_ribbon(&tr, &seq, &opts).unwrap();
                    let hz: Vec<usize> = (0..7).filter(|&i| seq[i] == flat).collect();
                    assert_eq!(r.horizontal_columns, hz, "dd {dd} {sweep:?}");
                    for &c in &hz {
                        assert!(
                            (r.directions[c] - want).length() < 1e-12,
                            "dd {dd} {sweep:?} column {c}: {:?}",
                            r.directions[c]
                        );
                    }
                    assert!(r.folded_triangles.is_empty(), "dd {dd} {sweep:?}");
                }
            }
        }
    }
}
