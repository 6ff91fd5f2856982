//! Skinning: a family of section curves made compatible and interpolated across into
//! one tensor-product surface.

use glam::DVec4;

use super::{NurbsSurface, PatchError};
use crate::curve::{make_compatible, BandLu, Nurbs};

/// How the cross parameters `v_k` of the sections are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum CrossParameterization {
    /// Proportional to the distance between consecutive sections (the default).
    #[default]
    ChordLength,
    /// Proportional to its square root (Lee's centripetal rule: steadier where the
    /// spacing changes quickly).
    Centripetal,
}

/// Options of [`skin`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkinOptions {
    /// The degree across the sections (capped at the number of sections - 1; 3 by
    /// default).
    pub degree: usize,
    /// How the cross parameters follow the sections' spacing.
    pub parameterization: CrossParameterization,
}

impl Default for SkinOptions {
    fn default() -> Self {
        SkinOptions {
            degree: 3,
            parameterization: CrossParameterization::ChordLength,
        }
    }
}

/// A skinned surface with the cross parameter of each section.
#[derive(Debug, Clone, PartialEq)]
pub struct Skinned {
    /// The surface: `S(u, v_params[k])` is section `k` at its own parameter mapped
    /// linearly onto `u` in `[0, 1]`.
    pub surface: NurbsSurface,
    /// The cross parameter of each section, from 0 to 1.
    pub v_params: Vec<f64>,
    /// The sections after being made compatible (one degree, one knot vector).
    pub sections: Vec<Nurbs>,
}

