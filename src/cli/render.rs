//! `georibbon render FILES... -o PICTURE.(svg|png)`: a picture of GOCAD objects without
//! a 3D package — in map view or in perspective, optionally over a DEM's hillshade.
//!
//! Drawing is plotters' (SVG and RGB bitmap backends); the PNG is encoded with the
//! `png` crate and both are written atomically. Surfaces are drawn far to near
//! (painter's algorithm): enough for ribbons, skeletons and topography at picture sizes.
//! There is no text in the picture (no fonts needed).

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context};
use georibbon::export::{property_range, usable, viridis};
use georibbon::gis::Dem;
use georibbon::gocad::Object;
use glam::DVec3;
use plotters::prelude::*;

/// How the objects are seen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// From above, north up, true to scale.
    Map,
    /// From `--azimuth` and `--elevation`, through a pinhole camera.
    Perspective,
}

/// Arguments of `georibbon render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// GOCAD files to draw (TSurf, PLine, VSet).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The picture: `.svg` or `.png`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Map view or perspective.
    #[arg(long, value_enum, default_value_t = View::Map)]
    pub view: View,
    /// Perspective: the direction the viewer looks from, degrees clockwise from north.
    #[arg(long, default_value_t = 135.0)]
    pub azimuth: f64,
    /// Perspective: the viewer's height above the horizon, degrees (0 to 90).
    #[arg(long, default_value_t = 30.0)]
    pub elevation: f64,
    /// Colour surfaces, lines and points by this property (viridis over its range);
    /// objects without it keep their own colour.
    #[arg(long, value_name = "PROPERTY")]
    pub color_by: Option<String>,
    /// A DEM drawn as a hillshade underneath (translucent in perspective).
    #[arg(long)]
    pub dem: Option<PathBuf>,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
    /// Picture height in pixels (default: from the drawing's shape, at most 2 x width).
    #[arg(long)]
    pub height: Option<u32>,
    /// Vertical exaggeration in perspective.
    #[arg(long, default_value_t = 1.0)]
    pub vertical_exaggeration: f64,
}

/// What to draw, in model coordinates.
enum Shape {
    Triangle([DVec3; 3]),
    Segment([DVec3; 2]),
    Point(DVec3),
}

struct Item {
    shape: Shape,
    /// sRGB 0..1 before shading.
    colour: [f32; 3],
    /// Opacity 0..1.
    alpha: f64,
    /// Lambert-shade triangles.
    shade: bool,
}

/// Distinct object colours (sRGB 0..1), cycled.
const PALETTE: [[f32; 3]; 8] = [
    [0.20, 0.42, 0.75],
    [0.85, 0.45, 0.10],
    [0.25, 0.62, 0.30],
    [0.78, 0.20, 0.22],
    [0.55, 0.40, 0.72],
    [0.55, 0.36, 0.28],
    [0.85, 0.40, 0.65],
    [0.45, 0.45, 0.45],
];
const NO_VALUE: [f32; 3] = [0.6, 0.6, 0.6];
/// The light comes from the north-west, 45 degrees up.
const LIGHT: DVec3 = DVec3::new(-0.5, 0.5, std::f64::consts::FRAC_1_SQRT_2);
/// The most DEM cells drawn along a side (the DEM is subsampled to this).
const DEM_CELLS_MAP: usize = 400;
const DEM_CELLS_PERSPECTIVE: usize = 160;

