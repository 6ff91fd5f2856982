//! Property tests: random objects round-trip exactly through write + read; random
//! corruption of a valid file gives an error or an object, never a panic.

mod common;

use georibbon::gocad::{
    self, Border, CoordinateSystem, ILine, Object, PLine, Property, ReadOptions, TFace, TSurf,
    VSet, ZPositive,
};
use glam::DVec3;
use proptest::prelude::*;

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e7..1e7f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(0.0),
        Just(-0.0),
        (-1000i64..1000).prop_map(|i| i as f64),
    ]
}

fn point() -> impl Strategy<Value = DVec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn word() -> impl Strategy<Value = String> {
    "[A-Za-z0-9_*.+-]{1,10}"
}

fn spaced() -> impl Strategy<Value = String> {
    // Text with inner (and, for quoted tokens, outer) spaces.
    "[ A-Za-z0-9_]{0,10}"
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        "[A-Za-z0-9_]([A-Za-z0-9_ .]{0,8}[A-Za-z0-9_])?"
    ]
}

fn crs() -> impl Strategy<Value = Option<CoordinateSystem>> {
    prop::option::of((
        spaced(),
        prop::array::uniform3(word()),
        prop::array::uniform3(word()),
        any::<bool>(),
        prop::option::of(spaced()),
        prop::option::of(word()),
    ))
    .prop_map(|o| {
        o.map(|(name, an, au, depth, proj, datum)| {
            let mut c = CoordinateSystem::new(&name);
            c.axis_name = an;
            c.axis_unit = au;
            c.zpositive = if depth {
                ZPositive::Depth
            } else {
                ZPositive::Elevation
            };
            c.projection = proj;
            c.datum = datum;
            c
        })
    })
}

#[derive(Debug, Clone)]
struct PropSpec {
    name: String,
    esize: usize,
    no_data: Option<f64>,
    unit: Option<String>,
    class: Option<String>,
    seed: Vec<f64>,
}

fn props() -> impl Strategy<Value = Vec<PropSpec>> {
    prop::collection::vec(
        (
            spaced(),
            1usize..4,
            prop::option::of(coord()),
            prop::option::of(word()),
            prop::option::of(word()),
            prop::collection::vec(coord(), 1..8),
        )
            .prop_map(|(name, esize, no_data, unit, class, seed)| PropSpec {
                name,
                esize,
                no_data,
                unit: unit.filter(|u| u != "**none**"),
                class,
                seed,
            }),
        0..3,
    )
}

fn attach(n: usize, specs: &[PropSpec]) -> Vec<Property> {
    let mut out: Vec<Property> = Vec::new();
    for (k, s) in specs.iter().enumerate() {
        let values = (0..n * s.esize).map(|i| s.seed[i % s.seed.len()]).collect();
        // Names must be unique to be found by name; suffix the index.
        let mut p = Property::new(&format!("{}{k}", s.name), s.esize, values);
        p.no_data = s.no_data;
        p.unit = s.unit.clone();
        p.class = s.class.clone();
        out.push(p);
    }
    out
}

fn header(o: &mut gocad::Header, name: String, entries: Vec<(String, String)>) {
    o.name = name;
    o.entries = entries;
}

fn header_parts() -> impl Strategy<Value = (String, Vec<(String, String)>)> {
    (
        value(),
        prop::collection::vec(("[a-z*_]{1,8}", value()), 0..4),
    )
}

/// Part sizes and element seeds.
fn parts() -> impl Strategy<Value = Vec<(Vec<DVec3>, Vec<[u16; 3]>)>> {
    prop::collection::vec(
        (
            prop::collection::vec(point(), 0..6),
            prop::collection::vec(any::<[u16; 3]>(), 0..6),
        ),
        0..4,
    )
}

