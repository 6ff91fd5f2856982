//! Reading orientations written in the notations geologists use.
//!
//! | notation | example | meaning |
//! |---|---|---|
//! | [`Notation::DipDirectionDip`] (Clar) | `120/45` | dip direction 120, dip 45 |
//! | [`Notation::DipDipDirection`] | `45/120` | dip 45 towards 120 |
//! | [`Notation::StrikeDip`] (right-hand rule) | `030/45` | strike 030, dips 45 to the right (120) |
//! | [`Notation::StrikeDip`] with a dip quadrant | `N30E/45SE`, `030 45 SE` | the quadrant picks which side it dips to, whatever the strike's sense |
//!
//! Azimuths may be written as numbers (`30`, `030`, `30.5`, `30°`) or in quadrant form
//! (`N30E`, `S45W`, `N`, `E`, `N90W`). Separators between the two angles may be `/`,
//! spaces, commas or `;`. A trailing `OT` or `overturned` marks an overturned plane.

use super::{OrientError, Orientation};

/// Which angle comes first in a written orientation; named `dip-direction/dip`,
/// `dip/dip-direction` and `strike/dip` in the pipeline file and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Notation {
    /// `dip direction / dip` (Clar notation), e.g. `120/45` (the default).
    #[default]
    #[serde(rename = "dip-direction/dip")]
    #[cfg_attr(feature = "cli", value(name = "dip-direction/dip"))]
    DipDirectionDip,
    /// `dip / dip direction`, e.g. `45/120`.
    #[serde(rename = "dip/dip-direction")]
    #[cfg_attr(feature = "cli", value(name = "dip/dip-direction"))]
    DipDipDirection,
    /// `strike / dip` by the right-hand rule, or with a dip quadrant (`N30E/45SE`).
    #[serde(rename = "strike/dip")]
    #[cfg_attr(feature = "cli", value(name = "strike/dip"))]
    StrikeDip,
}

impl Notation {
    /// The notation's name as written in pipeline files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Notation::DipDirectionDip => "dip-direction/dip",
            Notation::DipDipDirection => "dip/dip-direction",
            Notation::StrikeDip => "strike/dip",
        }
    }
}

fn perr(text: &str, reason: impl Into<String>) -> OrientError {
    OrientError::Parse {
        text: text.to_string(),
        reason: reason.into(),
    }
}

fn parse_number(text: &str, whole: &str) -> Result<f64, OrientError> {
    let t = text.trim().trim_end_matches('°');
    let v: f64 = t
        .parse()
        .map_err(|_| perr(whole, format!("{t:?} is not a number")))?;
    if !v.is_finite() {
        return Err(perr(whole, format!("{t:?} is not finite")));
    }
    Ok(v)
}

/// Parse an azimuth: a number of degrees (`30`, `030`, `30.5°`) or quadrant notation
/// (`N30E`, `S45W`, `N`, `W`). Returns degrees clockwise from north in `[0, 360)`.
pub fn parse_azimuth_deg(text: &str) -> Result<f64, OrientError> {
    let t = text.trim().to_ascii_uppercase();
    if t.is_empty() {
        return Err(perr(text, "empty azimuth"));
    }
    let simple = match t.as_str() {
        "N" => Some(0.0),
        "NE" => Some(45.0),
        "E" => Some(90.0),
        "SE" => Some(135.0),
        "S" => Some(180.0),
        "SW" => Some(225.0),
        "W" => Some(270.0),
        "NW" => Some(315.0),
        _ => None,
    };
    if let Some(v) = simple {
        return Ok(v);
    }
    let first = t.chars().next().unwrap_or(' ');
    if first == 'N' || first == 'S' {
        let last = t.chars().last().unwrap_or(' ');
        if last != 'E' && last != 'W' {
            return Err(perr(text, "a quadrant azimuth ends in E or W, like N30E"));
        }
        let angle = parse_number(&t[1..t.len() - 1], text)?;
        if !(0.0..=90.0).contains(&angle) {
            return Err(perr(
                text,
                format!("quadrant angle {angle} is outside [0, 90]"),
            ));
        }
        let az = match (first, last) {
            ('N', 'E') => angle,
            ('S', 'E') => 180.0 - angle,
            ('S', 'W') => 180.0 + angle,
            _ => 360.0 - angle,
        };
        return Ok(az % 360.0);
    }
    let v = parse_number(&t, text)?;
    if !(0.0..=360.0).contains(&v) {
        return Err(perr(text, format!("azimuth {v} is outside [0, 360]")));
    }
    Ok(v % 360.0)
}

