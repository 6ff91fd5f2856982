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
    /// on balance (see [`extension_directions`](super::extension_directions)). It gives
    /// a strip of constant width even where the trace runs down the dip, but folds on
    /// the inside of any bend tighter than the ribbon is wide.
    AcrossTrace,
}

/// The default spacing of the rows of vertices across a ribbon, metres.
pub const DEFAULT_ROW_SPACING: f64 = 50.0;

/// Options of [`build_ribbon`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RibbonOptions {
    /// How far the ribbon reaches from the trace.
    pub extent: Extent,
    /// Which direction the rows take.
    pub sweep: Sweep,
    /// Spacing of the rows of vertices across the ribbon, metres (default 50 m). The
    /// outermost row is always at the full extent.
    pub row_spacing: f64,
}

impl Default for RibbonOptions {
    fn default() -> Self {
        Self {
            extent: Extent::default(),
            sweep: Sweep::default(),
            row_spacing: DEFAULT_ROW_SPACING,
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
}

/// A structural ribbon: `columns` x `rows` vertices, column `c` being trace vertex `c`
/// and row `r` the signed distance `offsets[r]` along the down-dip direction (negative
/// up-dip). Vertex `(c, r)` is `points[c * rows + r]`.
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
    /// Signed distance of each row from the trace, metres (negative = up-dip).
    pub offsets: Vec<f64>,
    /// The orientation at each column.
    pub orientations: Vec<Orientation>,
    /// The unit down-dip direction at each column.
    pub directions: Vec<DVec3>,
    /// Columns whose down-dip direction points upward by more than 10 degrees: where
    /// the orientations' polarity disagrees with the rest of the ribbon (an unmarked
    /// overturned station, say). Empty for consistent data.
    pub upward_columns: Vec<usize>,
    /// Triangles (indices into `triangles`) that face away from the way-up side: where
    /// the trace bends more tightly than the ribbon is wide, neighbouring rows cross on
    /// the inside of the bend and the strip folds over itself. Empty when the trace's
    /// radius of curvature exceeds the ribbon's extent everywhere.
    pub folded_triangles: Vec<usize>,
}

impl Ribbon {
    /// Index of vertex `(column, row)`.
    pub fn index(&self, column: usize, row: usize) -> usize {
        column * self.rows + row
    }
}

/// Build a ribbon from a 3D trace and one orientation per trace vertex.
///
/// At each vertex the ribbon extends within the local plane — down its dip vector, or
/// across the trace (see [`Sweep`]) — as a straight row of vertices at `row_spacing`;
/// each quad between two columns and two rows is split into two triangles along the same
/// diagonal. The triangles are wound once for the whole ribbon so that they face the
/// way-up side on balance; any that still face away are listed in
/// [`Ribbon::folded_triangles`].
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
    for (name, v) in [("up-dip extent", up), ("down-dip extent", down)] {
        if !v.is_finite() || v < 0.0 {
            return Err(RibbonError::InvalidOption {
                option: if name.starts_with("up") {
                    "up"
                } else {
                    "width"
                },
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
    let directions = match opts.sweep {
        Sweep::DipVector => orientations.iter().map(Orientation::dip_vector).collect(),
        Sweep::AcrossTrace => extension_directions(trace, orientations)?,
    };
    let rows = offsets.len();
    let columns = trace.len();
    let mut points = Vec::with_capacity(rows * columns);
    for (p, d) in trace.iter().zip(&directions) {
        for &o in &offsets {
            points.push(*p + *d * o);
        }
    }
    // Winding: one choice for the whole ribbon, the one whose triangle normals agree
    // with the way-up normals on balance.
    let mut tris = Vec::with_capacity(2 * (rows - 1) * (columns - 1));
    let mut agree = 0.0;
    for c in 0..columns - 1 {
        for r in 0..rows - 1 {
            let v00 = c * rows + r;
            let v01 = v00 + 1;
            let v10 = v00 + rows;
            let v11 = v10 + 1;
            let nrm = (points[v10] - points[v00]).cross(points[v11] - points[v00]);
            agree += nrm.dot(orientations[c].normal() + orientations[c + 1].normal());
            tris.push([v00, v10, v11]);
            tris.push([v00, v11, v01]);
        }
    }
    if agree < 0.0 {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    let folded_triangles = tris
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            let nrm = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]);
            nrm.dot(orientations[t[0] / rows].normal()) <= 0.0
        })
        .map(|(i, _)| i)
        .collect();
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
        orientations: orientations.to_vec(),
        directions,
        upward_columns,
        folded_triangles,
    })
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
}
