//! The property declaration lines (`PROPERTIES`, `PROP_LEGAL_RANGES`, `NO_DATA_VALUES`,
//! `PROPERTY_CLASSES`, `PROPERTY_KINDS`, `PROPERTY_SUBCLASSES`, `ESIZES`, `UNITS`): kept
//! as read until the first body line, then turned into one [`Property`] per name.

use super::super::lex::{parse_f64, parse_u64, text_tokens};
use super::super::model::Property;
use super::super::{GocadError, ReadOptions, Warning};
use super::perr;

/// The keywords of the declaration set, in gOcad's order.
pub(super) use super::super::model::DECLARATION_KEYWORDS as KEYWORDS;

/// The declaration lines of one object: keyword, 1-based line, rest of the line.
#[derive(Debug, Default)]
pub(super) struct PropDecl {
    lines: Vec<(String, usize, String)>,
}

/// What the declarations give: the properties (no values yet) and the sum of their
/// element sizes (values per `PVRTX`).
#[derive(Debug, Default)]
pub(super) struct Declared {
    pub(super) properties: Vec<Property>,
    pub(super) values_per_vertex: usize,
}

impl PropDecl {
    /// Keep a declaration line; `false` (nothing kept) when `key` was given before.
    pub(super) fn push(&mut self, key: &str, line: usize, rest: &str) -> bool {
        if self.lines.iter().any(|(k, _, _)| k == key) {
            return false;
        }
        self.lines.push((key.to_string(), line, rest.to_string()));
        true
    }

    /// Build the properties. Lines that cannot be matched to the `PROPERTIES` names
    /// (wrong count of `UNITS`, classes, kinds, ranges or subclasses; any declaration
    /// without `PROPERTIES`) are appended verbatim to `extra_lines` with a warning;
    /// `ESIZES` or `NO_DATA_VALUES` of the wrong count or with bad entries are errors.
    pub(super) fn build(
        self,
        opts: &ReadOptions,
        warnings: &mut Vec<Warning>,
        extra_lines: &mut Vec<String>,
    ) -> Result<Declared, GocadError> {
        let verbatim = |k: &str, text: &str| {
            if text.is_empty() {
                k.to_string()
            } else {
                format!("{k} {text}")
            }
        };
        let Some((_, pline, ptext)) = self.lines.iter().find(|(k, _, _)| k == "PROPERTIES") else {
            for (k, l, text) in &self.lines {
                warnings.push(Warning {
                    line: *l,
                    message: format!("{k} without PROPERTIES; kept verbatim"),
                });
                extra_lines.push(verbatim(k, text));
            }
            return Ok(Declared::default());
        };
        let names = text_tokens(ptext);
        let n = names.len();
        let mut props: Vec<Property> = names.iter().map(|s| Property::new(s, 1, vec![])).collect();
        for (key, line, text) in &self.lines {
            let toks = text_tokens(text);
            let mismatch = |what: &str| {
                perr(
                    *line,
                    format!("{key} {text}").as_bytes(),
                    format!(
                        "{} {what} for {n} properties declared by PROPERTIES at line {pline}",
                        toks.len()
                    ),
                )
            };
            let mut lenient = |warnings: &mut Vec<Warning>| {
                warnings.push(Warning {
                    line: *line,
                    message: format!(
                        "{key} has {} entries for {n} properties; kept verbatim",
                        toks.len()
                    ),
                });
                extra_lines.push(verbatim(key, text));
            };
            let opt = |s: &str| (s != "**none**").then(|| s.to_string());
            match key.as_str() {
                "ESIZES" => {
                    if toks.len() != n {
                        return Err(mismatch("ESIZES"));
                    }
                    for (p, t) in props.iter_mut().zip(&toks) {
                        match parse_u64(t.as_bytes()) {
                            Some(e) if e >= 1 && e <= opts.limits.max_values_per_vertex as u64 => {
                                p.esize = e as usize
                            }
                            _ => {
                                return Err(perr(
                                    *line,
                                    text.as_bytes(),
                                    format!(
                                        "ESIZES entry {t:?} is not a size from 1 to {}",
                                        opts.limits.max_values_per_vertex
                                    ),
                                ))
                            }
                        }
                    }
                }
                "NO_DATA_VALUES" => {
                    if toks.len() != n {
                        return Err(mismatch("NO_DATA_VALUES"));
                    }
                    for (p, t) in props.iter_mut().zip(&toks) {
                        if t == "**none**" {
                            continue;
                        }
                        match parse_f64(t.as_bytes()) {
                            Some(v) => p.no_data = Some(v),
                            None => {
                                return Err(perr(
                                    *line,
                                    text.as_bytes(),
                                    format!("NO_DATA_VALUES entry {t:?} is not a number"),
                                ))
                            }
                        }
                    }
                }
                "UNITS" | "PROPERTY_CLASSES" | "PROPERTY_KINDS" => {
                    if toks.len() != n {
                        lenient(warnings);
                        continue;
                    }
                    for (p, t) in props.iter_mut().zip(&toks) {
                        let v = opt(t);
                        match key.as_str() {
                            "UNITS" => p.unit = v,
                            "PROPERTY_CLASSES" => p.class = v,
                            _ => p.kind = v,
                        }
                    }
                }
                "PROP_LEGAL_RANGES" => {
                    if toks.len() != 2 * n {
                        lenient(warnings);
                        continue;
                    }
                    for (p, t) in props.iter_mut().zip(toks.chunks(2)) {
                        if t[0] != "**none**" || t[1] != "**none**" {
                            p.legal_range = Some([t[0].clone(), t[1].clone()]);
                        }
                    }
                }
                "PROPERTY_SUBCLASSES" => match split_subclasses(&toks, n) {
                    Some(groups) => {
                        for (p, g) in props.iter_mut().zip(groups) {
                            p.subclass = g;
                        }
                    }
                    None => lenient(warnings),
                },
                _ => {}
            }
        }
        let nvals: usize = props.iter().map(|p| p.esize).sum();
        if nvals > opts.limits.max_values_per_vertex {
            return Err(GocadError::LimitExceeded {
                path: None,
                line: *pline,
                what: "values per vertex (sum of ESIZES)",
                limit: opts.limits.max_values_per_vertex,
            });
        }
        Ok(Declared {
            properties: props,
            values_per_vertex: nvals,
        })
    }
}

