//! `georibbon completions SHELL` and `georibbon man DIR`: shell completions and man
//! pages generated from the command-line definition itself (clap_complete,
//! clap_mangen), so they never disagree with `--help`.

use std::path::PathBuf;

use anyhow::Context;
use clap::CommandFactory;

/// Arguments of `georibbon completions`.
#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Arguments of `georibbon man`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// Folder to write the pages into (`georibbon.1`, and `georibbon-SUBCOMMAND.1` per
    /// subcommand); it must exist.
    pub dir: PathBuf,
}

/// Print the completion script for `args.shell` on stdout.
pub fn completions(args: &CompletionsArgs) -> anyhow::Result<()> {
    let mut cmd = super::Cli::command();
    let mut out = std::io::stdout().lock();
    clap_complete::generate(args.shell, &mut cmd, "georibbon", &mut out);
    Ok(())
}

/// Write the man pages into `args.dir`.
pub fn man(args: &ManArgs, quiet: bool) -> anyhow::Result<()> {
    if !args.dir.is_dir() {
        anyhow::bail!(
            "{}: not a folder (create it first, e.g. `mkdir -p {}`)",
            args.dir.display(),
            args.dir.display()
        );
    }
    let cmd = super::Cli::command();
    let mut pages = vec![("georibbon".to_string(), cmd.clone())];
    for sub in cmd.get_subcommands() {
        let name = format!("georibbon-{}", sub.get_name());
        pages.push((name.clone(), sub.clone().name(name)));
    }
    for (name, page) in &pages {
        let path = args.dir.join(format!("{name}.1"));
        georibbon::fsutil::write_atomic(&path, |w| clap_mangen::Man::new(page.clone()).render(w))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if !quiet {
        eprintln!("wrote {} man pages to {}", pages.len(), args.dir.display());
    }
    Ok(())
}
