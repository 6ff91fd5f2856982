//! Orientations from the shape of a draped trace: the rule of V's as a moving-window
//! plane fit.
//!
//! # The rule of V's
//! A planar contact meets uneven ground along a curve that lies in the contact's plane:
//! where it crosses a valley its map trace bends into a V (downstream when the bed dips
//! downstream more steeply than the valley floor, upstream otherwise; a vertical bed
//! crosses straight), and over a ridge it bends the other way. Draped on the DEM, the
//! trace is a 3D curve, and a stretch of it that is not a straight line defines the
//! plane it lies in. Where no strike/dip station is near a contact, its slope is
//! "calculated from the trace within an appropriate 3D distance" (de Kemp):
//! [`fit_plane_windows`] fits that plane over a moving window of the trace.
//!
//! # The window
//! One fit per trace vertex `i`, over the part of the trace whose arc length lies in
//! `[s_i - window / 2, s_i + window / 2]`, clipped to the trace (windows at the ends are
//! shorter: they are never shifted inwards, so a fit always describes the trace around
//! its own vertex). A closed trace is treated as open: the windows at its seam do not
//! wrap around.
//!
//! The trace is fitted as the continuous polyline, not as its vertices: the zeroth,
//! first and second moments `∫ dt`, `∫ p dt`, `∫ p pᵀ dt` (`t` arc length) are exact
//! for every segment (`l (m mᵀ + d dᵀ / 12)` for a segment of length `l`, midpoint `m`
//! and chord `d`), and the two segments the window cuts are clipped at its ends. So a
//! trace densified unevenly — more vertices where the drape added them — gives the same
//! plane as the same curve sampled evenly. The window slides along the trace with two
//! pointers (each segment enters and leaves the running sums once), so the whole trace
//! costs O(n).
//!
//! Precision: map coordinates are large (UTM eastings ~5e5 m, northings ~7e6 m) and the
//! second moments of such points cancel catastrophically. The running sums are therefore
//! formed about a *local* origin, a trace vertex inside the current window, which is
//! moved and the sums recomputed from scratch whenever the window has moved on by as
//! many segment entries and exits as it holds (at least 32), which keeps the cost O(n).
//! The window's centroid is then subtracted (`C = ∫ q qᵀ / L - c cᵀ` with `q`, `c`
//! relative to that nearby origin), so no moment ever sees the UTM magnitudes.
//!
//! # The fit
//! The covariance `C` of the window's curve is decomposed with a cyclic Jacobi
//! eigen-solver for symmetric 3x3 matrices (written here; glam has none): rotations
//! zero the off-diagonal entries until they are negligible next to the diagonal, which
//! gives orthonormal eigenvectors even for repeated eigenvalues. `λ1 >= λ2 >= λ3 >= 0`
//! are the variances along the principal axes; `σk = √λk` their standard deviations in
//! metres. The plane's normal is the eigenvector of `λ3`, and `rms = σ3` is exactly
//! the root-mean-square distance (weighted by arc length) of the window's curve to its
//! best-fit plane through the centroid. Computed from an eigenvalue, it is accurate to
//! about `√ε` times the window size (~1e-8 x window, a few micrometres): far below any
//! DEM's precision.
//!
//! # When a window defines a plane
//! Two questions, answered by the spreads `σ1 >= σ2 >= σ3`:
//!
//! - Is the window's curve far enough from a straight line? (A line lies in every plane
//!   through it.) The **planarity**
//!   ```text
//!   planarity = (σ2 - σ3) / σ1 = (σ2 / σ1) · (1 - σ3 / σ2)        in [0, 1]
//!   ```
//!   is 0 for a line or an isotropic scatter and 1 for a planar curve as wide as it is
//!   long (a circle): the first factor measures the distance from a line, the second
//!   the closeness to a plane. It must reach `min_planarity`.
//! - Is the plane well determined? The curve's scatter off its plane (`σ3`) over its
//!   width within the plane across the trace (`σ2`) is the angle by which errors of the
//!   points (or the bed's own curvature) can tilt the fitted plane about its long axis:
//!   the **tilt** `atan(σ3 / σ2)`, in degrees, must not exceed `max_tilt_deg`. (It does
//!   not divide by the square root of the number of points: errors of draped traces are
//!   correlated along the trace, so they do not average out.)
//!
//! A window failing either, or holding fewer than [`MIN_WINDOW_POINTS`] distinct trace
//! vertices, has no orientation (`None`): undefined, never guessed. Interpolate it from
//! the defined windows (e.g. with [`interpolate_along`](super::interpolate_along)) or
//! from stations.
//!
//! The planarity alone cannot judge a fit. A steep plane's trace is nearly straight in
//! map, whatever the relief. In the demo model (`tests/orient_geometry.rs`, 250 m
//! windows) the planar fault, dipping 75°, has planarity 0.008–0.03 (10th to 90th
//! percentile) and is fitted to within 0.11°, while the windows on the fold's steep,
//! curved limb that miss the truth by more than 10° have the same planarity
//! (0.004–0.03). What tells them apart is the tilt: 0.05–0.3° on the fault, 3–28°
//! (median 10°) on the curved limb, and below 2° for 90% of the windows within 3° of
//! the truth. Hence the defaults:
//!
//! - [`DEFAULT_MIN_PLANARITY`] = 0.01 only refuses near-lines. A nearly straight map
//!   trace has `σ1 ≈ window / √12` (144 m for 500 m); planarity 0.01 asks for `σ2 >=
//!   1.4 m` there, V's of about the vertical precision of a good DEM. Smaller V's are
//!   noise whatever their scatter.
//! - [`DEFAULT_MAX_TILT_DEG`] = 3°: with the bed curving or the points in error by more
//!   than 5% of the window's width across the trace, the normal is uncertain by more
//!   than ~3° about the trace's direction — the size of a field measurement's error, so
//!   a looser fit would be worse than a station. On the demo (250 m windows), limits
//!   of 2°, 3° and 4° put the 90th percentile of the ribbons' distance to the true
//!   horizon within 300 m down-dip at 80, 67 and 75 m; 6° at 86 m, 11° at 107 m and no
//!   limit at 115 m, as the curved steep limb comes in.
//!
//! What the window cannot see: a fold nose on low ground. Where relief is small, a
//! trace is nearly a structure contour of its horizon, and a contour bent by the fold
//! lies in a horizontal plane: planar, with a small tilt, and wrong by the fold's plunge.
//! Only stations (or a window short next to the fold's curvature, over relief) help.
//!
//! # Way-up and polarity
//! Geometry gives a plane, not which side is younger: a trace on an overturned limb
//! looks exactly like one on an upright limb dipping the same way. Every fitted normal
//! is therefore oriented **upward** (`z >= 0`, upright), and an overturned bed must be
//! marked from other evidence (a station, the geologist).
//!
//! For near-vertical planes the sign of `z` says nothing (noise flips it), and an
//! "upward" normal would jump between `±` horizontal from one window to the next along a
//! vertical fault-like contact. So a defined window whose dip is within
//! `vertical_band_deg` of vertical takes the sign that agrees (positive dot product)
//! with the previous defined window along the trace, starting from the nearest
//! non-steep defined window; a run of steep windows between two non-steep ones is
//! taken from the one before up to the run's steepest window and from the one after
//! beyond it, so if the two disagree the unavoidable sign change falls where the plane
//! is most vertical. Such windows' normals may point slightly downward; their polarity
//! is a continuity choice, not a finding.

