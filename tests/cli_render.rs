//! `georibbon render`: SVG and PNG pictures of the demo that decode and are not blank,
//! and a map view that puts a known triangle where its coordinates say.

mod common;

use std::path::Path;

use common::georibbon;

fn golden(name: &str) -> String {
    common::root()
        .join("testdata/golden/demo")
        .join(name)
        .display()
        .to_string()
}

/// Width, height and RGB bytes of a PNG.
fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{path:?}");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The share of pixels that are not white, and the number of distinct colours.
fn coverage(rgb: &[u8]) -> (f64, usize) {
    let px: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let drawn = px.iter().filter(|c| **c != [255, 255, 255]).count();
    let distinct: std::collections::BTreeSet<[u8; 3]> = px.iter().copied().collect();
    (drawn as f64 / px.len() as f64, distinct.len())
}

#[test]
fn demo_pictures_decode_and_are_not_blank() {
    let dir = tempfile::tempdir().unwrap();
    let dem = common::demo_dir().join("dem.tif").display().to_string();
    let png_path = dir.path().join("demo.png");
    let out = georibbon(&[
        "render",
        &golden("ribbons.ts"),
        &golden("traces.pl"),
        "--view",
        "perspective",
        "--dem",
        &dem,
        "--width",
        "600",
        "-o",
        png_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, rgb) = decode_png(&png_path);
    assert_eq!(w, 600);
    assert!(h >= 16, "height {h}");
    let (drawn, colours) = coverage(&rgb);
    assert!(
        drawn > 0.2,
        "{:.1}% of the perspective picture drawn",
        drawn * 100.0
    );
    assert!(
        colours > 50,
        "{colours} colours: shading and hillshade expected"
    );

    let svg_path = dir.path().join("demo.svg");
    let out = georibbon(&[
        "render",
        &golden("ribbons.ts"),
        &golden("traces.pl"),
        &golden("stations.vs"),
        "--color-by",
        "dip",
        "-o",
        svg_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg_path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("SVG parses: {e}"));
    let count = |tag: &str| doc.descendants().filter(|n| n.has_tag_name(tag)).count();
    let triangles: usize = ["ribbons.ts"]
        .iter()
        .flat_map(|f| georibbon::gocad::read_path(Path::new(&golden(f))).unwrap())
        .map(|o| o.triangle_count())
        .sum();
    assert_eq!(
        count("polygon"),
        triangles,
        "one polygon per ribbon triangle"
    );
    assert!(count("polyline") > 0, "the traces are drawn");
    assert!(count("circle") > 0, "the stations are drawn");
}

#[test]
fn map_view_puts_a_triangle_where_its_coordinates_say() {
    let dir = tempfile::tempdir().unwrap();
    // A right triangle filling the lower-left half of a 1000 m square (plus a far
    // corner point so the square is the drawing's extent).
    let ts = dir.path().join("t.ts");
    std::fs::write(
        &ts,
        "GOCAD TSurf 1\nHEADER {\nname:t\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1000 0 0\nVRTX 3 0 1000 0\nTRGL 1 2 3\nEND\n\
         GOCAD VSet 1\nHEADER {\nname:corner\n}\nVRTX 1 1000 1000 0\nEND\n",
    )
    .unwrap();
    let png_path = dir.path().join("t.png");
    let out = georibbon(&[
        "render",
        ts.to_str().unwrap(),
        "--width",
        "200",
        "-o",
        png_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, rgb) = decode_png(&png_path);
    assert_eq!(
        (w, h),
        (200, 200),
        "a square drawing gives a square picture"
    );
    let at = |x: u32, y: u32| {
        let i = 3 * (y * w + x) as usize;
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    // Margin 3% = 6 px; the square spans pixels 6..194. (x, y) = (250, 250) m is inside
    // the triangle, (750, 750) m outside; north is up.
    let (inside, outside) = (at(6 + 47, 194 - 47), at(6 + 141, 194 - 141));
    assert_ne!(
        inside,
        [255, 255, 255],
        "inside the triangle at pixel (53, 147)"
    );
    assert_eq!(
        outside,
        [255, 255, 255],
        "outside the triangle at pixel (147, 53)"
    );
}

#[test]
fn bad_requests_are_refused_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.jpg");
    let out = georibbon(&["render", &golden("traces.pl"), "-o", p.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(".svg or .png"), "{err}");
    let p = dir.path().join("x.png");
    let out = georibbon(&[
        "render",
        &golden("traces.pl"),
        "--color-by",
        "nope",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("\"nope\""), "{err}");
    assert!(!p.exists(), "nothing written");
}