/// Skin section curves, in order across: make them compatible
/// ([`make_compatible`]: domain `[0, 1]`, one degree, one knot vector), space their cross
/// parameters by the distance between consecutive sections (the mean over the
/// control points of the distance between corresponding control points, chord length
/// or its square root, normalised to `[0, 1]`), take the cross knots by averaging
/// (de Boor: interior knot `j` is the mean of `v_{j..j+q-1}`), and interpolate each
/// column of homogeneous control points at those parameters (one banded factorisation
/// for all columns). Interpolating the homogeneous points makes the surface pass through
/// every section exactly (to rounding), rational sections included; polynomial sections
/// give a polynomial surface.
///
/// # Errors
/// [`PatchError::TooFewSections`] (fewer than 2), [`PatchError::InvalidOption`] (degree
/// 0), [`PatchError::CoincidentSections`], [`PatchError::NonPositiveWeight`] (rational
/// sections whose weights the interpolation cannot keep positive), and the curve errors
/// of making them compatible.
pub fn skin(sections: &[Nurbs], opts: &SkinOptions) -> Result<Skinned, PatchError> {
    if opts.degree == 0 {
        return Err(PatchError::InvalidOption {
            option: "cross degree",
            value: "0".into(),
            reason: "must be at least 1",
        });
    }
    if sections.len() < 2 {
        return Err(PatchError::TooFewSections {
            needed: 2,
            degree: opts.degree,
            got: sections.len(),
        });
    }
    let q = opts.degree.min(sections.len() - 1);
    let comp = make_compatible(sections)?;
    let nu = comp[0].homogeneous().len();
    let k = comp.len();
    let pts: Vec<Vec<glam::DVec3>> = comp.iter().map(Nurbs::control_points).collect();
    let mut v = vec![0.0; k];
    for s in 1..k {
        let d: f64 = (0..nu)
            .map(|i| (pts[s][i] - pts[s - 1][i]).length())
            .sum::<f64>()
            / nu as f64;
        if d <= 0.0 || !d.is_finite() {
            return Err(PatchError::CoincidentSections { first: s - 1 });
        }
        let step = match opts.parameterization {
            CrossParameterization::ChordLength => d,
            CrossParameterization::Centripetal => d.sqrt(),
        };
        v[s] = v[s - 1] + step;
    }
    let total = v[k - 1];
    for x in &mut v {
        *x /= total;
    }
    v[k - 1] = 1.0;
    let mut knots = vec![0.0; q + 1];
    for j in 1..k - q {
        knots.push(v[j..j + q].iter().sum::<f64>() / q as f64);
    }
    knots.extend(std::iter::repeat_n(1.0, q + 1));
    let lu = BandLu::collocation(&knots, q, &v).ok_or_else(|| {
        PatchError::InvalidSurface("the cross interpolation system is singular".into())
    })?;
    let rational = comp
        .iter()
        .any(|c| c.homogeneous().iter().any(|h| h.w != c.homogeneous()[0].w));
    // Solved relative to the first control point (small numbers at map coordinates:
    // the rounding of the solve stays far below that of the coordinates).
    let origin = pts[0][0];
    let shift = |h: DVec4, sign: f64| {
        DVec4::new(
            h.x + sign * origin.x * h.w,
            h.y + sign * origin.y * h.w,
            h.z + sign * origin.z * h.w,
            h.w,
        )
    };
    let mut ctrl = vec![DVec4::ZERO; nu * k];
    let mut col = vec![DVec4::ZERO; k];
    for i in 0..nu {
        for (s, c) in comp.iter().enumerate() {
            let h = c.homogeneous()[i];
            // Polynomial sections: weight 1 exactly (a B-spline, not a rational one).
            col[s] = shift(if rational { h } else { h / h.w }, -1.0);
        }
        lu.solve(&mut col);
        for (j, h) in col.iter().enumerate() {
            let h = if rational {
                shift(*h, 1.0)
            } else {
                shift(DVec4::new(h.x, h.y, h.z, 1.0), 1.0)
            };
            if h.w.is_nan() || h.w <= 0.0 {
                return Err(PatchError::NonPositiveWeight { i, j, weight: h.w });
            }
            ctrl[j * nu + i] = h;
        }
    }
    let surface =
        NurbsSurface::try_new(comp[0].degree(), q, comp[0].knots().to_vec(), knots, ctrl)?;
    Ok(Skinned {
        surface,
        v_params: v,
        sections: comp,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{C2Spline, EndCondition, Parameterization, RationalBezier};
    use glam::DVec3;

    /// Sections of a syncline-like trough at uneven spacing: a C2 spline, a rational
    /// Bézier and a polyline among them.
    fn sections() -> Vec<Nurbs> {
        let mut out = Vec::new();
        for (k, y) in [0.0, 40.0, 70.0, 150.0, 170.0, 260.0].iter().enumerate() {
            let depth = -100.0 - 0.2 * y;
            let nodes = [
                DVec3::new(-200.0, *y, 50.0),
                DVec3::new(-80.0, *y, depth * 0.6),
                DVec3::new(0.0, *y, depth),
                DVec3::new(120.0, *y, depth * 0.5),
                DVec3::new(210.0, *y, 40.0),
            ];
            let c = match k {
                1 => crate::curve::Bezier::new(vec![nodes[0], nodes[2], nodes[4]])
                    .unwrap()
                    .to_nurbs(),
                4 => Nurbs::from_polyline(&nodes).unwrap(),
                _ => {
                    C2Spline::through(&nodes, Parameterization::ChordLength, EndCondition::Natural)
                        .unwrap()
                        .to_nurbs()
                }
            };
            out.push(c);
        }
        out
    }

    /// Rational sections: Bézier ribs whose middle weight grows steadily across.
    fn rational_sections() -> Vec<Nurbs> {
        [0.0, 40.0, 70.0, 150.0, 170.0, 260.0]
            .iter()
            .enumerate()
            .map(|(k, y)| {
                let pts = [
                    DVec3::new(-200.0, *y, 50.0),
                    DVec3::new(0.0, *y, -300.0 - y),
                    DVec3::new(210.0, *y, 40.0),
                ];
                RationalBezier::new(&pts, &[1.0, 1.5 + 0.1 * k as f64, 1.0])
                    .unwrap()
                    .to_nurbs()
            })
            .collect()
    }

    fn through_every_section(secs: &[Nurbs], opts: &SkinOptions) -> f64 {
        let s = skin(secs, opts).unwrap();
        let mut worst: f64 = 0.0;
        for (k, c) in secs.iter().enumerate() {
            let (t0, t1) = c.domain();
            for a in 0..=500 {
                let t = t0 + (t1 - t0) * a as f64 / 500.0;
                let u = (t - t0) / (t1 - t0);
                let d = (s.surface.eval(u, s.v_params[k]) - c.eval(t)).length();
                worst = worst.max(d);
            }
        }
        worst
    }

    #[test]
    fn skin_of_rational_sections_is_rational_and_passes_through_them() {
        let secs = rational_sections();
        for degree in [1, 2, 3] {
            let opts = SkinOptions {
                degree,
                ..SkinOptions::default()
            };
            assert!(skin(&secs, &opts).unwrap().surface.is_rational());
            let worst = through_every_section(&secs, &opts);
            assert!(worst < 1e-9, "degree {degree}: off a section by {worst:e}");
        }
        // One section weighted far more than its neighbours: the cubic across overshoots
        // the weights below zero, which is refused.
        let mut harsh = rational_sections();
        let p = harsh[2].control_points();
        harsh[2] = RationalBezier::new(&p, &[1.0, 30.0, 1.0])
            .unwrap()
            .to_nurbs();
        let e = skin(&harsh, &SkinOptions::default()).unwrap_err();
        assert!(matches!(e, PatchError::NonPositiveWeight { .. }), "{e}");
    }

    #[test]
    fn skin_passes_through_every_section_at_its_own_parameters() {
        let secs = sections();
        for par in [
            CrossParameterization::ChordLength,
            CrossParameterization::Centripetal,
        ] {
            for degree in [1, 2, 3, 5] {
                let opts = SkinOptions {
                    degree,
                    parameterization: par,
                };
                let s = skin(&secs, &opts).unwrap();
                assert_eq!(s.surface.degree_v(), degree.min(5));
                assert!(!s.surface.is_rational());
                let worst = through_every_section(&secs, &opts);
                assert!(
                    worst < 1e-9,
                    "{par:?} degree {degree}: off a section by {worst:e}"
                );
            }
        }
    }

    #[test]
    fn skin_of_polynomial_sections_is_polynomial_and_rejects_bad_input() {
        let secs = sections();
        let s = skin(&secs, &SkinOptions::default()).unwrap();
        assert!(!s.surface.is_rational());
        assert!(s.surface.weights().iter().all(|w| *w == 1.0));
        assert!(matches!(
            skin(&secs[..1], &SkinOptions::default()),
            Err(PatchError::TooFewSections { got: 1, .. })
        ));
        let dup = vec![secs[0].clone(), secs[0].clone(), secs[1].clone()];
        let e = skin(&dup, &SkinOptions::default()).unwrap_err();
        assert_eq!(e, PatchError::CoincidentSections { first: 0 });
        assert_eq!(
            e.to_string(),
            "section curves 1 and 2 coincide (distance 0 between them)"
        );
    }
}