use glam::DVec3;

use super::{OrientError, Orientation};
use crate::curve::polyline_arc_lengths;

/// Default window length, metres (arc length along the draped trace).
pub const DEFAULT_WINDOW: f64 = 500.0;

/// Default least planarity `(σ2 - σ3) / σ1` for a window to define a plane: V's of at
/// least ~1.4 m in a 500 m window (see [`fit_plane_windows`]).
pub const DEFAULT_MIN_PLANARITY: f64 = 0.01;

/// Default largest tilt uncertainty `atan(σ3 / σ2)`, degrees, for a window to define a
/// plane: about a field measurement's error (see [`fit_plane_windows`]).
pub const DEFAULT_MAX_TILT_DEG: f64 = 3.0;

/// Default half-width, in degrees, of the band of dips next to vertical within which
/// the normal's sign is propagated along the trace instead of taken upward.
pub const DEFAULT_VERTICAL_BAND_DEG: f64 = 10.0;

/// The fewest distinct trace vertices a window must contain to define a plane.
pub const MIN_WINDOW_POINTS: usize = 3;

/// Options of [`fit_plane_windows`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct GeometryOptions {
    /// Arc length of the moving window, metres (default [`DEFAULT_WINDOW`], 500 m). It
    /// must span several trace vertices (see [`check_window`]) and enough of the trace's
    /// bends to define a plane, yet be short next to the folds' wavelength, over which
    /// the plane changes.
    pub window: f64,
    /// Least planarity, in `[0, 1]`, for a window to define a plane (default
    /// [`DEFAULT_MIN_PLANARITY`], 0.01).
    pub min_planarity: f64,
    /// Largest tilt uncertainty `atan(σ3 / σ2)`, degrees in `(0, 90]`, for a window to
    /// define a plane (default [`DEFAULT_MAX_TILT_DEG`], 3°); 90 turns the test off.
    pub max_tilt_deg: f64,
    /// Dips within this many degrees of vertical, in `[0, 90]`, take the normal's sign
    /// from the neighbouring windows rather than upward (default
    /// [`DEFAULT_VERTICAL_BAND_DEG`], 10°).
    pub vertical_band_deg: f64,
}

impl Default for GeometryOptions {
    fn default() -> Self {
        Self {
            window: DEFAULT_WINDOW,
            min_planarity: DEFAULT_MIN_PLANARITY,
            max_tilt_deg: DEFAULT_MAX_TILT_DEG,
            vertical_band_deg: DEFAULT_VERTICAL_BAND_DEG,
        }
    }
}

impl GeometryOptions {
    /// Set the window length in metres.
    pub fn with_window(mut self, window: f64) -> Self {
        self.window = window;
        self
    }
    /// Set the least planarity, in `[0, 1]`.
    pub fn with_min_planarity(mut self, min_planarity: f64) -> Self {
        self.min_planarity = min_planarity;
        self
    }
    /// Set the largest tilt uncertainty in degrees, in `(0, 90]`.
    pub fn with_max_tilt_deg(mut self, max_tilt_deg: f64) -> Self {
        self.max_tilt_deg = max_tilt_deg;
        self
    }
    /// Set the near-vertical band in degrees, in `[0, 90]`.
    pub fn with_vertical_band_deg(mut self, band: f64) -> Self {
        self.vertical_band_deg = band;
        self
    }

    fn validate(&self) -> Result<(), GeometryError> {
        if !self.window.is_finite() || self.window <= 0.0 {
            return Err(GeometryError::InvalidOption {
                option: "window",
                value: self.window,
                reason: "must be a finite length > 0 metres",
            });
        }
        if !(0.0..=1.0).contains(&self.min_planarity) {
            return Err(GeometryError::InvalidOption {
                option: "min_planarity",
                value: self.min_planarity,
                reason: "must be in [0, 1]",
            });
        }
        if !(self.max_tilt_deg > 0.0 && self.max_tilt_deg <= 90.0) {
            return Err(GeometryError::InvalidOption {
                option: "max_tilt_deg",
                value: self.max_tilt_deg,
                reason: "must be in (0, 90] degrees",
            });
        }
        if !(0.0..=90.0).contains(&self.vertical_band_deg) {
            return Err(GeometryError::InvalidOption {
                option: "vertical_band_deg",
                value: self.vertical_band_deg,
                reason: "must be in [0, 90] degrees",
            });
        }
        Ok(())
    }
}