/// Run `georibbon render`.
pub fn run(args: &RenderArgs, quiet: bool) -> anyhow::Result<()> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if ext != "svg" && ext != "png" {
        bail!(
            "{}: the picture must be .svg or .png, not {:?}",
            args.output.display(),
            ext
        );
    }
    if !(0.0..=90.0).contains(&args.elevation) {
        bail!("--elevation {}: expected 0 to 90 degrees", args.elevation);
    }
    if !(args.vertical_exaggeration.is_finite() && args.vertical_exaggeration > 0.0) {
        bail!(
            "--vertical-exaggeration {}: expected a positive number",
            args.vertical_exaggeration
        );
    }
    if !(16..=20000).contains(&args.width) {
        bail!("--width {}: expected 16 to 20000 pixels", args.width);
    }
    let mut objects = Vec::new();
    for f in args.files.iter().chain(args.dem.as_ref()) {
        if f == &args.output {
            bail!("{}: the picture would overwrite an input", f.display());
        }
    }
    for f in &args.files {
        if f == &args.output {
            bail!("{}: the picture would overwrite an input", f.display());
        }
        objects.extend(super::convert::read_gocad(f, quiet)?);
    }
    let range = match &args.color_by {
        Some(name) => Some(property_range(&objects, name).with_context(|| {
            format!("--color-by {name:?}: no object has values of a property of that name with one value per vertex")
        })?),
        None => None,
    };
    let mut items = Vec::new();
    for (k, o) in objects.iter().enumerate() {
        object_items(o, PALETTE[k % PALETTE.len()], args, range, &mut items);
    }
    if let Some(path) = &args.dem {
        let dem = Dem::read_path(path).with_context(|| format!("reading {}", path.display()))?;
        dem_items(&dem, args.view, &mut items);
    }
    if items.is_empty() {
        bail!("nothing to draw: the objects have no finite vertices");
    }
    let camera = Camera::new(args, &items)?;
    let (w, h) = camera.size;
    match ext.as_str() {
        "svg" => {
            let mut text = String::new();
            {
                let area = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
                draw(&area, &camera, &mut items)?;
            }
            georibbon::fsutil::write_atomic(&args.output, |w| w.write_all(text.as_bytes()))
                .with_context(|| format!("writing {}", args.output.display()))?;
        }
        _ => {
            let mut rgb = vec![0u8; w as usize * h as usize * 3];
            {
                let area = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                draw(&area, &camera, &mut items)?;
            }
            let png = encode_png(&rgb, w, h)?;
            georibbon::fsutil::write_atomic(&args.output, |w| w.write_all(&png))
                .with_context(|| format!("writing {}", args.output.display()))?;
        }
    }
    if !quiet {
        eprintln!(
            "drew {} object(s) ({} shapes) to {} ({w} x {h} px)",
            objects.len(),
            items.len(),
            args.output.display()
        );
    }
    Ok(())
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().context("encoding PNG")?;
        writer.write_image_data(rgb).context("encoding PNG")?;
    }
    Ok(out)
}

/// The colour of each vertex of `o` by the `--color-by` property, if it has it.
fn vertex_colours(
    o: &Object,
    args: &RenderArgs,
    range: Option<(f64, f64)>,
) -> Option<Vec<[f32; 3]>> {
    let (name, (lo, hi)) = (args.color_by.as_deref()?, range?);
    let p = o
        .properties()
        .iter()
        .find(|p| p.name == name && p.esize == 1)?;
    let span = if hi > lo { hi - lo } else { 1.0 };
    Some(
        (0..o.vertex_count())
            .map(|i| match p.values.get(i) {
                Some(&v) if usable(p, v) => viridis((v - lo) / span),
                _ => NO_VALUE,
            })
            .collect(),
    )
}

fn mean(cs: &[[f32; 3]]) -> [f32; 3] {
    let n = cs.len() as f32;
    let mut m = [0.0; 3];
    for c in cs {
        for k in 0..3 {
            m[k] += c[k] / n;
        }
    }
    m
}

fn object_items(
    o: &Object,
    base: [f32; 3],
    args: &RenderArgs,
    range: Option<(f64, f64)>,
    out: &mut Vec<Item>,
) {
    let pts = o.points();
    let colours = vertex_colours(o, args, range);
    let colour_of = |ids: &[usize]| -> [f32; 3] {
        match &colours {
            Some(c) => mean(&ids.iter().map(|&i| c[i]).collect::<Vec<_>>()),
            None => base,
        }
    };
    let ok = |i: usize| pts.get(i).is_some_and(|p| p.is_finite());
    match o {
        Object::TSurf(t) => {
            for tri in t.parts.iter().flat_map(|k| &k.triangles) {
                if tri.iter().all(|&i| ok(i)) {
                    out.push(Item {
                        shape: Shape::Triangle([pts[tri[0]], pts[tri[1]], pts[tri[2]]]),
                        colour: colour_of(tri),
                        alpha: 1.0,
                        shade: true,
                    });
                }
            }
        }
        Object::PLine(l) => {
            let dark = base.map(|c| c * 0.6);
            for s in l.parts.iter().flat_map(|k| &k.segments) {
                if s.iter().all(|&i| ok(i)) {
                    out.push(Item {
                        shape: Shape::Segment([pts[s[0]], pts[s[1]]]),
                        colour: if colours.is_some() {
                            colour_of(s)
                        } else {
                            dark
                        },
                        alpha: 1.0,
                        shade: false,
                    });
                }
            }
        }
        Object::VSet(_) => {
            for (i, p) in pts.iter().enumerate() {
                if p.is_finite() {
                    out.push(Item {
                        shape: Shape::Point(*p),
                        colour: colour_of(&[i]),
                        alpha: 1.0,
                        shade: false,
                    });
                }
            }
        }
    }
}

