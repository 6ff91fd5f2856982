//! Placeholder (replaced at merge).
use std::path::Path;
/// Describe a file.
pub fn describe(path: &Path) -> anyhow::Result<String> {
    anyhow::bail!("{}: not yet supported", path.display())
}