/// The best-fit plane of a trace over one window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowFit {
    /// Arc length of the window's centre (the trace vertex it belongs to), metres.
    pub s: f64,
    /// The plane, oriented upward (see [`fit_plane_windows`] on way-up); `None` where the
    /// window is too close to a straight line (planarity below `min_planarity`), its
    /// plane too uncertain (tilt above `max_tilt_deg`), or it holds too few distinct
    /// vertices to define one.
    pub orientation: Option<Orientation>,
    /// `(σ2 - σ3) / σ1`, in `[0, 1]`: 0 for a straight line, 1 for a circle.
    pub planarity: f64,
    /// The tilt uncertainty `atan(σ3 / σ2)`, degrees in `[0, 45]` (90 when `σ2 = 0`).
    pub tilt_deg: f64,
    /// Root-mean-square distance of the window's curve to its best-fit plane (arc-length
    /// weighted), metres. Reported for undefined windows too.
    pub rms: f64,
    /// Distinct trace vertices inside the window (consecutive repeats counted once).
    pub points: usize,
    /// Arc length of trace inside the window, metres: `window`, or less near the ends.
    pub length: f64,
    /// The window curve's centroid: the fitted plane passes through it.
    pub centroid: DVec3,
    /// Standard deviations `[σ1, σ2, σ3]` of the window's curve along its principal
    /// axes, metres, largest first.
    pub spread: [f64; 3],
}

/// Errors of [`fit_plane_windows`] and [`check_window`] (wrapped in
/// [`OrientError::Geometry`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A trace vertex with a NaN or infinite coordinate.
    #[error("trace vertex {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinitePoint {
        /// Vertex index (0-based).
        index: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// Finite coordinates so large that a segment's length overflows.
    #[error("trace segment {index} has a non-finite length: coordinates out of range")]
    LengthOverflow {
        /// Segment index (from vertex `index` to `index + 1`).
        index: usize,
    },
    /// Too few vertices to fit anything.
    #[error("a plane fit needs a trace of at least 2 vertices, got {0}")]
    TooFewPoints(usize),
    /// An option out of its range.
    #[error("invalid geometry option {option} = {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// Its value.
        value: f64,
        /// What was expected.
        reason: &'static str,
    },
    /// A window shorter than the spacing of the trace's vertices.
    #[error(
        "window {window} m is shorter than the drape spacing {spacing} m: a window must span \
         several trace vertices"
    )]
    WindowShorterThanSpacing {
        /// The window, metres.
        window: f64,
        /// The drape spacing, metres.
        spacing: f64,
    },
}

/// Refuse a `window` (metres) shorter than the drape `spacing` (metres) of the trace
/// vertices: such a window holds one or two vertices and can never define a plane.
/// Both must be finite and positive.
///
/// ```
/// use georibbon::orient::check_window;
/// assert!(check_window(500.0, 20.0).is_ok());
/// let e = check_window(20.0, 30.0).unwrap_err().to_string();
/// assert!(e.contains("window 20 m") && e.contains("drape spacing 30 m"), "{e}");
/// ```
pub fn check_window(window: f64, spacing: f64) -> Result<(), OrientError> {
    if !window.is_finite() || window <= 0.0 {
        return Err(GeometryError::InvalidOption {
            option: "window",
            value: window,
            reason: "must be a finite length > 0 metres",
        }
        .into());
    }
    if !spacing.is_finite() || spacing <= 0.0 {
        return Err(GeometryError::InvalidOption {
            option: "spacing",
            value: spacing,
            reason: "must be a finite length > 0 metres",
        }
        .into());
    }
    if window < spacing {
        return Err(GeometryError::WindowShorterThanSpacing { window, spacing }.into());
    }
    Ok(())
}

/// Fit the least-squares plane of the trace `points` (a draped 3D polyline, metres)
/// over a moving window of arc length `opts.window` centred at each vertex: one
/// [`WindowFit`] per vertex, in order. This is the rule of V's: a planar contact
/// crossing valleys and ridges traces a 3D curve in its own plane.
///
/// - The window is `[s - window/2, s + window/2]` in arc length, clipped at the trace's
///   ends (never shifted inwards). The polyline is fitted as a continuous curve (exact
///   arc-length moments of every segment, the two cut segments clipped), so uneven
///   vertex spacing does not bias it. O(n) time, by a sliding window whose sums are
///   formed about a nearby trace vertex (never about the UTM origin).
/// - The covariance's eigenvalues `λ1 >= λ2 >= λ3` (a cyclic Jacobi solver) give the
///   spreads `σk = √λk`; the normal is the eigenvector of `λ3`; `rms = σ3`.
/// - A window defines a plane when `planarity = (σ2 - σ3) / σ1 >= min_planarity` (far
///   enough from a straight line), `tilt = atan(σ3 / σ2) <= max_tilt_deg` (the scatter
///   off the plane small next to its width across the trace, so the plane is well
///   determined), and it holds at least [`MIN_WINDOW_POINTS`] distinct vertices.
///   Otherwise its orientation is `None`: undefined, never guessed.
/// - Way-up: geometry cannot tell an overturned bed, so normals point upward
///   (`z >= 0`), except within `vertical_band_deg` of vertical, where each defined
///   window takes the sign of its defined neighbours along the trace so that a vertical
///   contact does not flip from window to window.
///
/// A trace of zero length (all vertices equal) gives undefined windows; a closed trace
/// is treated as open. Errors for fewer than 2 vertices, a non-finite coordinate, or an
/// invalid option. The source's module docs give the reasoning and the defaults'
/// justification.
///
/// ```
/// use georibbon::orient::{fit_plane_windows, GeometryOptions};
/// use glam::DVec3;
/// // A contact on the plane z = 0.5 x (dipping west at 26.57°), mapped across a
/// // winding valley: its trace wanders in x as it runs north.
/// let trace: Vec<DVec3> = (0..200)
///     .map(|i| {
///         let y = 10.0 * i as f64;
///         let x = 150.0 * (y / 200.0).sin();
///         DVec3::new(x, y, 0.5 * x)
///     })
///     .collect();
/// let fits = fit_plane_windows(&trace, &GeometryOptions::default().with_window(400.0))?;
/// let o = fits[100].orientation.expect("a wavy trace defines its plane");
/// assert!((o.dip_deg() - 0.5f64.atan().to_degrees()).abs() < 1e-9);
/// assert!((o.dip_direction_deg() - 270.0).abs() < 1e-9);
/// assert!(fits[100].rms < 1e-4);
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn fit_plane_windows(
    points: &[DVec3],
    opts: &GeometryOptions,
) -> Result<Vec<WindowFit>, OrientError> {
    opts.validate()?;
    if points.len() < 2 {
        return Err(GeometryError::TooFewPoints(points.len()).into());
    }
    if let Some((index, p)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(GeometryError::NonFinitePoint {
            index,
            x: p.x,
            y: p.y,
            z: p.z,
        }
        .into());
    }
    let s = polyline_arc_lengths(points);
    if let Some(index) = (1..s.len()).find(|&i| !s[i].is_finite()) {
        return Err(GeometryError::LengthOverflow { index: index - 1 }.into());
    }
    let mut fits = Vec::with_capacity(points.len());
    let mut normals: Vec<Option<DVec3>> = Vec::with_capacity(points.len());
    let mut window = SlidingWindow::new(points, &s);
    let half = 0.5 * opts.window;
    for i in 0..points.len() {
        let (m, origin, distinct) = window.moments(i, half);
        let (fit, normal) = fit_one(s[i], &m, origin, distinct, opts);
        fits.push(fit);
        normals.push(normal);
    }
    orient_normals(&mut normals, opts.vertical_band_deg);
    for (fit, n) in fits.iter_mut().zip(&normals) {
        fit.orientation = match n {
            Some(n) => Some(Orientation::from_normal(*n)?),
            None => None,
        };
    }
    Ok(fits)
}