/// The DEM, subsampled, as triangles coloured by hillshade.
fn dem_items(dem: &Dem, view: View, out: &mut Vec<Item>) {
    let most = match view {
        View::Map => DEM_CELLS_MAP,
        View::Perspective => DEM_CELLS_PERSPECTIVE,
    };
    let step = dem.ncols.max(dem.nrows).div_ceil(most).max(1);
    let (alpha, shade) = match view {
        View::Map => (1.0, false),
        View::Perspective => (0.45, false),
    };
    let node = |r: usize, c: usize| -> Option<DVec3> {
        let z = dem.get(r, c)?;
        if dem.is_nodata(z) || !z.is_finite() {
            return None;
        }
        let (x, y) = dem.transform.cell_centre(r, c);
        Some(DVec3::new(x, y, z))
    };
    let mut r = 0;
    while r + step < dem.nrows {
        let mut c = 0;
        while c + step < dem.ncols {
            let corners = [
                node(r, c),
                node(r, c + step),
                node(r + step, c + step),
                node(r + step, c),
            ];
            if let [Some(a), Some(b), Some(cc), Some(d)] = corners {
                for tri in [[a, b, cc], [a, cc, d]] {
                    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
                    let hs = n.dot(LIGHT).abs() as f32;
                    let g = 0.35 + 0.6 * hs;
                    out.push(Item {
                        shape: Shape::Triangle(tri),
                        colour: [g, g, g * 0.97],
                        alpha,
                        shade,
                    });
                }
            }
            c += step;
        }
        r += step;
    }
}

/// Model coordinates to pixels.
struct Camera {
    view: View,
    /// Perspective: the eye, its forward, right and up unit vectors.
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// Centre of the drawing (for vertical exaggeration).
    centre: DVec3,
    exaggeration: f64,
    /// Projected coordinates to pixels: `px = (u - u0) * scale + margin`.
    u0: f64,
    v1: f64,
    scale: f64,
    margin: f64,
    size: (u32, u32),
}

