//! The run's warnings, each with its kind, so that the command line can summarise many
//! of one kind in one line and a report can list them by kind.

/// What a warning is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WarningKind {
    /// The inputs' coordinate systems (a missing `.prj`, a reprojection).
    Crs,
    /// Draping: traces split or off the DEM.
    Drape,
    /// Reading the stations: azimuths wrapped, rows skipped.
    Stations,
    /// Stations farther than the buffer from every trace.
    Untied,
    /// Trace attributes that give no orientation (one of dip and azimuth empty).
    TraceAttributes,
    /// A trace without any orientation: no ribbon.
    NoOrientation,
    /// `from_geometry`: no window of a trace defines a plane.
    NoPlane,
    /// `from_geometry`: some vertices have no well-defined window.
    StraightWindows,
    /// An interpolation that departs from the range of its controls.
    InterpolationDeparts,
    /// A ribbon pointing upward where the stations' polarity disagrees.
    PointsUpward,
    /// A ribbon whose plane is horizontal at some vertices.
    Horizontal,
    /// A ribbon too gently dipping to reach its depth.
    RowsCapped,
    /// A ribbon's folded triangles trimmed.
    FoldsTrimmed,
    /// A ribbon whose triangles fold over (kept).
    FoldOver,
    /// Neighbouring ribbons of one surface with opposite polarity.
    OppositePolarity,
    /// A ribbon flipped to agree with its neighbours.
    PolarityFlipped,
    /// The skeleton: its axis or depth line estimated (an interpretation).
    SkeletonEstimate,
    /// A slicing plane of the skeleton skipped: no rib there.
    SkeletonPlaneSkipped,
    /// Other issues of the skeleton's construction (ribs, planes that intersect).
    Skeleton,
    /// Output objects renamed so that their names are unique in a file.
    Names,
    /// Lines of a GOCAD input skipped or read leniently.
    Gocad,
    /// Attribute fields not kept as properties (not numeric).
    NotNumeric,
    /// Curve nodes that coincide, merged into one.
    MergedNodes,
    /// A carried station field without a value at some stations or on whole ribbons.
    CarryMissing,
}

impl WarningKind {
    /// What many warnings of this kind are, after their count ("12 ribbons fold over").
    pub fn summary(self) -> &'static str {
        match self {
            WarningKind::Crs => "notes on the inputs' coordinate systems",
            WarningKind::Drape => "notes on draping",
            WarningKind::Stations => "notes on reading the stations",
            WarningKind::Untied => "notes on untied stations",
            WarningKind::TraceAttributes => {
                "traces whose attributes give no orientation (dip or azimuth empty)"
            }
            WarningKind::NoOrientation => "traces without an orientation (no ribbon)",
            WarningKind::NoPlane => "traces with no window defining a plane (no ribbon)",
            WarningKind::StraightWindows => "traces with too straight windows (interpolated)",
            WarningKind::InterpolationDeparts => {
                "places where the interpolation departs from its controls' range"
            }
            WarningKind::PointsUpward => "ribbons pointing upward at some vertices",
            WarningKind::Horizontal => "ribbons horizontal at some vertices",
            WarningKind::RowsCapped => "ribbons whose rows stop short of their depth",
            WarningKind::FoldsTrimmed => "ribbons with folded triangles trimmed",
            WarningKind::FoldOver => {
                "ribbons with triangles that fold over (kept; --trim-folds removes them)"
            }
            WarningKind::OppositePolarity => "pairs of neighbouring ribbons of opposite polarity",
            WarningKind::PolarityFlipped => "ribbons flipped to agree with their neighbours",
            WarningKind::SkeletonEstimate => "estimates of the skeleton's axis or depth line",
            WarningKind::SkeletonPlaneSkipped => "slicing planes of the skeleton skipped (no rib)",
            WarningKind::Skeleton => "issues of the skeleton's ribs and planes",
            WarningKind::Names => "object names made unique",
            WarningKind::Gocad => "lines of a GOCAD file skipped or read leniently",
            WarningKind::NotNumeric => "fields not kept as properties (not numeric)",
            WarningKind::MergedNodes => "duplicate nodes merged",
            WarningKind::CarryMissing => "carried fields without a value at some stations",
        }
    }
}

/// One warning of a run: its kind and its message (the text the command line prints).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub struct Warning {
    /// What it is about.
    pub kind: WarningKind,
    /// The message, naming the trace, station or file.
    pub message: String,
}

impl Warning {
    /// A warning of a kind.
    pub fn new(kind: WarningKind, message: impl Into<String>) -> Self {
        Warning {
            kind,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The lines to print for some warnings: each one's message, or, unless `verbose`, for
/// a kind with more than `max_each` warnings, one line with their count and
/// [`WarningKind::summary`] in place of the first of them. In the warnings' order.
pub fn summarise(warnings: &[Warning], verbose: bool, max_each: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut done: Vec<WarningKind> = Vec::new();
    for w in warnings {
        let n = warnings.iter().filter(|x| x.kind == w.kind).count();
        if verbose || n <= max_each {
            out.push(w.message.clone());
        } else if !done.contains(&w.kind) {
            done.push(w.kind);
            out.push(format!("{n} {}; --verbose lists each", w.kind.summary()));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_of_one_kind_are_one_line_and_verbose_lists_each() {
        let mut ws: Vec<Warning> = (0..5)
            .map(|i| Warning::new(WarningKind::FoldOver, format!("fold {i}")))
            .collect();
        ws.insert(2, Warning::new(WarningKind::Untied, "untied"));
        let short = summarise(&ws, false, 3);
        assert_eq!(
            short,
            vec![
                format!(
                    "5 {}; --verbose lists each",
                    WarningKind::FoldOver.summary()
                ),
                "untied".to_string()
            ],
            "{ws:?}"
        );
        let long = summarise(&ws, true, 3);
        let messages: Vec<String> = ws.iter().map(|w| w.message.clone()).collect();
        assert_eq!(long, messages);
        // At the limit nothing is summarised.
        assert_eq!(summarise(&ws[..4], false, 3).len(), 4, "{:?}", &ws[..4]);
    }
}
