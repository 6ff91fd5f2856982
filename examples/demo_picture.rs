//! Draw the demo's result as an SVG picture: the ribbons seen obliquely from the
//! south-east, over the DEM, with the draped traces — `docs/demo_ribbons.svg`.
//!
//! ```text
//! cargo run --release --example demo_picture
//! ```
//!
//! Ribbons are shaded by their facing (lighter where they face the viewer) and coloured
//! by polarity: blue upright, orange overturned; the skeleton surface of `top_A`'s
//! syncline (`[skeleton]`) is green, its ribs dark green; the topography is translucent,
//! so they show through it below the traces (black: contacts, red: the fault). A simple
//! painter's algorithm (far polygons first) is enough at this size.

use std::fmt::Write as _;
use std::path::Path;

use georibbon::pipeline::{self, NoProgress};
use glam::DVec3;

/// A polygon to draw: depth towards the viewer, its corners on screen, its SVG fill.
type Quad = (f64, Vec<(f64, f64)>, String);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = root.join("testdata/demo");
    let mut cfg = pipeline::Config::from_path(&base.join("pipeline.toml"))?;
    cfg.resolve_paths(&base);
    let model = pipeline::build(&cfg, &mut NoProgress)?;
    let dem = georibbon::gis::Dem::read_path(&cfg.inputs.dem)?;

    // View from the south-south-east, 25 degrees above the horizon; z exaggerated 1.5x.
    let az = 160f64.to_radians();
    let el = 25f64.to_radians();
    let toward_viewer = DVec3::new(az.sin() * el.cos(), az.cos() * el.cos(), el.sin());
    let forward = -toward_viewer;
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let e = dem.extent();
    let centre = DVec3::new((e.xmin + e.xmax) / 2.0, (e.ymin + e.ymax) / 2.0, 1000.0);
    let exaggerate = |p: DVec3| DVec3::new(p.x, p.y, centre.z + (p.z - centre.z) * 1.5);
    let project = |p: DVec3| {
        let q = exaggerate(p) - centre;
        (q.dot(right), -q.dot(up), q.dot(toward_viewer))
    };

    // Quads to draw: (depth, points, fill).
    let mut quads: Vec<Quad> = Vec::new();
    let step = 8;
    let light = DVec3::new(-0.4, 0.3, 0.85).normalize();
    for r in (0..dem.nrows - step).step_by(step) {
        for c in (0..dem.ncols - step).step_by(step) {
            let corner = |rr: usize, cc: usize| {
                let (x, y) = dem.transform.cell_centre(rr, cc);
                DVec3::new(x, y, dem.get(rr, cc).unwrap_or(centre.z))
            };
            let p = [
                corner(r, c),
                corner(r, c + step),
                corner(r + step, c + step),
                corner(r + step, c),
            ];
            let n = (exaggerate(p[1]) - exaggerate(p[0]))
                .cross(exaggerate(p[3]) - exaggerate(p[0]))
                .normalize();
            let shade = (0.55 + 0.45 * n.dot(light).abs()).clamp(0.0, 1.0);
            let g = (150.0 + 90.0 * shade) as u8;
            let pts = p.map(|q| {
                let (x, y, _) = project(q);
                (x, y)
            });
            let depth = p.iter().map(|q| project(*q).2).sum::<f64>() / 4.0;
            quads.push((
                depth,
                pts.to_vec(),
                format!("rgb({g},{g},{})' fill-opacity='0.45", g.saturating_sub(12)),
            ));
        }
    }
    for rb in model.ribbons.iter().map(|r| &r.ribbon) {
        for c in (0..rb.columns.saturating_sub(6)).step_by(6) {
            for k in 0..rb.rows - 1 {
                let p = [
                    rb.points[rb.index(c, k)],
                    rb.points[rb.index(c + 6, k)],
                    rb.points[rb.index(c + 6, k + 1)],
                    rb.points[rb.index(c, k + 1)],
                ];
                let n = rb.orientations[c].normal();
                let facing = n.dot(toward_viewer).abs();
                let (r0, g0, b0) = if rb.orientations[c].is_overturned() {
                    (230.0, 120.0, 30.0)
                } else {
                    (40.0, 110.0, 200.0)
                };
                let f = 0.55 + 0.45 * facing;
                let pts = p.map(|q| {
                    let (x, y, _) = project(q);
                    (x, y)
                });
                let depth = p.iter().map(|q| project(*q).2).sum::<f64>() / 4.0;
                quads.push((
                    depth,
                    pts.to_vec(),
                    format!(
                        "rgb({},{},{})",
                        (r0 * f) as u8,
                        (g0 * f) as u8,
                        (b0 * f) as u8
                    ),
                ));
            }
        }
    }
    // The skeleton surface: its triangles, shaded by facing.
    if let Some(sk) = &model.skeleton {
        let mesh = &sk.surface;
        for t in &mesh.triangles {
            let p = t.map(|v| mesh.points[v]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            let f = 0.55 + 0.45 * n.dot(toward_viewer).abs();
            let pts: Vec<(f64, f64)> = p
                .iter()
                .map(|q| {
                    let (x, y, _) = project(*q);
                    (x, y)
                })
                .collect();
            let depth = p.iter().map(|q| project(*q).2).sum::<f64>() / 3.0;
            quads.push((
                depth,
                pts,
                format!(
                    "rgb({},{},{})",
                    (60.0 * f) as u8,
                    (170.0 * f) as u8,
                    (90.0 * f) as u8
                ),
            ));
        }
    }
    // Far first. The DEM is translucent, so the ribbons show through it where they
    // run beneath the topography.
    // (Depth grows towards the viewer.)
    quads.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, pts, _) in &quads {
        for (x, y) in pts {
            xmin = xmin.min(*x);
            xmax = xmax.max(*x);
            ymin = ymin.min(*y);
            ymax = ymax.max(*y);
        }
    }
    let pad = 100.0;
    let (w, h) = (xmax - xmin + 2.0 * pad, ymax - ymin + 2.0 * pad);
    let mut s = String::new();
    writeln!(
        s,
        "<svg xmlns='http://www.w3.org/2000/svg' width='960' height='{}' viewBox='{:.0} {:.0} {:.0} {:.0}'>",
        (960.0 * h / w).round(),
        xmin - pad,
        ymin - pad,
        w,
        h
    )?;
    writeln!(
        s,
        "<rect x='{:.0}' y='{:.0}' width='{w:.0}' height='{h:.0}' fill='white'/>",
        xmin - pad,
        ymin - pad
    )?;
    for (_, pts, fill) in &quads {
        let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.0},{y:.0}")).collect();
        let stroke = fill.split('\'').next().unwrap_or(fill);
        writeln!(
            s,
            "<polygon points='{}' fill='{fill}' stroke='{stroke}' stroke-width='2'/>",
            p.join(" ")
        )?;
    }
    // The skeleton's ribs, over the polygons.
    for rib in model.skeleton.iter().flat_map(|sk| &sk.skeleton.ribs) {
        let p: Vec<String> = rib
            .points
            .iter()
            .map(|q| {
                let (x, y, _) = project(*q);
                format!("{x:.0},{y:.0}")
            })
            .collect();
        writeln!(
            s,
            "<polyline points='{}' fill='none' stroke='#1b5e20' stroke-width='8'/>",
            p.join(" ")
        )?;
    }
    for t in &model.traces {
        let p: Vec<String> = t
            .points
            .iter()
            .step_by(2)
            .map(|q| {
                let (x, y, _) = project(*q + DVec3::new(0.0, 0.0, 5.0));
                format!("{x:.0},{y:.0}")
            })
            .collect();
        let colour = if t.trace.id.starts_with("fault") {
            "#d62728"
        } else {
            "#111111"
        };
        writeln!(
            s,
            "<polyline points='{}' fill='none' stroke='{colour}' stroke-width='14'/>",
            p.join(" ")
        )?;
    }
    s.push_str("</svg>\n");
    let out = root.join("docs/demo_ribbons.svg");
    std::fs::create_dir_all(out.parent().unwrap_or(Path::new(".")))?;
    std::fs::write(&out, s)?;
    println!("wrote {}", out.display());
    Ok(())
}