impl Camera {
    fn new(args: &RenderArgs, items: &[Item]) -> anyhow::Result<Camera> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for it in items {
            for p in corners(&it.shape) {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        let centre = (lo + hi) * 0.5;
        let diag = (hi - lo).length().max(1e-9);
        let (az, el) = (args.azimuth.to_radians(), args.elevation.to_radians());
        let towards_eye = DVec3::new(az.sin() * el.cos(), az.cos() * el.cos(), el.sin());
        let eye = centre + towards_eye * (2.5 * diag);
        let forward = -towards_eye;
        // Looking straight down, "up" on the picture is north.
        let right = if forward.cross(DVec3::Z).length() < 1e-9 {
            DVec3::X
        } else {
            forward.cross(DVec3::Z).normalize()
        };
        let up = right.cross(forward);
        let mut cam = Camera {
            view: args.view,
            eye,
            forward,
            right,
            up,
            centre,
            exaggeration: args.vertical_exaggeration,
            u0: 0.0,
            v1: 0.0,
            scale: 1.0,
            margin: 0.0,
            size: (args.width, 0),
        };
        let (mut ulo, mut uhi, mut vlo, mut vhi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for it in items {
            for p in corners(&it.shape) {
                let (u, v, _) = cam.project(*p);
                ulo = ulo.min(u);
                uhi = uhi.max(u);
                vlo = vlo.min(v);
                vhi = vhi.max(v);
            }
        }
        let (du, dv) = ((uhi - ulo).max(1e-12), (vhi - vlo).max(1e-12));
        let w = args.width as f64;
        cam.margin = (w * 0.03).round();
        let inner_w = w - 2.0 * cam.margin;
        let h = match args.height {
            Some(h) => {
                if !(16..=20000).contains(&h) {
                    bail!("--height {h}: expected 16 to 20000 pixels");
                }
                h as f64
            }
            None => (inner_w * dv / du + 2.0 * cam.margin)
                .clamp(16.0, 2.0 * w)
                .round(),
        };
        let inner_h = h - 2.0 * cam.margin;
        cam.scale = (inner_w / du).min(inner_h / dv);
        // Centre the drawing.
        cam.u0 = ulo - (inner_w / cam.scale - du) * 0.5;
        cam.v1 = vhi + (inner_h / cam.scale - dv) * 0.5;
        cam.size = (args.width, h as u32);
        Ok(cam)
    }

    /// Projected (u, v) and depth (larger = farther) of a model point.
    fn project(&self, p: DVec3) -> (f64, f64, f64) {
        match self.view {
            View::Map => (p.x, p.y, -p.z),
            View::Perspective => {
                let q = DVec3::new(
                    p.x,
                    p.y,
                    self.centre.z + (p.z - self.centre.z) * self.exaggeration,
                );
                let d = q - self.eye;
                let depth = d.dot(self.forward).max(1e-9);
                (d.dot(self.right) / depth, d.dot(self.up) / depth, depth)
            }
        }
    }

    fn pixel(&self, p: DVec3) -> (i32, i32) {
        let (u, v, _) = self.project(p);
        (
            ((u - self.u0) * self.scale + self.margin).round() as i32,
            ((self.v1 - v) * self.scale + self.margin).round() as i32,
        )
    }
}

fn corners(s: &Shape) -> &[DVec3] {
    match s {
        Shape::Triangle(t) => t,
        Shape::Segment(t) => t,
        Shape::Point(p) => std::slice::from_ref(p),
    }
}

fn rgba(c: [f32; 3], alpha: f64) -> RGBAColor {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBAColor(b(c[0]), b(c[1]), b(c[2]), alpha)
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    cam: &Camera,
    items: &mut [Item],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("drawing: {e}");
    area.fill(&WHITE).map_err(err)?;
    // Far first; in map view lines and points above surfaces.
    let key = |it: &Item| -> (u8, f64) {
        let layer = match (&it.shape, cam.view) {
            (Shape::Triangle(_), View::Map) if it.alpha < 1.0 || !it.shade => 0,
            (Shape::Triangle(_), _) => 1,
            (Shape::Segment(_), View::Map) => 2,
            (Shape::Point(_), View::Map) => 3,
            _ => 1,
        };
        let c = corners(&it.shape);
        let depth = c.iter().map(|p| cam.project(*p).2).sum::<f64>() / c.len() as f64;
        (layer, -depth)
    };
    items.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    for it in items.iter() {
        match &it.shape {
            Shape::Triangle(t) => {
                let mut c = it.colour;
                if it.shade {
                    let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
                    let s = (0.45 + 0.55 * n.dot(LIGHT).abs()) as f32;
                    c = c.map(|v| v * s);
                }
                let px: Vec<(i32, i32)> = t.iter().map(|p| cam.pixel(*p)).collect();
                area.draw(&Polygon::new(px, rgba(c, it.alpha).filled()))
                    .map_err(err)?;
            }
            Shape::Segment(s) => {
                let px: Vec<(i32, i32)> = s.iter().map(|p| cam.pixel(*p)).collect();
                area.draw(&PathElement::new(
                    px,
                    rgba(it.colour, it.alpha).stroke_width(2),
                ))
                .map_err(err)?;
            }
            Shape::Point(p) => {
                area.draw(&Circle::new(
                    cam.pixel(*p),
                    3,
                    rgba(it.colour, it.alpha).filled(),
                ))
                .map_err(err)?;
            }
        }
    }
    area.present().map_err(err)?;
    Ok(())
}