/// Arc-length moments of a piece of curve about some origin: `m0 = ∫ dt`,
/// `m1 = ∫ q dt`, `m2 = ∫ q qᵀ dt` (upper triangle: xx, yy, zz, xy, xz, yz).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Moments {
    m0: f64,
    m1: DVec3,
    m2: [f64; 6],
}

impl Moments {
    /// The exact moments of the segment `a`-`b` (relative to the origin) of length `l`:
    /// with midpoint `m` and chord `d`, `∫ q qᵀ dt = l (m mᵀ + d dᵀ / 12)`.
    fn segment(a: DVec3, b: DVec3, l: f64) -> Self {
        let m = 0.5 * (a + b);
        let d = b - a;
        let k = 1.0 / 12.0;
        Self {
            m0: l,
            m1: m * l,
            m2: [
                l * (m.x * m.x + k * d.x * d.x),
                l * (m.y * m.y + k * d.y * d.y),
                l * (m.z * m.z + k * d.z * d.z),
                l * (m.x * m.y + k * d.x * d.y),
                l * (m.x * m.z + k * d.x * d.z),
                l * (m.y * m.z + k * d.y * d.z),
            ],
        }
    }

    fn add(&mut self, o: &Moments) {
        self.m0 += o.m0;
        self.m1 += o.m1;
        for k in 0..6 {
            self.m2[k] += o.m2[k];
        }
    }

    fn sub(&mut self, o: &Moments) {
        self.m0 -= o.m0;
        self.m1 -= o.m1;
        for k in 0..6 {
            self.m2[k] -= o.m2[k];
        }
    }
}

/// Running moments of the whole segments inside a window, about a local origin.
struct SlidingWindow<'a> {
    p: &'a [DVec3],
    s: &'a [f64],
    /// Whole segments `lo..hi` (vertices `lo..=hi`) are in `sums`.
    lo: usize,
    hi: usize,
    origin: DVec3,
    sums: Moments,
    /// Zero-length segments among them (repeated vertices).
    repeats: usize,
    /// Segment entries and exits since `sums` was last recomputed.
    ops: usize,
}

/// The fewest updates between two recomputations of the running sums.
const REBASE_MIN_OPS: usize = 32;

impl<'a> SlidingWindow<'a> {
    fn new(p: &'a [DVec3], s: &'a [f64]) -> Self {
        Self {
            p,
            s,
            lo: 0,
            hi: 0,
            origin: p[0],
            sums: Moments::default(),
            repeats: 0,
            ops: 0,
        }
    }

    fn seg(&self, j: usize) -> Moments {
        Moments::segment(
            self.p[j] - self.origin,
            self.p[j + 1] - self.origin,
            self.s[j + 1] - self.s[j],
        )
    }

    /// The piece of segment `j` between arc lengths `u0 <= u1`.
    fn piece(&self, j: usize, u0: f64, u1: f64) -> Moments {
        let l = self.s[j + 1] - self.s[j];
        let (a, b) = (self.p[j] - self.origin, self.p[j + 1] - self.origin);
        if l <= 0.0 {
            return Moments::default();
        }
        let at = |u: f64| a + (b - a) * ((u - self.s[j]) / l);
        Moments::segment(at(u0), at(u1), u1 - u0)
    }

    /// Moments of the trace within `[s_i - half, s_i + half]`, the origin they are
    /// relative to, and the count of distinct vertices inside.
    fn moments(&mut self, i: usize, half: f64) -> (Moments, DVec3, usize) {
        let (s, n) = (self.s, self.p.len());
        let (a, b) = (s[i] - half, s[i] + half);
        // Vertex i is always inside its own window, so lo <= i <= hi.
        while self.hi + 1 < n && s[self.hi + 1] <= b {
            let m = self.seg(self.hi);
            self.sums.add(&m);
            self.repeats += usize::from(self.p[self.hi] == self.p[self.hi + 1]);
            self.hi += 1;
            self.ops += 1;
        }
        while s[self.lo] < a {
            let m = self.seg(self.lo);
            self.sums.sub(&m);
            self.repeats -= usize::from(self.p[self.lo] == self.p[self.lo + 1]);
            self.lo += 1;
            self.ops += 1;
        }
        if self.ops >= REBASE_MIN_OPS.max(self.hi - self.lo) {
            self.origin = self.p[i];
            let mut sums = Moments::default();
            for j in self.lo..self.hi {
                sums.add(&self.seg(j));
            }
            self.sums = sums;
            self.ops = 0;
        }
        let mut m = self.sums;
        if self.lo > 0 {
            m.add(&self.piece(self.lo - 1, a, s[self.lo]));
        }
        if self.hi + 1 < n {
            m.add(&self.piece(self.hi, s[self.hi], b));
        }
        let distinct = self.hi - self.lo + 1 - self.repeats;
        (m, self.origin, distinct)
    }
}