/// Split a dip token like `45SE` into the number and the quadrant letters.
fn split_dip_quadrant(tok: &str) -> (&str, Option<&str>) {
    let idx = tok
        .find(|c: char| c.is_ascii_alphabetic())
        .unwrap_or(tok.len());
    let (num, quad) = tok.split_at(idx);
    (num, if quad.is_empty() { None } else { Some(quad) })
}

/// Parse an orientation written in `notation` (see the module docs).
///
/// ```
/// use georibbon::orient::{parse_orientation, Notation};
/// let a = parse_orientation("N30E/45SE", Notation::StrikeDip)?;
/// let b = parse_orientation("120/45", Notation::DipDirectionDip)?;
/// assert!(a.angle_to_deg(&b) < 1e-9);
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn parse_orientation(text: &str, notation: Notation) -> Result<Orientation, OrientError> {
    let g = parse_orientation_angles(text, notation)?;
    Ok(
        Orientation::from_dip_direction_deg(g.dip_deg, g.dip_direction_deg)?
            .with_overturned(g.overturned),
    )
}

/// The angles of an orientation text as written: the dip and the dip direction exactly
/// as the numbers of the text give them (a strike converted by the right-hand rule or
/// its dip quadrant), not recomputed from a plane normal, so `120/60` gives 60 and
/// 120 and a horizontal `123/0` keeps its 123.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GivenOrientation {
    /// The dip, degrees in [0, 90].
    pub dip_deg: f64,
    /// The dip direction, degrees in [0, 360).
    pub dip_direction_deg: f64,
    /// Whether the text marks the plane overturned (`OT`).
    pub overturned: bool,
}