fn object() -> impl Strategy<Value = Object> {
    (
        0u8..3,
        header_parts(),
        crs(),
        props(),
        parts(),
        prop::collection::vec(any::<u16>(), 0..3),
        prop::option::of(spaced()),
    )
        .prop_map(
            |(kind, (name, entries), crs, specs, parts, extra, feature)| {
                let mut points = Vec::new();
                let mut ranges = Vec::new();
                for (p, _) in &parts {
                    let s = points.len();
                    points.extend_from_slice(p);
                    ranges.push(s..points.len());
                }
                let n = points.len();
                let idx = |v: u16| v as usize % n.max(1);
                // Elements of a part use vertices of that part and earlier ones.
                let upto = |end: usize, v: u16| v as usize % end.max(1);
                let mut o: Object = match kind {
                    0 => VSet::new("", points).into(),
                    1 => {
                        let mut l = PLine::new("");
                        l.points = points;
                        for (r, (_, el)) in ranges.iter().zip(&parts) {
                            let segs = if r.end == 0 {
                                vec![]
                            } else {
                                el.iter()
                                    .map(|e| [upto(r.end, e[0]), upto(r.end, e[1])])
                                    .collect()
                            };
                            l.parts.push(ILine::new(r.clone(), segs));
                        }
                        l.into()
                    }
                    _ => {
                        let mut t = TSurf::new("");
                        t.points = points;
                        for (r, (_, el)) in ranges.iter().zip(&parts) {
                            let tris = if r.end == 0 {
                                vec![]
                            } else {
                                el.iter().map(|e| e.map(|v| upto(r.end, v))).collect()
                            };
                            t.parts.push(TFace::new(r.clone(), tris));
                        }
                        if n > 0 {
                            t.bstones = extra.iter().map(|&v| idx(v)).collect();
                            t.borders = extra
                                .iter()
                                .map(|&v| Border {
                                    from: idx(v),
                                    to: idx(v / 2),
                                })
                                .collect();
                        }
                        t.into()
                    }
                };
                let props = attach(n, &specs);
                match &mut o {
                    Object::VSet(v) => {
                        header(&mut v.header, name, entries);
                        v.crs = crs;
                        v.properties = props;
                        v.meta.geological_feature = feature;
                    }
                    Object::PLine(v) => {
                        header(&mut v.header, name, entries);
                        v.crs = crs;
                        v.properties = props;
                        v.meta.geological_feature = feature;
                    }
                    Object::TSurf(v) => {
                        header(&mut v.header, name, entries);
                        v.crs = crs;
                        v.properties = props;
                        v.meta.geological_feature = feature;
                    }
                }
                o
            },
        )
}

fn roundtrip(objs: &[Object]) -> Vec<Object> {
    let mut w = Vec::new();
    gocad::write(&mut w, objs).unwrap();
    gocad::read(&w[..], &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n{}", String::from_utf8_lossy(&w)))
        .objects
}

/// `-0.0` and `0.0` compare equal, so compare bit patterns of every coordinate too.
fn same_bits(a: &[Object], b: &[Object]) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        x.points()
            .iter()
            .zip(y.points())
            .all(|(p, q)| p.to_array().map(f64::to_bits) == q.to_array().map(f64::to_bits))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn prop_random_objects_roundtrip_exactly(objs in prop::collection::vec(object(), 1..3)) {
        let back = roundtrip(&objs);
        // The writer completes every property's declarations with gOcad's defaults.
        let want: Vec<Object> = objs.iter().cloned().map(Object::with_gocad_defaults).collect();
        prop_assert_eq!(&back, &want);
        prop_assert!(same_bits(&objs, &back));
        // A second round trip changes nothing.
        prop_assert_eq!(&roundtrip(&back), &back);
        prop_assert!(gocad::diff(&want, &back, 0.0).is_empty());
        // Writing is deterministic.
        let (mut w1, mut w2) = (Vec::new(), Vec::new());
        gocad::write(&mut w1, &objs).unwrap();
        gocad::write(&mut w2, &back).unwrap();
        prop_assert_eq!(w1, w2);
    }

    #[test]
    fn prop_corruption_never_panics(obj in object(), cut in any::<prop::sample::Index>(),
                                    tok in any::<prop::sample::Index>(), op in 0u8..4,
                                    newv in any::<u32>()) {
        let mut w = Vec::new();
        gocad::write(&mut w, &[obj]).unwrap();
        let corrupted: Vec<u8> = match op {
            0 => w[..cut.index(w.len() + 1)].to_vec(),
            _ => {
                let text = String::from_utf8(w).unwrap();
                let mut toks: Vec<&str> = text.split(' ').collect();
                let i = tok.index(toks.len());
                let replacement = newv.to_string();
                match op {
                    1 => { toks.remove(i); }
                    2 => toks[i] = &replacement,
                    _ => toks[i] = "\u{0}x\"{",
                }
                toks.join(" ").into_bytes()
            }
        };
        // Any outcome but a panic is fine; a successful read must be writable again,
        // and the rewrite reads back to what was read (with gOcad's defaults filled in).
        if let Ok(out) = gocad::read(&corrupted[..], &ReadOptions::default()) {
            let text = String::from_utf8_lossy(&corrupted).into_owned();
            let mut again = Vec::new();
            let w = gocad::write(&mut again, &out.objects);
            prop_assert!(w.is_ok(), "read but not writable: {:?}\n{}", w.err(), text);
            let back = gocad::read(&again[..], &ReadOptions::default());
            prop_assert!(back.is_ok(), "rewrite unreadable: {:?}\n{}", back.as_ref().err(), text);
            let want: Vec<Object> =
                out.objects.into_iter().map(Object::with_gocad_defaults).collect();
            prop_assert_eq!(back.unwrap().objects, want, "input:\n{}", text);
        }
    }
}

