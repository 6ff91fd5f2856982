//! The crate-wide error type.
//!
//! Each area of the library has its own typed error (sorted by who is at fault); this
//! enum wraps them so callers that compose stages can use one `Result`.

use thiserror::Error;

/// Any error georibbon's library can return.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Curve construction or evaluation failed.
    #[error(transparent)]
    Curve(#[from] crate::curve::CurveError),
    /// Reading or writing GOCAD ASCII failed.
    #[error(transparent)]
    Gocad(#[from] crate::gocad::GocadError),
    /// Reading GIS inputs (Shapefile, CSV, DEM) or draping/tying failed.
    #[error(transparent)]
    Gis(#[from] crate::gis::GisError),
    /// An orientation was invalid or could not be parsed.
    #[error(transparent)]
    Orient(#[from] crate::orient::OrientError),
    /// A ribbon could not be built.
    #[error(transparent)]
    Ribbon(#[from] crate::ribbon::RibbonError),
    /// A skeleton (ribs and skin of a horizon) could not be built.
    #[error(transparent)]
    Skeleton(#[from] crate::skeleton::SkeletonError),
    /// A pipeline file was invalid, or a stage of the pipeline failed.
    #[error(transparent)]
    Pipeline(#[from] crate::pipeline::PipelineError),
    /// A triangle mesh was invalid, or smoothing it failed.
    #[error(transparent)]
    Surface(#[from] crate::surface::SurfaceError),
    /// Writing another 3D format failed.
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// A surface patch (skin, Coons patch, tessellation) could not be built.
    #[error(transparent)]
    Patch(#[from] crate::patch::PatchError),
}

/// `Result` with the crate's [`Error`](enum@Error).
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The one-paragraph message of an error and its causes, as the command line prints it:
/// the texts (outermost first) joined by ": ", each cause said once. The library's
/// errors already say their cause in their own message, so a text that the message so
/// far holds is not repeated; and a context that only says "reading FILE" (or
/// "writing FILE", "running pipeline FILE") is dropped when a text under it names FILE
/// itself, so a file is named once. Operating-system texts are put in plain words
/// ([`plain_io_text`]).
pub fn message_of<S: AsRef<str>>(texts: &[S]) -> String {
    let mut out = String::new();
    for (k, text) in texts.iter().enumerate() {
        let text = text.as_ref();
        if out.contains(text) {
            continue;
        }
        if texts[k + 1..]
            .iter()
            .any(|deeper| only_names_files_in(text, deeper.as_ref()))
        {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(text);
    }
    plain_io_text(&out)
}

/// [`message_of`] for an error and its [`source`](std::error::Error::source) chain.
pub fn message_of_error(e: &(dyn std::error::Error + 'static)) -> String {
    let mut texts = vec![e.to_string()];
    let mut cur = e.source();
    while let Some(c) = cur {
        texts.push(c.to_string());
        cur = c.source();
    }
    message_of(&texts)
}

/// The operating system's error texts in a user's words: `Is a directory (os error
/// 21)` is "is a folder, not a file", `Not a directory (os error 20)` says that a part
/// of the path is a file, `Permission denied` says what to check; the ` (os error N)`
/// codes are dropped.
pub fn plain_io_text(msg: &str) -> String {
    let mut m = msg
        .replace("Is a directory (os error 21)", "is a folder, not a file")
        .replace(
            "Not a directory (os error 20)",
            "not a directory: a part of the path is a file, not a folder",
        )
        .replace(
            "Permission denied (os error 13)",
            "Permission denied (check the file's and its folders' permissions)",
        );
    while let Some(at) = m.find(" (os error ") {
        let Some(len) = m[at..].find(')') else { break };
        let code = &m[at + " (os error ".len()..at + len];
        if !code.chars().all(|c| c.is_ascii_digit()) {
            break;
        }
        m.replace_range(at..=at + len, "");
    }
    m
}

/// Whether `context` is "reading FILE", "writing FILE" or "running pipeline FILE" and
/// `deeper` names FILE.
fn only_names_files_in(context: &str, deeper: &str) -> bool {
    ["reading ", "writing ", "running pipeline "]
        .iter()
        .filter_map(|verb| context.strip_prefix(verb))
        .any(|file| !file.is_empty() && deeper.contains(file))
}

#[cfg(test)]
mod tests {
    use super::{message_of, message_of_error};

    #[test]
    fn message_of_names_a_file_once_and_each_cause_once() {
        let texts = [
            "reading /d/st.csv",
            "/d/st.csv, line 138: value \"x\" is not a number",
        ];
        assert_eq!(
            message_of(&texts),
            "/d/st.csv, line 138: value \"x\" is not a number"
        );
        let kept = ["reading /d/a.ts", "unexpected end of data"];
        assert_eq!(message_of(&kept), "reading /d/a.ts: unexpected end of data");
    }

    #[test]
    fn message_of_error_skips_a_cause_its_message_says() {
        // A GOCAD I/O error whose text holds its cause's text: said once.
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "opening /d/x.ts: gone");
        let e = crate::gocad::GocadError::Io(io);
        let m = message_of_error(&e);
        assert_eq!(m.matches("opening /d/x.ts: gone").count(), 1, "{m}");
    }
}
