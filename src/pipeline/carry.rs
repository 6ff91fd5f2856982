//! Carrying the stations' other measurements and the traces' attributes onto the
//! ribbons (`[ribbon] carry`, `carry_lineation`, `carry_trace_fields`).
//!
//! A carried station field is interpolated along each trace over arc length from the
//! stations tied to it ([`crate::orient::interpolate_scalar`]) and written as a
//! per-vertex property of the ribbon, constant across its width; a lineation
//! (plunge and trend fields) on the sphere ([`crate::orient::interpolate_lineation`]) as
//! an `ESIZES 3` property. A trace's numeric fields become per-ribbon properties and its
//! text fields `*georibbon*NAME` keys of the ribbon's GOCAD header.

use super::output::{numeric_attribute_properties, numeric_value, ATTR_PREFIX};
use super::warning::{Warning, WarningKind};
use super::{
    Config, DrapedTrace, ModelRibbon, PipelineError, TiedStation, NO_VALUE_NUMBERS, NO_VALUE_TEXTS,
};
use crate::curve::polyline_arc_lengths;
use crate::gis::AttrValue;
use crate::gocad::DEFAULT_NO_DATA;
use crate::orient::{
    interpolate_lineation, interpolate_scalar, plunge_trend_deg, AlongOptions, LineationSample,
    ScalarOptions, ScalarSample,
};

/// The prefix of the GOCAD header keys that carry a trace's text fields
/// (`*georibbon*unit: Jeerinah Formation`).
pub const HEADER_PREFIX: &str = "*georibbon*";

/// The name of the `ESIZES 3` lineation property (a unit vector down the plunge, x
/// east, y north, z up); `lineation_plunge` and `lineation_trend` hold its angles.
pub const LINEATION_PROPERTY: &str = "lineation";

/// A property carried onto a ribbon: one value (or `esize` values) per column of the
/// ribbon, the same on every row; [`DEFAULT_NO_DATA`] where there is no value.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CarriedProperty {
    /// The GOCAD property name.
    pub name: String,
    /// Values per column (1, or 3 for a vector).
    pub esize: usize,
    /// `esize` values per column, column after column.
    pub per_column: Vec<f64>,
}

/// What was carried onto one ribbon.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct Carried {
    /// Station fields (and the lineation), per column.
    pub properties: Vec<CarriedProperty>,
    /// The trace's numeric fields, one value for the whole ribbon.
    pub constants: Vec<(String, f64)>,
    /// The trace's text fields, as GOCAD header keys and values.
    pub header: Vec<(String, String)>,
}

/// A station field's value as a number: `Ok(None)` for an empty cell or a no-value
/// placeholder ([`NO_VALUE_TEXTS`], [`NO_VALUE_NUMBERS`]), `Err(text)` for a value that
/// is not a number.
fn station_number(v: &AttrValue) -> Result<Option<f64>, String> {
    let text = v.to_string();
    let t = text.trim();
    if v.is_empty() || NO_VALUE_TEXTS.iter().any(|p| t.eq_ignore_ascii_case(p)) {
        return Ok(None);
    }
    let x = match v {
        AttrValue::Number(x) => *x,
        AttrValue::Bool(b) => f64::from(u8::from(*b)),
        AttrValue::Text(_) => t.parse::<f64>().map_err(|_| t.to_string())?,
        _ => return Err(t.to_string()),
    };
    if !x.is_finite() {
        return Err(t.to_string());
    }
    Ok((!NO_VALUE_NUMBERS.contains(&x)).then_some(x))
}

fn field_of<'a>(st: &'a TiedStation, field: &str) -> Option<&'a AttrValue> {
    st.station
        .attrs
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(field))
        .map(|(_, v)| v)
}

/// Every field name of the tied stations, in order of first appearance.
fn station_fields(tied: &[TiedStation]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for st in tied {
        for (n, _) in &st.station.attrs {
            if !out.iter().any(|o| o.eq_ignore_ascii_case(n)) {
                out.push(n.clone());
            }
        }
    }
    out
}

/// Each tied station's value of `field` (`None`: no value), erring on a value that is
/// not a number (naming the file, record, field and value) and on a field no station
/// has (listing the fields they have).
fn station_values(
    cfg: &Config,
    tied: &[TiedStation],
    field: &str,
    expected: &str,
) -> Result<Vec<Option<f64>>, PipelineError> {
    if !tied.is_empty() && !tied.iter().any(|s| field_of(s, field).is_some()) {
        return Err(PipelineError::NoStationField {
            path: cfg.inputs.stations.clone().unwrap_or_default(),
            field: field.to_string(),
            available: station_fields(tied),
        });
    }
    tied.iter()
        .map(|st| match field_of(st, field) {
            None => Ok(None),
            Some(v) => station_number(v).map_err(|value| PipelineError::StationField {
                station: st.station.id.clone(),
                source_ref: st.station.source.to_string(),
                field: field.to_string(),
                value,
                expected: expected.to_string(),
            }),
        })
        .collect()
}