/// Deterministic xorshift, so the long corruption loop is reproducible by seed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn corrupt(src: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = v.len();
        match rng.below(7) {
            0 => v.truncate(rng.below(len + 1)),
            1 if len > 0 => {
                let i = rng.below(len);
                v[i] = rng.next() as u8;
            }
            2 => {
                // Delete one whitespace-separated token.
                let s = String::from_utf8_lossy(&v).into_owned();
                let mut t: Vec<&str> = s.split(' ').collect();
                let i = rng.below(t.len());
                t.remove(i.min(t.len().saturating_sub(1)));
                v = t.join(" ").into_bytes();
            }
            3 => {
                // Change a number to another (often an id to an unknown one).
                let s = String::from_utf8_lossy(&v).into_owned();
                let mut t: Vec<String> = s.split(' ').map(String::from).collect();
                let i = rng.below(t.len());
                if let Some(x) = t.get_mut(i) {
                    *x = (rng.next() % 20).to_string();
                }
                v = t.join(" ").into_bytes();
            }
            4 => {
                // Delete or duplicate a line.
                let s = String::from_utf8_lossy(&v).into_owned();
                let mut l: Vec<&str> = s.split('\n').collect();
                let i = rng.below(l.len());
                if rng.below(2) == 0 {
                    l.remove(i.min(l.len().saturating_sub(1)));
                } else if let Some(&x) = l.get(i) {
                    l.insert(i, x);
                }
                v = l.join("\n").into_bytes();
            }
            5 if len > 0 => {
                let i = rng.below(len);
                v.insert(i, b"\r\n\"{}#:"[rng.below(7)]);
            }
            _ => {}
        }
    }
    v
}

/// The long corruption loop (run with `cargo test --release --test gocad_proptest --
/// --ignored`): 200,000 corruptions of the writer's output and of the real files.
#[test]
#[ignore]
fn corruption_long_loop_never_panics() {
    let mut sources: Vec<Vec<u8>> = Vec::new();
    let mut dirs = vec![common::root().join("testdata/gocad")];
    if let Some(rd) = common::realdata() {
        dirs.push(rd.join("gocad/opengeode_geosciencesio"));
        dirs.push(rd.join("gocad/ga_earthsci"));
    }
    for d in dirs {
        if let Ok(rd) = std::fs::read_dir(&d) {
            for e in rd.flatten() {
                sources.push(std::fs::read(e.path()).unwrap());
            }
        }
    }
    assert!(!sources.is_empty());
    let n: usize = std::env::var("GOCAD_CORRUPTIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut ok, mut err) = (0usize, 0usize);
    for k in 0..n {
        let src = &sources[k % sources.len()];
        let bad = corrupt(src, &mut rng);
        match gocad::read(&bad[..], &ReadOptions::default()) {
            Ok(out) => {
                ok += 1;
                // Not every corrupted read is writable here (a `VRTX` without values
                // in an object with properties and no no-data value reads as NaN,
                // which the writer refuses); what is written must read back.
                let mut w = Vec::new();
                if gocad::write(&mut w, &out.objects).is_ok() {
                    let back = gocad::read(&w[..], &ReadOptions::default())
                        .unwrap_or_else(|e| panic!("case {k}: rewrite unreadable: {e}"));
                    let want: Vec<Object> = out
                        .objects
                        .into_iter()
                        .map(Object::with_gocad_defaults)
                        .collect();
                    assert_eq!(back.objects, want, "case {k}: rewrite changed the objects");
                }
            }
            Err(_) => err += 1,
        }
    }
    eprintln!("{n} corruptions: {ok} read, {err} errors, no panic");
}
