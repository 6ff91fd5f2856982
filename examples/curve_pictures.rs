//! Draw every curve kind with its nodes and intermediate (phantom) Bézier nodes as small
//! SVG pictures in `docs/curves/` (map view: x east, y north).
//!
//! `cargo run --example curve_pictures` regenerates them.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use georibbon::curve::{
    parameterize, sample_by_tolerance, Bezier, C1Options, C1Spline, C2Spline, EndCondition,
    G2Spline, ParamCurve, Parameterization, RationalBezier, RationalC2Spline, Shape, TangentMethod,
};
use glam::DVec3;

const W: f64 = 480.0;
const H: f64 = 300.0;

fn nodes() -> Vec<DVec3> {
    vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 3.0, 0.0),
        DVec3::new(5.0, 3.2, 0.0),
        DVec3::new(6.0, 0.5, 0.0),
        DVec3::new(8.5, -0.5, 0.0),
        DVec3::new(10.0, 2.5, 0.0),
    ]
}

struct Pic {
    body: String,
    lo: DVec3,
    hi: DVec3,
}

impl Pic {
    fn new(extra: &[DVec3]) -> Pic {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in extra {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        Pic {
            body: String::new(),
            lo,
            hi,
        }
    }
    fn xy(&self, p: DVec3) -> (f64, f64) {
        let s = ((W - 40.0) / (self.hi.x - self.lo.x)).min((H - 60.0) / (self.hi.y - self.lo.y));
        (
            20.0 + (p.x - self.lo.x) * s,
            H - 20.0 - (p.y - self.lo.y) * s,
        )
    }
    fn polyline(&mut self, pts: &[DVec3], style: &str) {
        let mut d = String::new();
        for (i, p) in pts.iter().enumerate() {
            let (x, y) = self.xy(*p);
            let _ = write!(d, "{}{x:.2},{y:.2} ", if i == 0 { "M" } else { "L" });
        }
        let _ = writeln!(self.body, r#"<path d="{d}" fill="none" {style}/>"#);
    }
    fn dot(&mut self, p: DVec3, r: f64, style: &str) {
        let (x, y) = self.xy(p);
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r}" {style}/>"#
        );
    }
    fn svg(&self, title: &str) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\" font-size=\"13\">\n\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"10\" y=\"18\">{title}</text>\n{}</svg>\n",
            self.body
        )
    }
}

fn draw(curve: &dyn ParamCurve, nodes: &[DVec3], title: &str, file: &str) -> std::io::Result<()> {
    let samples: Vec<DVec3> = sample_by_tolerance(curve, 1e-3)
        .map_err(std::io::Error::other)?
        .iter()
        .map(|s| s.point)
        .collect();
    let segs = curve.bezier_segments();
    let mut all: Vec<DVec3> = samples.clone();
    all.extend_from_slice(nodes);
    for s in &segs {
        all.extend(s.control_points());
    }
    let mut pic = Pic::new(&all);
    for s in &segs {
        pic.polyline(
            &s.control_points(),
            r##"stroke="#999" stroke-width="1" stroke-dasharray="4 3""##,
        );
    }
    pic.polyline(&samples, r##"stroke="#1f5fa8" stroke-width="2.2""##);
    for p in curve.intermediate_nodes() {
        pic.dot(
            p,
            3.5,
            r##"fill="white" stroke="#d2691e" stroke-width="1.5""##,
        );
    }
    for p in nodes {
        pic.dot(*p, 4.5, r##"fill="#222""##);
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/curves")
        .join(file);
    let svg = pic.svg(title);
    georibbon::fsutil::write_atomic::<std::io::Error, _>(&path, |w| w.write_all(svg.as_bytes()))?;
    println!("wrote {}", path.display());
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/curves"))?;
    let p = nodes();
    let t = parameterize(&p, Parameterization::ChordLength, false)?;
    draw(
        &Bezier::new(p.clone())?,
        &p,
        "Bézier (nodes = control points)",
        "bezier.svg",
    )?;
    let w = [1.0, 4.0, 1.0, 0.3, 1.0, 1.0];
    draw(
        &RationalBezier::new(&p, &w)?,
        &p,
        "rational Bézier, weights 1 4 1 0.3 1 1",
        "rational-bezier.svg",
    )?;
    draw(
        &C1Spline::interpolate(&t, &p, &C1Options::default())?,
        &p,
        "C1, Bessel tangents",
        "c1-bessel.svg",
    )?;
    draw(
        &C1Spline::interpolate(
            &t,
            &p,
            &C1Options::default().with_tangents(TangentMethod::Akima),
        )?,
        &p,
        "C1, Akima tangents",
        "c1-akima.svg",
    )?;
    draw(
        &C1Spline::interpolate(
            &t,
            &p,
            &C1Options::default()
                .with_tangents(TangentMethod::CatmullRom)
                .with_shape(Shape::default().with_tension(0.5)),
        )?,
        &p,
        "C1, Catmull-Rom, tension 0.5",
        "c1-tension.svg",
    )?;
    draw(
        &C1Spline::interpolate(
            &t,
            &p,
            &C1Options::default()
                .with_tangents(TangentMethod::CatmullRom)
                .with_shape(Shape::default().with_continuity(-0.6)),
        )?,
        &p,
        "C1 kind, Kochanek-Bartels continuity -0.6 (corners)",
        "c1-continuity.svg",
    )?;
    draw(
        &C2Spline::interpolate(&t, &p, EndCondition::NotAKnot)?,
        &p,
        "C2, not-a-knot ends",
        "c2.svg",
    )?;
    draw(
        &C2Spline::interpolate(&t, &p, EndCondition::Natural)?,
        &p,
        "C2, natural ends",
        "c2-natural.svg",
    )?;
    let ring = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(4.0, -1.0, 0.0),
        DVec3::new(8.0, 0.5, 0.0),
        DVec3::new(7.0, 4.0, 0.0),
        DVec3::new(3.0, 3.0, 0.0),
    ];
    let tc = parameterize(&ring, Parameterization::Centripetal, true)?;
    draw(
        &C2Spline::interpolate_closed(&tc, &ring)?,
        &ring,
        "C2, closed (periodic), centripetal",
        "c2-closed.svg",
    )?;
    draw(
        &RationalC2Spline::interpolate(
            &t,
            &p,
            &[1.0, 5.0, 5.0, 1.0, 1.0, 1.0],
            EndCondition::NotAKnot,
        )?,
        &p,
        "rational C2, weights 1 5 5 1 1 1",
        "rational-c2.svg",
    )?;
    draw(
        &G2Spline::interpolate(
            &t,
            &p,
            &[0.0, 10.0, 10.0, 0.0, 0.0, 0.0],
            EndCondition::NotAKnot,
        )?,
        &p,
        "G2 ν-spline, tension 10 at nodes 1 and 2",
        "g2.svg",
    )?;
    Ok(())
}
