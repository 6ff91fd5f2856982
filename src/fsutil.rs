//! Writing files safely: every output goes to a temporary file in the destination's
//! folder and is renamed over the destination only when it was written completely, so a
//! failed run leaves no half-written file and never truncates an existing one.

use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Write `path` atomically: `fill` writes the whole content into a buffered writer on a
/// temporary file next to `path`; only when `fill` succeeds and the data is flushed is
/// the temporary file renamed to `path`. On any error the temporary file is removed and
/// `path` is untouched.
///
/// The error type `E` only needs to be constructible from [`io::Error`], so each area of
/// the library can use its own typed error.
pub fn write_atomic<E, F>(path: &Path, fill: F) -> Result<(), E>
where
    E: From<io::Error>,
    F: FnOnce(&mut BufWriter<&mut tempfile::NamedTempFile>) -> Result<(), E>,
{
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".georibbon-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    {
        let mut w = BufWriter::with_capacity(1 << 20, &mut tmp);
        fill(&mut w)?;
        w.flush()?;
    }
    tmp.persist(path).map_err(|e| E::from(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_failure_leaves_no_file_and_keeps_old_content() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic::<io::Error, _>(&p, |w| w.write_all(b"old")).unwrap();
        let r = write_atomic::<io::Error, _>(&p, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "temporary file left behind: {names:?}");
    }
}