/// The fit of one window from its moments (about `origin`); the unit normal (sign not
/// yet chosen) when the window defines a plane.
fn fit_one(
    s: f64,
    m: &Moments,
    origin: DVec3,
    distinct: usize,
    opts: &GeometryOptions,
) -> (WindowFit, Option<DVec3>) {
    let mut fit = WindowFit {
        s,
        orientation: None,
        planarity: 0.0,
        tilt_deg: 90.0,
        rms: 0.0,
        points: distinct,
        length: m.m0,
        centroid: origin,
        spread: [0.0; 3],
    };
    if m.m0 <= 0.0 {
        return (fit, None);
    }
    let c = m.m1 / m.m0;
    fit.centroid = origin + c;
    let inv = 1.0 / m.m0;
    let xx = m.m2[0] * inv - c.x * c.x;
    let yy = m.m2[1] * inv - c.y * c.y;
    let zz = m.m2[2] * inv - c.z * c.z;
    let xy = m.m2[3] * inv - c.x * c.y;
    let xz = m.m2[4] * inv - c.x * c.z;
    let yz = m.m2[5] * inv - c.y * c.z;
    let trace = xx + yy + zz;
    if !trace.is_finite() || trace <= 0.0 {
        return (fit, None);
    }
    // Scale to unit trace so that the solver sees numbers near 1.
    let k = 1.0 / trace;
    let e = sym_eigen3([
        [xx * k, xy * k, xz * k],
        [xy * k, yy * k, yz * k],
        [xz * k, yz * k, zz * k],
    ]);
    let sigma = e.values.map(|v| (v.max(0.0) * trace).sqrt());
    fit.spread = sigma;
    fit.rms = sigma[2];
    fit.planarity = if sigma[0] > 0.0 {
        ((sigma[1] - sigma[2]) / sigma[0]).clamp(0.0, 1.0)
    } else {
        0.0
    };
    if sigma[1] > 0.0 {
        fit.tilt_deg = sigma[2].atan2(sigma[1]).to_degrees();
    }
    let defined = distinct >= MIN_WINDOW_POINTS
        && fit.planarity >= opts.min_planarity
        && fit.tilt_deg <= opts.max_tilt_deg;
    let normal = e.vectors[2];
    if defined && normal.is_finite() && normal.length() > 0.5 {
        (fit, Some(normal))
    } else {
        (fit, None)
    }
}

/// Eigenvalues (largest first) and unit eigenvectors of a symmetric 3x3 matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SymEigen3 {
    /// Eigenvalues, largest first.
    pub(crate) values: [f64; 3],
    /// Unit eigenvectors, in the order of `values`.
    pub(crate) vectors: [DVec3; 3],
}

