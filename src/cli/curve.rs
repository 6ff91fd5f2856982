//! `georibbon curve` (placeholder).

/// Arguments of `georibbon curve`.
#[derive(Debug, clap::Args)]
pub struct CurveArgs {}

/// Run `georibbon curve`.
pub fn run(_args: &CurveArgs, _quiet: bool) -> anyhow::Result<()> {
    anyhow::bail!("not yet implemented")
}