/// The property name of a carried station field: [`ATTR_PREFIX`] + the field name as
/// the stations file spells it (whitespace and quotes made `_`), as on the stations VSet.
pub fn carried_name(field: &str) -> String {
    format!("{ATTR_PREFIX}{field}")
        .chars()
        .map(|c| {
            if c.is_whitespace() || c == '"' {
                '_'
            } else {
                c
            }
        })
        .collect()
}

/// Carry the configured fields onto every ribbon (`ribbons[i].carried`), with warnings
/// for stations without a value and ribbons left without any.
pub(crate) fn carry_fields(
    cfg: &Config,
    traces: &[DrapedTrace],
    tied: &[TiedStation],
    ribbons: &mut [ModelRibbon],
    along: &AlongOptions,
    warnings: &mut Vec<Warning>,
) -> Result<(), PipelineError> {
    let rc = &cfg.ribbon;
    let mut sopts = ScalarOptions::default().with_interpolation(rc.carry_interpolation);
    if let Some(r) = rc.carry_reach {
        sopts = sopts.with_reach(r);
    }
    let arcs: Vec<Vec<f64>> = ribbons
        .iter()
        .map(|r| polyline_arc_lengths(&traces[r.trace].points))
        .collect();
    let used: Vec<bool> = tied
        .iter()
        .map(|s| ribbons.iter().any(|r| r.trace == s.trace))
        .collect();
    let mut done: Vec<String> = Vec::new();
    for field in &rc.carry {
        // A field named twice is carried once.
        if done.iter().any(|d| d.eq_ignore_ascii_case(field)) {
            continue;
        }
        done.push(field.clone());
        let values = station_values(cfg, tied, field, "a number")?;
        // The property is named as the stations file spells the field (as on the VSet).
        let spelt = tied
            .iter()
            .find_map(|s| {
                s.station
                    .attrs
                    .iter()
                    .find(|(n, _)| n.eq_ignore_ascii_case(field))
                    .map(|(n, _)| n.clone())
            })
            .unwrap_or_else(|| field.clone());
        let name = carried_name(&spelt);
        let missing = values
            .iter()
            .zip(&used)
            .filter(|(v, &u)| u && v.is_none())
            .count();
        let mut empty_ribbons = Vec::new();
        for (r, at) in ribbons.iter_mut().zip(&arcs) {
            let samples: Vec<ScalarSample> = tied
                .iter()
                .zip(&values)
                .filter(|(s, _)| s.trace == r.trace)
                .filter_map(|(s, v)| v.map(|value| ScalarSample { s: s.s, value }))
                .collect();
            let per_column = if samples.is_empty() {
                empty_ribbons.push(traces[r.trace].trace.id.clone());
                vec![DEFAULT_NO_DATA; at.len()]
            } else {
                interpolate_scalar(at, &samples, &sopts)
                    .map_err(|source| PipelineError::Orient {
                        trace: traces[r.trace].trace.id.clone(),
                        source,
                    })?
                    .into_iter()
                    .map(|v| v.unwrap_or(DEFAULT_NO_DATA))
                    .collect()
            };
            r.carried.properties.push(CarriedProperty {
                name: name.clone(),
                esize: 1,
                per_column,
            });
        }
        let total = used.iter().filter(|&&u| u).count();
        if missing > 0 {
            warnings.push(Warning::new(
                WarningKind::CarryMissing,
                format!(
                    "carried field \"{field}\": {missing} of the {total} stations tied to a \
                     ribbon have no value (empty or a no-value placeholder); {}",
                    if missing < total {
                        "interpolated from the others"
                    } else {
                        "no station has one"
                    }
                ),
            ));
        }
        if !empty_ribbons.is_empty() {
            warnings.push(Warning::new(
                WarningKind::CarryMissing,
                format!(
                    "carried field \"{field}\": {} of the {} ribbons have no station with a \
                     value, their {name} is the no-data value {DEFAULT_NO_DATA}: {}",
                    empty_ribbons.len(),
                    ribbons.len(),
                    empty_ribbons.join(", ")
                ),
            ));
        }
    }
    if let Some([plunge_f, trend_f]) = rc.carry_lineation.as_deref() {
        carry_lineation(
            cfg, traces, tied, ribbons, &arcs, plunge_f, trend_f, along, &sopts, warnings,
        )?;
    }
    if rc.carry_trace_fields {
        for r in ribbons.iter_mut() {
            let t = &traces[r.trace].trace;
            let taken: Vec<&str> = r
                .carried
                .properties
                .iter()
                .map(|p| p.name.as_str())
                .chain(super::output::RIBBON_PROPERTIES)
                .collect();
            let numeric = numeric_attribute_properties(&[t.attrs.as_slice()], &taken);
            r.carried.constants = numeric.into_iter().map(|(n, v)| (n, v[0])).collect();
            for (n, v) in &t.attrs {
                // Numbers (and numbers written as text) are properties; the rest is text.
                if numeric_value(v).is_some() {
                    continue;
                }
                let text = v.to_string().replace(['\n', '\r'], " ").trim().to_string();
                if text.is_empty() {
                    continue;
                }
                let key: String = n
                    .trim()
                    .chars()
                    .map(|c| {
                        if c.is_whitespace() || c == ':' {
                            '_'
                        } else {
                            c
                        }
                    })
                    .collect();
                r.carried
                    .header
                    .push((format!("{HEADER_PREFIX}{key}"), text));
            }
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn carry_lineation(
    cfg: &Config,
    traces: &[DrapedTrace],
    tied: &[TiedStation],
    ribbons: &mut [ModelRibbon],
    arcs: &[Vec<f64>],
    plunge_f: &str,
    trend_f: &str,
    along: &AlongOptions,
    sopts: &ScalarOptions,
    warnings: &mut Vec<Warning>,
) -> Result<(), PipelineError> {
    let plunges = station_values(cfg, tied, plunge_f, "a plunge in [0, 90] degrees")?;
    let trends = station_values(cfg, tied, trend_f, "a trend in [0, 360] degrees")?;
    for ((st, p), t) in tied.iter().zip(&plunges).zip(&trends) {
        for (f, v, max, what) in [
            (plunge_f, p, 90.0, "a plunge in [0, 90] degrees"),
            (trend_f, t, 360.0, "a trend in [0, 360] degrees"),
        ] {
            if let Some(v) = v {
                if !(0.0..=max).contains(v) {
                    return Err(PipelineError::StationField {
                        station: st.station.id.clone(),
                        source_ref: st.station.source.to_string(),
                        field: f.to_string(),
                        value: v.to_string(),
                        expected: what.to_string(),
                    });
                }
            }
        }
    }
    let mut missing = 0;
    for (r, at) in ribbons.iter_mut().zip(arcs) {
        let mut samples = Vec::new();
        for ((st, p), t) in tied.iter().zip(&plunges).zip(&trends) {
            if st.trace != r.trace {
                continue;
            }
            match (p, t) {
                (Some(p), Some(t)) => samples.push(LineationSample {
                    s: st.s,
                    plunge_deg: *p,
                    trend_deg: *t,
                }),
                _ => missing += 1,
            }
        }
        let n = at.len();
        let (mut vec3, mut plunge, mut trend) = (
            vec![DEFAULT_NO_DATA; 3 * n],
            vec![DEFAULT_NO_DATA; n],
            vec![DEFAULT_NO_DATA; n],
        );
        if !samples.is_empty() {
            let id = &traces[r.trace].trace.id;
            let dirs = interpolate_lineation(at, &samples, along).map_err(|source| {
                PipelineError::Orient {
                    trace: id.clone(),
                    source,
                }
            })?;
            // The reach applies as to the scalar fields: distance to the nearest control.
            let ss: Vec<ScalarSample> = samples
                .iter()
                .map(|l| ScalarSample { s: l.s, value: 0.0 })
                .collect();
            let within =
                interpolate_scalar(at, &ss, sopts).map_err(|source| PipelineError::Orient {
                    trace: id.clone(),
                    source,
                })?;
            for (c, (d, w)) in dirs.iter().zip(&within).enumerate() {
                if w.is_none() {
                    continue;
                }
                vec3[3 * c..3 * c + 3].copy_from_slice(&d.to_array());
                let (p, t) = plunge_trend_deg(*d);
                plunge[c] = p;
                trend[c] = t;
            }
        }
        for (name, esize, per_column) in [
            (LINEATION_PROPERTY.to_string(), 3, vec3),
            (format!("{LINEATION_PROPERTY}_plunge"), 1, plunge),
            (format!("{LINEATION_PROPERTY}_trend"), 1, trend),
        ] {
            r.carried.properties.push(CarriedProperty {
                name,
                esize,
                per_column,
            });
        }
    }
    if missing > 0 {
        warnings.push(Warning::new(
            WarningKind::CarryMissing,
            format!(
                "carried lineation (\"{plunge_f}\", \"{trend_f}\"): {missing} tied station(s) \
                 lack a plunge or a trend; interpolated from the others"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn station_number_reads_numbers_and_placeholders() {
        assert_eq!(station_number(&AttrValue::Number(2.5)), Ok(Some(2.5)));
        assert_eq!(
            station_number(&AttrValue::Text(" 7 ".into())),
            Ok(Some(7.0))
        );
        assert_eq!(station_number(&AttrValue::Text("n/a".into())), Ok(None));
        assert_eq!(station_number(&AttrValue::Null), Ok(None));
        assert_eq!(station_number(&AttrValue::Number(-9999.0)), Ok(None));
        assert_eq!(
            station_number(&AttrValue::Text("thick".into())),
            Err("thick".to_string())
        );
    }
}