/// Cyclic Jacobi: rotate away each off-diagonal entry in turn until every one is
/// negligible next to both diagonal entries it couples (or exactly zero). Quadratically
/// convergent; a 3x3 matrix needs a handful of sweeps. The accumulated rotations are
/// orthonormal whatever the eigenvalue multiplicities.
pub(crate) fn sym_eigen3(m: [[f64; 3]; 3]) -> SymEigen3 {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let negligible = |a: &[[f64; 3]; 3], p: usize, q: usize| {
            let g = 1e3 * a[p][q].abs();
            a[p][q] == 0.0
                || (a[p][p].abs() + g == a[p][p].abs() && a[q][q].abs() + g == a[q][q].abs())
        };
        if negligible(&a, 0, 1) && negligible(&a, 0, 2) && negligible(&a, 1, 2) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = a[p][q];
            if apq == 0.0 {
                continue;
            }
            let (app, aqq) = (a[p][p], a[q][q]);
            let theta = (aqq - app) / (2.0 * apq);
            let t = if theta.abs() > 1e150 {
                0.5 / theta
            } else {
                let t = 1.0 / (theta.abs() + (theta * theta + 1.0).sqrt());
                if theta < 0.0 {
                    -t
                } else {
                    t
                }
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * c;
            a[p][p] = app - t * apq;
            a[q][q] = aqq + t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            let r = 3 - p - q;
            let (arp, arq) = (a[r][p], a[r][q]);
            a[r][p] = c * arp - sn * arq;
            a[p][r] = a[r][p];
            a[r][q] = sn * arp + c * arq;
            a[q][r] = a[r][q];
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - sn * vq;
                row[q] = sn * vp + c * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let col = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    SymEigen3 {
        values: idx.map(|k| a[k][k]),
        vectors: idx.map(col),
    }
}

/// Choose the sign of each defined normal: upward, except within `band_deg` of vertical,
/// where it follows the neighbouring defined windows (see the module docs: a run of
/// steep windows follows the non-steep window before it up to its steepest window, the
/// one after it beyond).
fn orient_normals(normals: &mut [Option<DVec3>], band_deg: f64) {
    let sin_band = band_deg.to_radians().sin();
    let defined: Vec<usize> = (0..normals.len())
        .filter(|&i| normals[i].is_some())
        .collect();
    let get = |normals: &[Option<DVec3>], i: usize| normals[i].unwrap_or(DVec3::Z);
    let steep = |n: DVec3| n.z.abs() < sin_band;
    for &i in &defined {
        let n = get(normals, i);
        if !steep(n) && n.z < 0.0 {
            normals[i] = Some(-n);
        }
    }
    // Follow `reference` along `run` (indices into `normals`), in the order given.
    let follow = |normals: &mut [Option<DVec3>], mut reference: DVec3, run: &[usize]| {
        for &i in run {
            let mut n = get(normals, i);
            if n.dot(reference) < 0.0 {
                n = -n;
            }
            normals[i] = Some(n);
            reference = n;
        }
    };
    let mut k = 0;
    while k < defined.len() {
        if !steep(get(normals, defined[k])) {
            k += 1;
            continue;
        }
        let start = k;
        while k < defined.len() && steep(get(normals, defined[k])) {
            k += 1;
        }
        let run = &defined[start..k];
        let before = start.checked_sub(1).map(|j| get(normals, defined[j]));
        let after = defined.get(k).map(|&j| get(normals, j));
        match (before, after) {
            (Some(b), Some(a)) => {
                // Split at the most vertical window of the run.
                let split = (0..run.len())
                    .min_by(|&x, &y| {
                        get(normals, run[x])
                            .z
                            .abs()
                            .total_cmp(&get(normals, run[y]).z.abs())
                    })
                    .unwrap_or(0);
                follow(normals, b, &run[..=split]);
                let back: Vec<usize> = run[split + 1..].iter().rev().copied().collect();
                follow(normals, a, &back);
            }
            (Some(b), None) => follow(normals, b, run),
            (None, Some(a)) => {
                let back: Vec<usize> = run.iter().rev().copied().collect();
                follow(normals, a, &back);
            }
            (None, None) => {
                let first = get(normals, run[0]);
                let first = if first.z < 0.0 { -first } else { first };
                follow(normals, first, run);
            }
        }
    }
}

/// The well-defined windows as orientation controls at their arc lengths, for
/// [`interpolate_along`](super::interpolate_along) to fill the undefined ones.
pub fn window_controls(fits: &[WindowFit]) -> Vec<super::OrientedSample> {
    fits.iter()
        .filter_map(|f| {
            f.orientation.map(|orientation| super::OrientedSample {
                s: f.s,
                orientation,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wavy path on the plane through `p0` with unit normal `n`: it runs along `u`
    /// and wanders along `v` (both in the plane) with amplitude about `amp`.
    fn wavy_on_plane(p0: DVec3, n: DVec3, count: usize, step: f64, amp: f64) -> Vec<DVec3> {
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        (0..count)
            .map(|i| {
                let t = i as f64 * step;
                p0 + u * t + v * (amp * (t / 40.0).sin() + 0.3 * amp * (t / 17.0).cos())
            })
            .collect()
    }

    fn normal_of(f: &WindowFit) -> DVec3 {
        f.orientation
            .unwrap_or_else(|| panic!("undefined window {f:?}"))
            .normal()
    }

    #[test]
    fn moments_segment_matches_quadrature() {
        let (a, b) = (DVec3::new(1.0, -2.0, 3.0), DVec3::new(4.0, 0.5, -1.0));
        let l = 7.0;
        let m = Moments::segment(a, b, l);
        // Midpoint rule with many sub-intervals: error O(h^2).
        let k = 20_000;
        let mut q = Moments::default();
        for i in 0..k {
            let t = (i as f64 + 0.5) / k as f64;
            let p = a + (b - a) * t;
            q.add(&Moments::segment(p, p, l / k as f64));
        }
        assert!((m.m0 - q.m0).abs() < 1e-10, "{} vs {}", m.m0, q.m0);
        assert!((m.m1 - q.m1).length() < 1e-9, "{:?} vs {:?}", m.m1, q.m1);
        for c in 0..6 {
            assert!(
                (m.m2[c] - q.m2[c]).abs() < 1e-6,
                "component {c}: {} vs {}",
                m.m2[c],
                q.m2[c]
            );
        }
    }

    #[test]
    fn sym_eigen3_reconstructs_rotated_diagonals() {
        let r = glam::DMat3::from_euler(glam::EulerRot::ZXY, 0.7, -1.1, 0.4);
        for diag in [
            [5.0, 2.0, 1e-9],
            [1.0, 1.0, 0.0],
            [3.0, 1e-12, 1e-12],
            [1.0, 1.0, 1.0],
            [2.0, 0.0, 0.0],
            [1e-3, 7.0, 0.5],
        ] {
            let d = glam::DMat3::from_diagonal(DVec3::from_array(diag));
            let m = r * d * r.transpose();
            let a = [
                [m.x_axis.x, m.y_axis.x, m.z_axis.x],
                [m.x_axis.y, m.y_axis.y, m.z_axis.y],
                [m.x_axis.z, m.y_axis.z, m.z_axis.z],
            ];
            let e = sym_eigen3(a);
            let mut want = diag;
            want.sort_by(|x, y| y.total_cmp(x));
            for k in 0..3 {
                assert!(
                    (e.values[k] - want[k]).abs() < 1e-14 * 8.0,
                    "diag {diag:?}: values {:?}",
                    e.values
                );
                let v = e.vectors[k];
                assert!((v.length() - 1.0).abs() < 1e-14, "diag {diag:?}: |v{k}|");
                // A v = lambda v.
                let av = m * v;
                assert!(
                    (av - v * e.values[k]).length() < 1e-13,
                    "diag {diag:?}: eigenpair {k} residual {}",
                    (av - v * e.values[k]).length()
                );
                for j in 0..k {
                    assert!(
                        v.dot(e.vectors[j]).abs() < 1e-14,
                        "diag {diag:?}: not orthogonal"
                    );
                }
            }
        }
    }

    #[test]
    fn fit_plane_windows_recovers_an_inclined_plane_along_a_wavy_path() {
        for (dip, dd) in [(30.0, 120.0), (5.0, 10.0), (60.0, 250.0), (85.0, 300.0)] {
            let o = Orientation::from_dip_direction_deg(dip, dd).unwrap();
            let p0 = DVec3::new(512_000.0, 7_004_000.0, 850.0);
            let pts = wavy_on_plane(p0, o.normal(), 400, 7.5, 60.0);
            let fits = fit_plane_windows(&pts, &GeometryOptions::default()).unwrap();
            assert_eq!(fits.len(), pts.len());
            for (i, f) in fits.iter().enumerate() {
                let n = normal_of(f);
                let err = n.cross(o.normal()).length();
                assert!(
                    err < 1e-9,
                    "dip {dip} dd {dd} window {i}: normal off by {err}"
                );
                // Upward, so the same sign as the (upright) truth.
                assert!(
                    n.dot(o.normal()) > 0.0,
                    "dip {dip} dd {dd} window {i}: flipped"
                );
                assert!(f.rms < 1e-5, "dip {dip} dd {dd} window {i}: rms {}", f.rms);
                assert!(f.planarity > 0.1 && f.planarity <= 1.0, "{}", f.planarity);
                assert!(
                    (f.centroid - p0).dot(o.normal()).abs() < 1e-6,
                    "centroid off the plane"
                );
            }
            // Interior windows are full length; end windows half.
            assert!(
                (fits[200].length - 500.0).abs() < 1e-6,
                "{}",
                fits[200].length
            );
            assert!((fits[0].length - 250.0).abs() < 1e-6, "{}", fits[0].length);
        }
    }

    #[test]
    fn fit_plane_windows_long_trace_keeps_precision() {
        // 400 km of trace at UTM coordinates: the running sums must keep moving their
        // origin along, or their cancellation would cost ~1e-7 in the normals here.
        let o = Orientation::from_dip_direction_deg(25.0, 160.0).unwrap();
        let pts = wavy_on_plane(
            DVec3::new(400_000.0, 6_500_000.0, 300.0),
            o.normal(),
            20_000,
            20.0,
            40.0,
        );
        let fits = fit_plane_windows(&pts, &GeometryOptions::default()).unwrap();
        let worst = fits
            .iter()
            .map(|f| normal_of(f).cross(o.normal()).length())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "worst normal error {worst} over 400 km");
    }

    #[test]
    fn fit_plane_windows_straight_line_is_undefined() {
        let d = DVec3::new(0.3, 0.9, -0.2).normalize();
        let pts: Vec<DVec3> = (0..300)
            .map(|i| DVec3::new(500_000.0, 7_000_000.0, 300.0) + d * (i as f64 * 10.0))
            .collect();
        let fits = fit_plane_windows(&pts, &GeometryOptions::default()).unwrap();
        for (i, f) in fits.iter().enumerate() {
            assert!(f.orientation.is_none(), "window {i} defined: {f:?}");
            assert!(f.planarity < 1e-6, "window {i}: planarity {}", f.planarity);
        }
    }

    #[test]
    fn fit_plane_windows_horizontal_circle_is_horizontal() {
        let r = 200.0;
        let pts: Vec<DVec3> = (0..=360)
            .map(|i| {
                let a = (i as f64).to_radians();
                DVec3::new(500_000.0 + r * a.cos(), 7_000_000.0 + r * a.sin(), 1234.5)
            })
            .collect();
        let fits = fit_plane_windows(&pts, &GeometryOptions::default()).unwrap();
        for (i, f) in fits.iter().enumerate() {
            let o = f.orientation.expect("an arc defines its plane");
            assert!(o.dip_deg() < 1e-9, "window {i}: dip {}", o.dip_deg());
            assert!(o.normal().z > 0.0);
            assert!(f.rms < 1e-6, "window {i}: rms {}", f.rms);
        }
    }

    #[test]
    fn fit_plane_windows_is_translation_invariant() {
        let o = Orientation::from_dip_direction_deg(40.0, 200.0).unwrap();
        let near = wavy_on_plane(DVec3::new(10.0, -20.0, 300.0), o.normal(), 300, 9.0, 50.0);
        // Add some off-plane relief so rms and planarity are not trivial.
        let near: Vec<DVec3> = near
            .iter()
            .enumerate()
            .map(|(i, p)| *p + o.normal() * (3.0 * (i as f64 / 3.0).sin()))
            .collect();
        let shift = DVec3::new(5e5, 7e6, 0.0);
        let far: Vec<DVec3> = near.iter().map(|p| *p + shift).collect();
        // Keep the scattered windows defined: the point is to compare them.
        let opts = GeometryOptions::default()
            .with_window(400.0)
            .with_max_tilt_deg(90.0);
        let a = fit_plane_windows(&near, &opts).unwrap();
        let b = fit_plane_windows(&far, &opts).unwrap();
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            let (nx, ny) = (normal_of(x), normal_of(y));
            assert!((nx - ny).length() < 1e-9, "window {i}: {nx} vs {ny}");
            assert!(
                (x.rms - y.rms).abs() < 1e-9,
                "window {i}: rms {} vs {}",
                x.rms,
                y.rms
            );
            assert!((x.planarity - y.planarity).abs() < 1e-9, "window {i}");
            assert!((x.s - y.s).abs() < 1e-6, "window {i}: s {} vs {}", x.s, y.s);
            assert!(
                (x.centroid + shift - y.centroid).length() < 1e-6,
                "window {i}"
            );
            assert!(x.rms > 0.5, "window {i}: relief lost, rms {}", x.rms);
        }
    }

    #[test]
    fn fit_plane_windows_uneven_spacing_matches_even() {
        // A non-planar wavy 3D polyline, then the same polyline with extra vertices
        // inserted unevenly on some segments: the continuous fit must not change. A
        // vertex-weighted fit (checked below) would.
        let even: Vec<DVec3> = (0..250)
            .map(|i| {
                let t = i as f64 * 10.0;
                DVec3::new(
                    600_000.0 + t,
                    7_100_000.0 + 80.0 * (t / 150.0).sin(),
                    500.0 + 40.0 * (t / 110.0).cos() + 0.02 * t,
                )
            })
            .collect();
        let mut rng = crate::demo::SplitMix64::new(7);
        let mut uneven = Vec::new();
        let mut original = Vec::new();
        for (i, w) in even.windows(2).enumerate() {
            original.push(uneven.len());
            uneven.push(w[0]);
            if i % 3 == 0 {
                let mut ts: Vec<f64> = (0..6).map(|_| rng.uniform()).collect();
                ts.sort_by(f64::total_cmp);
                for t in ts {
                    uneven.push(w[0] + (w[1] - w[0]) * t);
                }
            }
        }
        original.push(uneven.len());
        uneven.push(even[even.len() - 1]);
        let opts = GeometryOptions::default().with_window(300.0);
        let a = fit_plane_windows(&even, &opts).unwrap();
        let b = fit_plane_windows(&uneven, &opts).unwrap();
        for (i, &j) in original.iter().enumerate() {
            let (x, y) = (&a[i], &b[j]);
            assert!((x.s - y.s).abs() < 1e-9);
            assert!(
                (x.rms - y.rms).abs() < 1e-9,
                "vertex {i}: rms {} vs {}",
                x.rms,
                y.rms
            );
            assert!((x.planarity - y.planarity).abs() < 1e-9, "vertex {i}");
            match (x.orientation, y.orientation) {
                (Some(p), Some(q)) => {
                    assert!((p.normal() - q.normal()).length() < 1e-9, "vertex {i}")
                }
                (None, None) => {}
                other => panic!("vertex {i}: {other:?}"),
            }
        }
        // The vertex-weighted covariance of the same windows differs clearly.
        let vertex_rms = |pts: &[DVec3], centre: f64| {
            let s = polyline_arc_lengths(pts);
            let inside: Vec<DVec3> = pts
                .iter()
                .zip(&s)
                .filter(|(_, &t)| (t - centre).abs() <= 150.0)
                .map(|(p, _)| *p)
                .collect();
            let c = inside.iter().copied().sum::<DVec3>() / inside.len() as f64;
            let mut m = [[0.0; 3]; 3];
            for p in &inside {
                let q = (*p - c).to_array();
                for r in 0..3 {
                    for k in 0..3 {
                        m[r][k] += q[r] * q[k] / inside.len() as f64;
                    }
                }
            }
            sym_eigen3(m).values[2].max(0.0).sqrt()
        };
        let i = 120;
        let (ve, vu) = (vertex_rms(&even, a[i].s), vertex_rms(&uneven, a[i].s));
        assert!(
            (ve - vu).abs() > 1e-3,
            "vertex weighting should differ: {ve} vs {vu}"
        );
    }

    #[test]
    fn fit_plane_windows_vertical_plane_keeps_one_sign() {
        // A vertical plane striking north, mapped along a trace wiggling in z only:
        // the fitted normals are +-x with z ~ 0, and must all agree in sign.
        let pts: Vec<DVec3> = (0..500)
            .map(|i| {
                let y = i as f64 * 10.0;
                DVec3::new(
                    500_000.0 + 1e-7 * ((i * 7919) % 13) as f64,
                    7_000_000.0 + y,
                    400.0 + 60.0 * (y / 40.0).sin(),
                )
            })
            .collect();
        let fits = fit_plane_windows(&pts, &GeometryOptions::default()).unwrap();
        let first = normal_of(&fits[0]);
        assert!(first.x.abs() > 1.0 - 1e-9, "{first}");
        for (i, f) in fits.iter().enumerate() {
            let n = normal_of(f);
            assert!(n.dot(first) > 0.999, "window {i}: {n} flipped from {first}");
        }
        // A fault dipping 85 E then 85 W (through vertical) across the band: continuous
        // within the band, the normals never flip between neighbours except once.
        let mut flips = 0;
        let mut normals = vec![
            Some(DVec3::new(0.9, 0.0, 0.3).normalize()),
            Some(DVec3::new(-1.0, 0.0, 0.01).normalize()),
            Some(DVec3::new(1.0, 0.0, 0.002).normalize()),
            None,
            Some(DVec3::new(-1.0, 0.0, -0.03).normalize()),
            Some(DVec3::new(-0.9, 0.0, 0.3).normalize()),
        ];
        orient_normals(&mut normals, 10.0);
        let got: Vec<DVec3> = normals.iter().flatten().copied().collect();
        for w in got.windows(2) {
            flips += usize::from(w[0].dot(w[1]) < 0.0);
        }
        assert_eq!(flips, 1, "{got:?}");
        // The non-steep ends are upward; the flip is at the steepest (z = 0.002) window.
        assert!(got[0].z > 0.0 && got[4].z > 0.0, "{got:?}");
        assert!(
            got[1].x > 0.0 && got[2].x > 0.0 && got[3].x < 0.0,
            "{got:?}"
        );
    }

    #[test]
    fn fit_plane_windows_rejects_bad_input() {
        let p = DVec3::new(1.0, 2.0, 3.0);
        let ok = [p, p + DVec3::X, p + DVec3::Y];
        let opts = GeometryOptions::default();
        let e = fit_plane_windows(&[p], &opts).unwrap_err();
        assert!(e.to_string().contains("at least 2"), "{e}");
        let bad = [p, DVec3::new(1.0, f64::NAN, 0.0), p];
        let e = fit_plane_windows(&bad, &opts).unwrap_err();
        assert!(
            e.to_string().contains("vertex 1") && e.to_string().contains("NaN"),
            "{e}"
        );
        for w in [0.0, -5.0, f64::NAN, f64::INFINITY] {
            let e = fit_plane_windows(&ok, &opts.with_window(w)).unwrap_err();
            assert!(e.to_string().contains("window"), "window {w}: {e}");
        }
        assert!(fit_plane_windows(&ok, &opts.with_min_planarity(1.5)).is_err());
        assert!(fit_plane_windows(&ok, &opts.with_max_tilt_deg(0.0)).is_err());
        assert!(fit_plane_windows(&ok, &opts.with_vertical_band_deg(-1.0)).is_err());
        let huge = [DVec3::splat(-1e308), DVec3::splat(1e308)];
        let e = fit_plane_windows(&huge, &opts).unwrap_err();
        assert!(e.to_string().contains("segment 0"), "{e}");
        // All vertices equal: no error, nothing defined.
        let fits = fit_plane_windows(&[p, p, p], &opts).unwrap();
        assert!(fits
            .iter()
            .all(|f| f.orientation.is_none() && f.points == 1));
    }

    #[test]
    fn check_window_names_window_and_spacing() {
        let e = check_window(20.0, 30.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "window 20 m is shorter than the drape spacing 30 m: a window must span several \
             trace vertices"
        );
        assert!(check_window(30.0, 30.0).is_ok());
        assert!(check_window(0.0, 30.0).is_err());
        assert!(check_window(100.0, f64::NAN).is_err());
    }
}
