//! `georibbon convert` and `georibbon diff` (placeholder).

use std::process::ExitCode;

/// Arguments of `georibbon convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {}

/// Arguments of `georibbon diff`.
#[derive(Debug, clap::Args)]
pub struct DiffArgs {}

/// Run `georibbon convert`.
pub fn run_convert(_args: &ConvertArgs, _quiet: bool) -> anyhow::Result<()> {
    anyhow::bail!("not yet implemented")
}

/// Run `georibbon diff`: `Ok(ExitCode::from(1))` when the files differ.
pub fn run_diff(_args: &DiffArgs, _quiet: bool) -> anyhow::Result<ExitCode> {
    anyhow::bail!("not yet implemented")
}