/// Split `PROPERTY_SUBCLASSES` tokens into one group per property: each group is a
/// subclass word (`QUANTITY` + type, `LINEARFUNCTION` + type + 2 numbers, `**none**`)
/// or, for other words, an equal share of the tokens.
fn split_subclasses(toks: &[String], n: usize) -> Option<Vec<Option<Vec<String>>>> {
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    let mut known = true;
    while i < toks.len() && out.len() < n {
        let arity = match toks[i].to_ascii_uppercase().as_str() {
            "**NONE**" => 0,
            "QUANTITY" => 1,
            "LINEARFUNCTION" => 3,
            _ => {
                known = false;
                break;
            }
        };
        if i + arity >= toks.len() {
            known = false;
            break;
        }
        if toks[i] == "**none**" {
            out.push(None);
        } else {
            out.push(Some(toks[i..=i + arity].to_vec()));
        }
        i += arity + 1;
    }
    if known && out.len() == n && i == toks.len() {
        return Some(out);
    }
    if n > 0 && !toks.is_empty() && toks.len() % n == 0 {
        let k = toks.len() / n;
        return Some(
            toks.chunks(k)
                .map(|c| (c != ["**none**"]).then(|| c.to_vec()))
                .collect(),
        );
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decl(lines: &[&str]) -> PropDecl {
        let mut d = PropDecl::default();
        for (i, l) in lines.iter().enumerate() {
            let (k, rest) = l.split_once(' ').unwrap_or((l, ""));
            assert!(d.push(k, i + 1, rest), "{k} refused");
        }
        d
    }

    fn build(lines: &[&str]) -> (Result<Declared, GocadError>, Vec<Warning>, Vec<String>) {
        let (mut w, mut extra) = (Vec::new(), Vec::new());
        let r = decl(lines).build(&ReadOptions::default(), &mut w, &mut extra);
        (r, w, extra)
    }

    #[test]
    fn split_subclasses_known_and_equal_share() {
        let t = |s: &str| s.split(' ').map(String::from).collect::<Vec<_>>();
        let g = split_subclasses(&t("QUANTITY Float LINEARFUNCTION Float 1 0"), 2).unwrap();
        assert_eq!(g[0].as_deref(), Some(&t("QUANTITY Float")[..]));
        assert_eq!(g[1].as_deref(), Some(&t("LINEARFUNCTION Float 1 0")[..]));
        // Unknown arity: an equal share per property.
        let g = split_subclasses(&t("FOO a FOO b"), 2).unwrap();
        assert_eq!(g[1].as_deref(), Some(&t("FOO b")[..]));
        assert!(split_subclasses(&t("A B C"), 2).is_none());
        // Found by cargo fuzz: an empty PROPERTY_SUBCLASSES line divided by zero.
        assert!(split_subclasses(&[], 1).is_none());
    }

    #[test]
    fn full_declaration_set_fills_every_field() {
        // The declaration set of OpenGeode's ts-2props.ts, with a quoted name.
        let (r, w, extra) = build(&[
            "PROPERTIES \" default property\" def-prop",
            "PROP_LEGAL_RANGES **none** **none** 0 10",
            "NO_DATA_VALUES -99999 **none**",
            "PROPERTY_CLASSES \" default property\" def-prop",
            "PROPERTY_KINDS \" Real Number\" **none**",
            "PROPERTY_SUBCLASSES QUANTITY Float LINEARFUNCTION Float 1 0",
            "ESIZES 1 3",
            "UNITS unitless m",
        ]);
        let d = r.unwrap();
        assert!(w.is_empty() && extra.is_empty(), "{w:?} {extra:?}");
        let p = &d.properties;
        assert_eq!(d.values_per_vertex, 4);
        assert_eq!(p[0].name, " default property");
        assert_eq!(p[0].legal_range, None);
        assert_eq!(p[1].legal_range, Some(["0".to_string(), "10".to_string()]));
        assert_eq!((p[0].no_data, p[1].no_data), (Some(-99999.0), None));
        assert_eq!(p[0].kind.as_deref(), Some(" Real Number"));
        assert_eq!(p[1].kind, None);
        assert_eq!(p[1].esize, 3);
        assert_eq!(p[1].unit.as_deref(), Some("m"));
        assert_eq!(
            p[1].subclass.as_deref().map(|s| s.join(" ")),
            Some("LINEARFUNCTION Float 1 0".to_string())
        );
    }

    #[test]
    fn miscounted_lines_are_kept_verbatim_or_refused() {
        // UNITS with one entry for two properties: kept as read, with a warning.
        let (r, w, extra) = build(&["PROPERTIES a b", "UNITS m"]);
        let d = r.unwrap();
        assert_eq!(d.properties.len(), 2);
        assert_eq!(d.properties[0].unit, None);
        assert_eq!(extra, vec!["UNITS m".to_string()]);
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].line, 2);
        // ESIZES with the wrong count: an error naming the line and both counts.
        let (r, _, _) = build(&["PROPERTIES a b", "ESIZES 1"]);
        let e = r.unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("1 ESIZES for 2"), "{e}");
        // ESIZES 0 is no size.
        let (r, _, _) = build(&["PROPERTIES a", "ESIZES 0"]);
        assert!(r.unwrap_err().to_string().contains("ESIZES entry"));
        // A declaration without PROPERTIES: verbatim, no properties.
        let (r, w, extra) = build(&["UNITS m"]);
        assert!(r.unwrap().properties.is_empty());
        assert_eq!((w.len(), extra), (1, vec!["UNITS m".to_string()]));
    }

    #[test]
    fn values_per_vertex_limit_and_duplicates() {
        let (mut w, mut extra) = (Vec::new(), Vec::new());
        let opts = ReadOptions::default()
            .with_limits(crate::gocad::Limits::default().with_max_values_per_vertex(4));
        let e = decl(&["PROPERTIES a b", "ESIZES 3 2"])
            .build(&opts, &mut w, &mut extra)
            .unwrap_err();
        assert!(
            matches!(
                e,
                GocadError::LimitExceeded {
                    line: 1,
                    limit: 4,
                    ..
                }
            ),
            "{e}"
        );
        let mut d = PropDecl::default();
        assert!(d.push("UNITS", 1, "m"));
        assert!(!d.push("UNITS", 2, "ft"), "a second UNITS line accepted");
    }
}
