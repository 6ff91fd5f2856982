//! Each quirk real GOCAD files have, in a small file the test writes itself.

use georibbon::gocad::{self, GocadError, Limits, Object, ReadOptions, ZPositive};
use glam::DVec3;

fn rd(s: &str) -> Result<gocad::ReadOutput, GocadError> {
    gocad::read(s.as_bytes(), &ReadOptions::default())
}

fn tsurf(o: &Object) -> &gocad::TSurf {
    match o {
        Object::TSurf(t) => t,
        other => panic!("expected a TSurf, got {}", other.kind()),
    }
}

const TRI: &str = "GOCAD TSurf 1\nHEADER {\nname:tri\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n";

/// Parse error expected: its line number and that the text names the offending line.
fn expect_parse_error(src: &str, line: usize, text_part: &str) {
    match rd(src) {
        Err(GocadError::Parse {
            line: l,
            text,
            message,
            ..
        }) => {
            assert_eq!(l, line, "wrong line for {message:?} / {text:?} in:\n{src}");
            assert!(
                text.contains(text_part),
                "text {text:?} lacks {text_part:?} ({message})"
            );
        }
        other => panic!("expected a parse error at line {line}, got {other:?} for:\n{src}"),
    }
}

#[test]
fn quirk_several_objects_and_comments_everywhere() {
    let src = format!(
        "# exported by hand\n\n{TRI}# between objects\nGOCAD VSet 1\nHEADER {{\nname:pts\n}}\n# inside\nVRTX 1 5 6 7\n   # indented comment\nVRTX 2 8 9 10\nEND\n"
    );
    let out = rd(&src).unwrap();
    assert_eq!(out.objects.len(), 2);
    assert_eq!(out.objects[0].name(), "tri");
    assert_eq!(out.objects[1].name(), "pts");
    assert_eq!(out.objects[1].points()[1], DVec3::new(8.0, 9.0, 10.0));
}