/// Parse an orientation text as [`parse_orientation`] does (same notations, same
/// errors) and give its angles as written ([`GivenOrientation`]).
pub fn parse_orientation_angles(
    text: &str,
    notation: Notation,
) -> Result<GivenOrientation, OrientError> {
    let mut tokens: Vec<&str> = text
        .split(|c: char| c == '/' || c == ',' || c == ';' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect();
    let mut overturned = false;
    if let Some(last) = tokens.last() {
        let l = last.to_ascii_lowercase();
        if l == "ot" || l == "overturned" || l == "o" {
            overturned = true;
            tokens.pop();
        }
    }
    // "030 45 SE": a separate quadrant token.
    if tokens.len() == 3 && tokens[2].chars().all(|c| c.is_ascii_alphabetic()) {
        let joined = format!("{}{}", tokens[1], tokens[2]);
        return parse_orientation_angles(
            &format!(
                "{}/{}{}",
                tokens[0],
                joined,
                if overturned { " OT" } else { "" }
            ),
            notation,
        );
    }
    if tokens.len() != 2 {
        return Err(perr(text, "expected two angles, like 120/45"));
    }
    let (dip, dd) = match notation {
        Notation::DipDirectionDip => {
            let dd = parse_azimuth_deg(tokens[0])?;
            let dip = parse_number(tokens[1], text)?;
            (dip, dd)
        }
        Notation::DipDipDirection => {
            let dip = parse_number(tokens[0], text)?;
            let dd = parse_azimuth_deg(tokens[1])?;
            (dip, dd)
        }
        Notation::StrikeDip => {
            let strike = parse_azimuth_deg(tokens[0])?;
            let (num, quad) = split_dip_quadrant(tokens[1]);
            let dip = parse_number(num, text)?;
            let dd = match quad {
                None => (strike + 90.0) % 360.0,
                Some(q) => {
                    let qaz = parse_azimuth_deg(q)?;
                    let right = (strike + 90.0) % 360.0;
                    let left = (strike + 270.0) % 360.0;
                    let ang = |a: f64| ((a - qaz + 540.0) % 360.0 - 180.0).abs();
                    if (ang(right) - ang(left)).abs() < 1e-9 {
                        return Err(perr(
                            text,
                            format!("dip quadrant {q} is along the strike, not to one side"),
                        ));
                    }
                    if ang(right) < ang(left) {
                        right
                    } else {
                        left
                    }
                }
            };
            (dip, dd)
        }
    };
    // The same range checks as the plane itself.
    Orientation::from_dip_direction_deg(dip, dd)?;
    Ok(GivenOrientation {
        dip_deg: dip,
        dip_direction_deg: dd,
        overturned,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_orientation_angles_as_written() {
        for (t, n, want) in [
            ("120/60", Notation::DipDirectionDip, (60.0, 120.0, false)),
            ("123/0", Notation::DipDirectionDip, (0.0, 123.0, false)),
            ("0/123", Notation::DipDipDirection, (0.0, 123.0, false)),
            ("030/45 OT", Notation::StrikeDip, (45.0, 120.0, true)),
            ("N30E/45NW", Notation::StrikeDip, (45.0, 300.0, false)),
        ] {
            let g = parse_orientation_angles(t, n).unwrap();
            assert_eq!(
                (g.dip_deg, g.dip_direction_deg, g.overturned),
                want,
                "{t:?}"
            );
            let o = parse_orientation(t, n).unwrap();
            let p = Orientation::from_dip_direction_deg(want.0, want.1)
                .unwrap()
                .with_overturned(want.2);
            assert_eq!(o, p, "{t:?}: the plane is built from the given angles");
        }
        for bad in ["120/95", "400/30", "12"] {
            assert!(
                parse_orientation_angles(bad, Notation::DipDirectionDip).is_err(),
                "{bad:?} accepted"
            );
        }
    }

    #[test]
    fn parse_azimuth_quadrants() {
        for (t, want) in [
            ("N30E", 30.0),
            ("S30E", 150.0),
            ("S30W", 210.0),
            ("N30W", 330.0),
            ("n45.5e", 45.5),
            ("030", 30.0),
            ("360", 0.0),
            ("270°", 270.0),
            ("W", 270.0),
            ("N0E", 0.0),
        ] {
            let got = parse_azimuth_deg(t).unwrap();
            assert!((got - want).abs() < 1e-12, "{t}: want {want} got {got}");
        }
        for bad in ["", "N30", "X30E", "N95E", "400", "abc", "NaN"] {
            assert!(parse_azimuth_deg(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn parse_orientation_notations_agree() {
        let want = Orientation::from_dip_direction_deg(45.0, 120.0).unwrap();
        for (t, n) in [
            ("120/45", Notation::DipDirectionDip),
            ("45/120", Notation::DipDipDirection),
            ("030/45", Notation::StrikeDip),
            ("N30E/45SE", Notation::StrikeDip),
            ("S30W 45SE", Notation::StrikeDip),
            ("210 45 SE", Notation::StrikeDip),
            ("S60E/45", Notation::DipDirectionDip),
        ] {
            let got = parse_orientation(t, n).unwrap();
            assert!(
                (got.normal() - want.normal()).length() < 1e-12,
                "{t} as {n:?}: {got:?}"
            );
        }
        let ot = parse_orientation("120/45 OT", Notation::DipDirectionDip).unwrap();
        assert!(ot.is_overturned());
        assert!(parse_orientation("090/45E", Notation::StrikeDip).is_err());
        assert!(parse_orientation("120/145", Notation::DipDirectionDip).is_err());
        assert!(parse_orientation("120", Notation::DipDirectionDip).is_err());
    }
}
