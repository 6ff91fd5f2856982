//! Control values for a property interpolated across a surface
//! (`georibbon dsi --property NAME --values POINTS`): points with one number each.

use std::path::Path;

use glam::DVec3;

use super::warning::{Warning, WarningKind};
use super::{PipelineError, SkeletonConfig};
use crate::gis::{CsvOptions, CsvTable, StationOptions};
use crate::gocad::{self, Object, DEFAULT_NO_DATA};
use crate::surface::{
    dsi_scalar, ScalarControl, ScalarDsiOptions, TriMesh, DEFAULT_CONTROL_WEIGHT,
};

/// Points with a value, read by [`read_values`].
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct ValuePoints {
    /// Each point and its value, in file order.
    pub points: Vec<(DVec3, f64)>,
    /// Records without a value (an empty cell, or the property's no-data value), left
    /// out.
    pub skipped: usize,
}

/// Read control values: a CSV file with x, y, z columns and the column `field`, or the
/// vertices of the VSets and PLines of a GOCAD file with their property `field`
/// (one value per vertex). Empty cells and no-data values are left out and counted;
/// a cell that is not a number is an error naming the file, line, column and value; a
/// missing column or property is an error listing those present.
pub fn read_values(path: &Path, field: &str) -> Result<ValuePoints, PipelineError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mut out = ValuePoints::default();
    if ext == "csv" || ext == "txt" {
        let t = CsvTable::read_path(path, &CsvOptions::default())?;
        let cols = [
            t.require_column(None, StationOptions::X_NAMES, "x")?,
            t.require_column(None, StationOptions::Y_NAMES, "y")?,
            t.require_column(None, StationOptions::Z_NAMES, "z")?,
        ];
        let vc = t
            .find_column(Some(field), &[], "value")?
            .unwrap_or_default();
        for r in 0..t.rows.len() {
            if t.cell(r, vc).is_empty() {
                out.skipped += 1;
                continue;
            }
            let p = DVec3::new(
                t.number(r, cols[0])?,
                t.number(r, cols[1])?,
                t.number(r, cols[2])?,
            );
            out.points.push((p, t.number(r, vc)?));
        }
    } else {
        let objects = gocad::read_path(path)?;
        let mut available = Vec::new();
        let mut found = false;
        for o in &objects {
            if !matches!(o, Object::VSet(_) | Object::PLine(_)) {
                continue;
            }
            available.extend(o.properties().iter().map(|p| p.name.clone()));
            let Some(p) = o.properties().iter().find(|p| p.name == field) else {
                continue;
            };
            if p.esize != 1 {
                return Err(PipelineError::Points {
                    path: path.to_path_buf(),
                    message: format!(
                        "{} {:?}: property {field:?} has {} values per vertex, not one",
                        o.kind(),
                        o.name(),
                        p.esize
                    ),
                });
            }
            found = true;
            let nd = p.no_data.unwrap_or(DEFAULT_NO_DATA);
            for (q, &v) in o.points().iter().zip(&p.values) {
                if v == nd || !v.is_finite() {
                    out.skipped += 1;
                } else {
                    out.points.push((*q, v));
                }
            }
        }
        if !found {
            available.sort();
            available.dedup();
            return Err(PipelineError::Points {
                path: path.to_path_buf(),
                message: format!(
                    "no VSet or PLine has a property {field:?}; the properties are: {}",
                    if available.is_empty() {
                        "none".to_string()
                    } else {
                        available.join(", ")
                    }
                ),
            });
        }
    }
    if out.points.is_empty() {
        return Err(PipelineError::Points {
            path: path.to_path_buf(),
            message: format!("no point has a value of {field:?}"),
        });
    }
    Ok(out)
}

/// `[skeleton] property`: DSI of the property over the skeleton's surface from the
/// control values in `path` ([`read_values`]), with a warning for values left out and
/// for controls far from the surface.
pub(crate) fn surface_property(
    surface: &TriMesh,
    sk: &SkeletonConfig,
    name: &str,
    path: &Path,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<f64>, PipelineError> {
    let field = sk.property_field.as_deref().unwrap_or(name);
    let read = read_values(path, field)?;
    if read.skipped > 0 {
        warnings.push(Warning::new(
            WarningKind::CarryMissing,
            format!(
                "{}: {} point(s) without a value of {field:?} left out of the surface's {name}",
                path.display(),
                read.skipped
            ),
        ));
    }
    let controls: Vec<ScalarControl> = read
        .points
        .iter()
        .map(|&(p, v)| {
            if sk.property_hard {
                ScalarControl::hard(p, v)
            } else {
                ScalarControl::soft(p, v)
            }
        })
        .collect();
    let opts = ScalarDsiOptions::default()
        .with_control_weight(sk.property_weight.unwrap_or(DEFAULT_CONTROL_WEIGHT));
    let (values, _) =
        dsi_scalar(surface, &controls, &opts).map_err(|source| PipelineError::Surface {
            what: format!(
                "the skeleton surface's property {name:?} from {}",
                path.display()
            ),
            source,
        })?;
    Ok(values)
}