#[test]
fn quirk_line_endings_crlf_mixed_cr_and_no_final_newline() {
    let lf = rd(TRI).unwrap().objects;
    let crlf = TRI.replace('\n', "\r\n");
    let mixed: String = TRI
        .split('\n')
        .enumerate()
        .map(|(i, l)| {
            if i % 2 == 0 {
                format!("{l}\r\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let cr = TRI.replace('\n', "\r");
    let no_final = TRI.trim_end().to_string();
    for (what, s) in [
        ("crlf", crlf),
        ("mixed", mixed),
        ("cr", cr),
        ("no final newline", no_final),
    ] {
        let o = rd(&s).unwrap_or_else(|e| panic!("{what}: {e}")).objects;
        assert_eq!(o, lf, "{what}");
    }
    // Line numbers count CRLF as one line ending.
    let bad = TRI
        .replace("TRGL 1 2 3", "TRGL 1 2 9")
        .replace('\n', "\r\n");
    expect_parse_error(&bad, 9, "TRGL 1 2 9");
}

#[test]
fn quirk_type_word_case_spaces_tabs_right_aligned_ids_exponents() {
    let src = "GOCAD tsurf 1\nHEADER {\nname:  spaced  \n}\nTFACE\nVRTX      1\t1.5E+03   -2.5e-1 \t 7\nVRTX    2 1e2 0 0\nVRTX   10 0 1 0\n  TRGL\t 1   2  10  \nEND\n";
    let o = rd(src).unwrap().objects;
    let t = tsurf(&o[0]);
    assert_eq!(t.header.name, "spaced");
    assert_eq!(t.points[0], DVec3::new(1500.0, -0.25, 7.0));
    assert_eq!(t.points[1].x, 100.0);
    assert_eq!(t.parts[0].triangles, vec![[0, 1, 2]]);
    let pl =
        rd("GOCAD Pline 1\nHEADER {\nname:l\n}\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nSEG 1 2\nEND\n")
            .unwrap();
    assert_eq!(pl.objects[0].kind(), "PLine");
    assert_eq!(pl.objects[0].segment_count(), 1);
}

#[test]
fn quirk_trailing_cnxyz_and_pvrtx_properties() {
    let src = "GOCAD TSurf 1\nHEADER {\nname:p\n}\nPROPERTIES a \"b c\"\nESIZES 1 2\nNO_DATA_VALUES -99999 -1\nTFACE\nPVRTX 1 0 0 0 1 2 3 CNXYZ\nPVRTX 2 1 0 0 4 5 6 CNXYZ\nPVRTX 3 0 1 0 7 8 9\nTRGL 1 2 3\nEND\n";
    let o = rd(src).unwrap().objects;
    let t = tsurf(&o[0]);
    assert_eq!(t.properties[0].values, vec![1.0, 4.0, 7.0]);
    assert_eq!(t.properties[1].name, "b c");
    assert_eq!(t.properties[1].values, vec![2.0, 3.0, 5.0, 6.0, 8.0, 9.0]);
    assert_eq!(t.properties[1].no_data, Some(-1.0));
}

#[test]
fn quirk_ids_from_zero_and_with_gaps() {
    for ids in [[0u64, 1, 2], [1, 5, 1000], [7, 3, 123456789012]] {
        let src = format!(
            "GOCAD TSurf 1\nHEADER {{\nname:g\n}}\nTFACE\nVRTX {} 0 0 0\nVRTX {} 1 0 0\nVRTX {} 0 1 0\nTRGL {} {} {}\nEND\n",
            ids[0], ids[1], ids[2], ids[2], ids[0], ids[1]
        );
        let o = rd(&src)
            .unwrap_or_else(|e| panic!("ids {ids:?}: {e}"))
            .objects;
        assert_eq!(
            tsurf(&o[0]).parts[0].triangles,
            vec![[2, 0, 1]],
            "ids {ids:?}"
        );
    }
}

#[test]
fn quirk_atoms_across_tface_parts() {
    let src = "GOCAD TSurf 1\nHEADER {\nname:a\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nTFACE\nVRTX 4 1 1 0\nATOM 5 2\nPATOM 6 3\nTRGL 5 4 6\nEND\n";
    let o = rd(src).unwrap().objects;
    let t = tsurf(&o[0]);
    assert_eq!(t.points.len(), 4, "atoms are aliases, not new points");
    assert_eq!(t.parts.len(), 2);
    assert_eq!(t.parts[1].vertices, 3..4);
    assert_eq!(t.parts[1].triangles, vec![[1, 3, 2]]);
    // Written back with ATOM lines and read again: same object.
    let mut w = Vec::new();
    gocad::write(&mut w, &o).unwrap();
    let text = String::from_utf8(w.clone()).unwrap();
    assert!(text.contains("ATOM 5 2\nATOM 6 3\n"), "{text}");
    assert_eq!(
        gocad::read(&w[..], &ReadOptions::default())
            .unwrap()
            .objects,
        o
    );
    // In a PLine, SEG can use an atom too.
    let pl = "GOCAD PLine 1\nHEADER {\nname:l\n}\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nSEG 1 2\nILINE\nATOM 3 2\nVRTX 4 2 0 0\nSEG 3 4\nEND\n";
    let o = rd(pl).unwrap().objects;
    let Object::PLine(l) = &o[0] else { panic!() };
    assert_eq!(l.parts[1].segments, vec![[1, 2]]);
}

#[test]
fn quirk_zpositive_depth_converted_and_restored() {
    let src = "GOCAD VSet 1\nHEADER {\nname:d\n}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \"m\" \"m\" \"m\"\nZPOSITIVE Depth\nEND_ORIGINAL_COORDINATE_SYSTEM\nVRTX 1 1 2 1500.25\nEND\n";
    let o = rd(src).unwrap().objects;
    assert_eq!(o[0].crs().unwrap().zpositive, ZPositive::Depth);
    assert_eq!(
        o[0].points()[0].z,
        -1500.25,
        "depth 1500.25 is elevation -1500.25"
    );
    let mut w = Vec::new();
    gocad::write(&mut w, &o).unwrap();
    let text = String::from_utf8(w).unwrap();
    assert!(text.contains("ZPOSITIVE Depth\n"), "{text}");
    assert!(
        text.contains("VRTX 1 1 2 1500.25\n"),
        "z restored to depth: {text}"
    );
}

#[test]
fn quirk_regions_and_unknown_keywords_warn_not_abort() {
    let src = "GOCAD TSurf 1\nHEADER {\nname:r\n}\nSOME_NEW_KEYWORD 1 2 3\nVENDOR_BLOCK {\nx: 1\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nREGION\nSEG 1 2\nEND_REGION\nATOM_REGION_INDICATORS\n1 2 3\nEND_ATOM_REGION_INDICATORS\nFANCY_THING 3\nEND\n";
    let out = rd(src).unwrap();
    let t = tsurf(&out.objects[0]);
    assert_eq!(t.parts[0].triangles.len(), 1);
    // Header-area unknowns are kept verbatim (and written back) ...
    assert_eq!(
        t.meta.extra_lines,
        vec!["SOME_NEW_KEYWORD 1 2 3", "VENDOR_BLOCK {", "x: 1", "}"]
    );
    // ... body-level ones skipped with a warning each.
    let msgs: Vec<String> = out.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(out.warnings.len(), 3, "{msgs:?}");
    assert!(
        msgs[0].starts_with("line 14:") && msgs[0].contains("REGION"),
        "{msgs:?}"
    );
    assert!(msgs[1].contains("ATOM_REGION_INDICATORS"), "{msgs:?}");
    assert!(msgs[2].contains("FANCY_THING"), "{msgs:?}");
    // An unsupported object type is skipped with a warning, the next one read.
    let src2 = format!("GOCAD Voxet 1\nHEADER {{\nname:v\n}}\nAXIS_O 0 0 0\nEND\n{TRI}");
    let out = rd(&src2).unwrap();
    assert_eq!(out.objects.len(), 1);
    assert!(out.warnings[0].message.contains("Voxet"));
}

#[test]
fn error_trgl_unknown_id_names_line_and_text() {
    expect_parse_error(&TRI.replace("TRGL 1 2 3", "TRGL 1 2 4"), 9, "TRGL 1 2 4");
}

#[test]
fn error_vrtx_too_few_numbers() {
    expect_parse_error(&TRI.replace("VRTX 2 1 0 0", "VRTX 2 1 0"), 7, "VRTX 2 1 0");
    expect_parse_error(
        &TRI.replace("VRTX 2 1 0 0", "VRTX 2 1 x 0"),
        7,
        "VRTX 2 1 x 0",
    );
}

#[test]
fn error_missing_end() {
    let src = TRI.replace("END\n", "");
    match rd(&src) {
        Err(GocadError::Parse { message, line, .. }) => {
            assert!(
                message.contains("missing END") && message.contains("line 1"),
                "{message}"
            );
            assert_eq!(line, 9, "EOF after the TRGL line 9");
        }
        other => panic!("{other:?}"),
    }
    // A next GOCAD line before END is an error at that line.
    let two = format!("{}{TRI}", TRI.replace("END\n", ""));
    expect_parse_error(&two, 10, "GOCAD TSurf 1");
}

#[test]
fn error_property_count_mismatch() {
    let base =
        "GOCAD VSet 1\nHEADER {\nname:p\n}\nPROPERTIES a b\nESIZES 1 2\nPVRTX 1 0 0 0 1 2 3\nEND\n";
    assert!(rd(base).is_ok());
    expect_parse_error(
        &base.replace("PVRTX 1 0 0 0 1 2 3", "PVRTX 1 0 0 0 1 2"),
        7,
        "PVRTX 1 0 0 0 1 2",
    );
    expect_parse_error(
        &base.replace("PVRTX 1 0 0 0 1 2 3", "PVRTX 1 0 0 0 1 2 3 4"),
        7,
        "PVRTX",
    );
    expect_parse_error(&base.replace("ESIZES 1 2", "ESIZES 1"), 6, "ESIZES 1");
}

#[test]
fn limits_max_vertices_and_line_length() {
    let opts = ReadOptions::default().with_limits(Limits::default().with_max_vertices(2));
    match gocad::read(TRI.as_bytes(), &opts) {
        Err(GocadError::LimitExceeded { line, limit, .. }) => {
            assert_eq!((line, limit), (8, 2), "the third VRTX is line 8")
        }
        other => panic!("{other:?}"),
    }
    let long = TRI.replace("name:tri", &format!("name:{}", "x".repeat(5000)));
    let opts = ReadOptions::default().with_limits(Limits::default().with_max_line_length(1000));
    assert!(matches!(
        gocad::read(long.as_bytes(), &opts),
        Err(GocadError::LimitExceeded { line: 3, .. })
    ));
    assert!(rd(&long).is_ok(), "default limit accepts a 5 kB line");
}

#[test]
fn read_path_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.ts");
    std::fs::write(&p, TRI.replace("TRGL 1 2 3", "TRGL 1 2")).unwrap();
    let e = gocad::read_path(&p).unwrap_err().to_string();
    assert!(
        e.contains("bad.ts") && e.contains("line 9") && e.contains("TRGL 1 2"),
        "{e}"
    );
    let e = gocad::read_path(&dir.path().join("none.ts"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("none.ts"), "{e}");
}

#[test]
fn reader_streams_objects_one_by_one() {
    let src = format!("{TRI}{TRI}{TRI}");
    let mut r = gocad::Reader::new(src.as_bytes(), ReadOptions::default());
    let first = r.next().unwrap().unwrap();
    assert_eq!(first.name(), "tri");
    assert_eq!(r.line_number(), 10, "only the first object was read");
    assert_eq!(r.count(), 2);
    // After an error the iterator ends.
    let bad = format!("{}{TRI}", TRI.replace("TRGL 1 2 3", "TRGL 1 2 7"));
    let mut r = gocad::Reader::new(bad.as_bytes(), ReadOptions::default());
    assert!(r.next().unwrap().is_err());
    assert!(r.next().is_none());
}

#[test]
fn limits_max_elements() {
    let opts = ReadOptions::default().with_limits(Limits::default().with_max_elements(0));
    assert!(matches!(
        gocad::read(TRI.as_bytes(), &opts),
        Err(GocadError::LimitExceeded { line: 9, .. })
    ));
}

#[test]
fn error_duplicate_id_and_element_of_other_kind() {
    expect_parse_error(
        &TRI.replace("VRTX 2 1 0 0", "VRTX 1 1 0 0"),
        7,
        "VRTX 1 1 0 0",
    );
    expect_parse_error(&TRI.replace("TRGL 1 2 3", "SEG 1 2"), 9, "SEG 1 2");
    expect_parse_error("VRTX 1 0 0 0\n", 1, "VRTX 1 0 0 0");
    // An empty input (what writing no objects gives) reads as no objects, with a warning.
    let out = rd("# nothing\n").unwrap();
    assert!(out.objects.is_empty());
    assert_eq!(out.warnings[0].message, "no GOCAD object found");
}

#[test]
fn fuzz_regression_only_unsupported_objects_roundtrip() {
    // Found by cargo fuzz: a file whose only object has an unknown type read as no
    // objects, whose (empty) rewrite then failed to read.
    let out = rd("GOCAD TSur*solf 1\r\nHEADER {\r\nname: x\r\n}\r\nEND\r\n").unwrap();
    assert!(out.objects.is_empty());
    let mut w = Vec::new();
    gocad::write(&mut w, &out.objects).unwrap();
    assert!(rd(std::str::from_utf8(&w).unwrap())
        .unwrap()
        .objects
        .is_empty());
}

#[test]
fn fuzz_regression_empty_property_subclasses() {
    // Found by cargo fuzz: `PROPERTY_SUBCLASSES` without tokens panicked.
    let src = "GOCAD VSet 1\nHEADER {\nname:p\n}\nPROPERTIES a\nPROPERTY_SUBCLASSES\nPVRTX 1 0 0 0 5\nEND\n";
    let out = rd(src).unwrap();
    assert_eq!(out.objects[0].properties()[0].values, vec![5.0]);
    assert!(
        out.warnings
            .iter()
            .any(|w| w.message.contains("PROPERTY_SUBCLASSES")),
        "{:?}",
        out.warnings
    );
}

#[test]
fn header_values_keep_braces_and_colons() {
    let src = "GOCAD VSet 1\nHEADER {\nname:v\n*a*b:{1 2}\nurl:http://x\n}\nVRTX 1 0 0 0\nEND\n";
    let o = rd(src).unwrap().objects;
    assert_eq!(o[0].header().get("*a*b"), Some("{1 2}"));
    assert_eq!(o[0].header().get("url"), Some("http://x"));
    let mut w = Vec::new();
    gocad::write(&mut w, &o).unwrap();
    assert_eq!(
        gocad::read(&w[..], &ReadOptions::default())
            .unwrap()
            .objects,
        o
    );
}

#[test]
fn fuzz_regression_inline_header_comment() {
    // Found by cargo fuzz: `HEADER {#name:x` made a key "#name" that was written as a
    // comment line and lost.
    let src = "GOCAD VSet 1\nHEADER {#name:x\nname:v\n}\nVRTX 1 0 0 0\nEND\n";
    let o = rd(src).unwrap().objects;
    assert_eq!(o[0].name(), "v");
    assert!(o[0].header().entries.is_empty(), "{:?}", o[0].header());
}

#[test]
fn reader_tiny_buffers_agree_with_whole_input() {
    // Lines split across buffer refills take the copying path, whole ones the in-place
    // path: both must give the same objects, with LF and CRLF endings.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/gocad");
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let lf = std::fs::read(&p).unwrap();
        let crlf = String::from_utf8(lf.clone())
            .unwrap()
            .replace('\n', "\r\n")
            .into_bytes();
        for bytes in [lf, crlf] {
            let whole = gocad::read(&bytes[..], &ReadOptions::default()).unwrap();
            for cap in [1usize, 2, 7, 64] {
                let r = std::io::BufReader::with_capacity(cap, &bytes[..]);
                let part = gocad::read(r, &ReadOptions::default()).unwrap();
                assert_eq!(
                    part.objects,
                    whole.objects,
                    "{} with buffer {cap}",
                    p.display()
                );
            }
        }
    }
}

#[test]
fn fuzz_regression_property_lines_without_properties_kept() {
    // Found by cargo fuzz: property keywords without PROPERTIES were dropped on the
    // second read, so write + read changed the object.
    let src = "GOCAD VSet 1\nHEADER {\nname:v\n}\nPROPERTIES\nPROPERTY_CLASSES c\nUNITS m\nVRTX 1 0 0 0\nEND\n";
    let out = rd(src).unwrap();
    assert_eq!(
        out.objects[0].meta().extra_lines,
        vec!["PROPERTY_CLASSES c", "UNITS m"]
    );
    let mut w = Vec::new();
    gocad::write(&mut w, &out.objects).unwrap();
    assert_eq!(
        gocad::read(&w[..], &ReadOptions::default())
            .unwrap()
            .objects,
        out.objects
    );
}

/// A gOcad fault export: `REGION` lines and an atom-region-indicator block between the
/// vertices and the triangles, ids with gaps, an `ATOM`, `BSTONE`/`BORDER`.
pub const FAULT_WITH_REGIONS: &str = "GOCAD TSurf 1\nHEADER {\nname:fault_1\n}\nGEOLOGICAL_TYPE fault\nPROPERTIES F\nESIZES 1\nTFACE\nPVRTX 10 0 0 -100 1\nPVRTX 20 100 0 -100 2\nPVRTX 30 0 100 -150 3\nPVRTX 40 100 100 -150 4\nATOM 41 20\nREGION Region_1 0\nREGION Region_2 1\nBEGIN_ATOM_REGION_INDICATORS\nARI 10 0\nARI 20 0\nARI 30 1\nARI 41 1\nEND_ATOM_REGION_INDICATORS\nTRGL 10 20 30\nTRGL 41 40 30\nBSTONE 10\nBORDER 50 10 20\nBORDER 51 20 40\nEND\n";

#[test]
fn quirk_region_lines_and_atom_region_indicators_kept_and_written_back() {
    let src = FAULT_WITH_REGIONS;
    let out = rd(src).unwrap_or_else(|e| panic!("{e}\n{src}"));
    let t = tsurf(&out.objects[0]);
    assert_eq!(t.points.len(), 4, "{src}");
    assert_eq!(t.parts[0].triangles, vec![[0, 1, 2], [1, 3, 2]], "{src}");
    let r = t.regions.as_ref().expect("regions kept");
    assert_eq!(r.part, 0);
    let names: Vec<(&str, &str)> = r
        .regions
        .iter()
        .map(|g| (g.name.as_str(), g.rest.as_str()))
        .collect();
    assert_eq!(names, vec![("Region_1", "0"), ("Region_2", "1")]);
    // Ids mapped to vertex indices, the ATOM 41 to its vertex (20 -> index 1).
    let ari: Vec<(usize, &str)> = r
        .indicators
        .as_ref()
        .expect("indicator block kept")
        .iter()
        .map(|a| (a.vertex, a.rest.as_str()))
        .collect();
    assert_eq!(ari, vec![(0, "0"), (1, "0"), (2, "1"), (1, "1")]);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);

    let mut w = Vec::new();
    gocad::write(&mut w, &out.objects).unwrap();
    let text = String::from_utf8(w.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    for l in [
        "REGION Region_1 0",
        "REGION Region_2 1",
        "BEGIN_ATOM_REGION_INDICATORS",
        "ARI 1 0",
        "ARI 2 0",
        "ARI 3 1",
        "ARI 2 1",
        "END_ATOM_REGION_INDICATORS",
    ] {
        assert!(lines.contains(&l), "output lacks {l:?}:\n{text}");
    }
    // Same place: after the last vertex, before the first triangle.
    let pos = |p: &str| lines.iter().position(|l| l.starts_with(p)).unwrap();
    assert!(
        lines.iter().rposition(|l| l.starts_with("PVRTX")).unwrap() < pos("REGION")
            && pos("END_ATOM_REGION_INDICATORS") < pos("TRGL"),
        "regions not between vertices and triangles:\n{text}"
    );
    let back = gocad::read(&w[..], &ReadOptions::default()).unwrap();
    let want: Vec<Object> = out
        .objects
        .iter()
        .cloned()
        .map(Object::with_gocad_defaults)
        .collect();
    assert_eq!(back.objects, want, "round trip changed it:\n{text}");
}

#[test]
fn region_indicator_errors_name_the_line() {
    // An ARI naming an unknown id, and a block without its END_.
    let bad_id = FAULT_WITH_REGIONS.replace("ARI 30 1", "ARI 99 1");
    expect_parse_error(&bad_id, 19, "ARI 99 1");
    let open = FAULT_WITH_REGIONS.replace("END_ATOM_REGION_INDICATORS\n", "");
    expect_parse_error(&open, 21, "TRGL 10 20 30");
    // In a PLine the block is skipped with a warning, not refused.
    let pl = "GOCAD PLine 1\nHEADER {\nname:p\n}\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nBEGIN_ATOM_REGION_INDICATORS\nARI 1 0\nEND_ATOM_REGION_INDICATORS\nSEG 1 2\nEND\n";
    let out = rd(pl).unwrap_or_else(|e| panic!("{e}\n{pl}"));
    assert_eq!(out.objects[0].segment_count(), 1, "{pl}");
    assert_eq!(out.warnings.len(), 1, "{:?}", out.warnings);
}

#[test]
fn separators_and_axis_quotes_kept_as_read_code_objects_unchanged() {
    let src = "GOCAD TSurf 1\nHEADER {\nname: s\n*solid*color: 1 0 0 1\nmesh:on\n}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT m m m\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\nPROPERTY_CLASS_HEADER Z {\nkind: Z\nis_z:on\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n";
    let out = rd(src).unwrap();
    let mut w = Vec::new();
    gocad::write(&mut w, &out.objects).unwrap();
    let text = String::from_utf8(w.clone()).unwrap();
    for l in src.lines() {
        assert!(text.lines().any(|o| o == l), "{l:?} not kept in:\n{text}");
    }
    assert_eq!(
        gocad::read(&w[..], &ReadOptions::default())
            .unwrap()
            .objects,
        out.objects
    );
    // Built in code: today's spelling.
    let mut t =
        gocad::TSurf::from_triangles("c", vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
    t.header.set("mesh", "on");
    let mut c = gocad::PropertyClassHeader::new("Z");
    c.entries.push(("is_z".into(), "on".into()));
    t.meta.class_headers.push(c);
    let t = t.with_crs(gocad::CoordinateSystem::default());
    let mut w = Vec::new();
    gocad::write(&mut w, &[t.into()]).unwrap();
    let text = String::from_utf8(w).unwrap();
    for l in [
        "name:c",
        "mesh:on",
        "is_z: on",
        "AXIS_NAME X Y Z",
        "AXIS_UNIT m m m",
    ] {
        assert!(text.lines().any(|o| o == l), "{l:?} missing in:\n{text}");
    }
}

#[test]
fn recorded_spellings_round_trip_to_with_gocad_defaults() {
    let mut t =
        gocad::TSurf::from_triangles("s", vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
    t.header.set("mesh", "on");
    t.header.set("empty", "");
    for (k, sep) in [
        ("name", ":"),
        ("mesh", " :  "),
        ("empty", ": "),
        ("absent", ": "),
    ] {
        t.header.separators.push((k.into(), sep.into()));
    }
    let mut c = gocad::PropertyClassHeader::new("Z");
    c.entries.push(("is_z".into(), "on".into()));
    c.entries.push(("kind".into(), "Z".into()));
    c.separators.push(("is_z".into(), ":".into()));
    c.separators.push(("kind".into(), ": ".into()));
    t.meta.class_headers.push(c);
    t.regions = Some(gocad::Regions::default());
    let x = Object::TSurf(t);
    let mut w = Vec::new();
    gocad::write(&mut w, std::slice::from_ref(&x)).unwrap();
    let text = String::from_utf8(w.clone()).unwrap();
    assert!(
        text.contains("\nmesh :  on\n") && text.contains("\nis_z:on\n"),
        "{text}"
    );
    let back = gocad::read(&w[..], &ReadOptions::default())
        .unwrap()
        .objects;
    assert_eq!(back, vec![x.with_gocad_defaults()], "{text}");
    // A separator that is not a colon with spaces is refused, not written.
    let mut bad = gocad::TSurf::new("b");
    bad.header.separators.push(("name".into(), "=".into()));
    assert!(gocad::write(&mut Vec::new(), &[bad.into()]).is_err());
}
