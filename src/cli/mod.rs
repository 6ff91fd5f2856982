//! Command-line front end (clap). Each subcommand lives in its own file; this one only
//! parses and dispatches, and turns errors into one-paragraph messages.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod completions;
mod convert;
mod curve;
mod dsi;
mod gis_info;
mod gocad_info;
mod info;
mod numfmt;
mod ogr_info;
mod patch;
mod progress;
mod render;
mod run;
mod skeleton;
mod tie;

/// georibbon: a field geologist's 2D map to 3D structural objects (GOCAD ASCII).
#[derive(Debug, Parser)]
#[command(name = "georibbon", version, about, long_about = None)]
pub struct Cli {
    /// Print nothing but errors (no progress bars, no summaries).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// List every warning (by default more than three of one kind are summarised in
    /// one line with their count).
    #[arg(long, short, global = true, conflicts_with = "quiet")]
    pub verbose: bool,
    /// Worker threads for the stages that run across traces, stations and objects
    /// (default: RAYON_NUM_THREADS, else one per core; overrides a pipeline's
    /// `[run] threads`). The outputs are the same bytes with any number.
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
// Parsed once per run: the size of the largest variant (the ribbon options) costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the whole flow (read, drape, tie, orient, ribbon, write GOCAD) from a TOML file.
    Run(run::RunArgs),
    /// Drape map traces on a DEM and write them as a GOCAD PLine.
    Drape(run::DrapeArgs),
    /// Build structural ribbons from traces, stations and a DEM; write a GOCAD TSurf.
    Ribbon(run::RibbonArgs),
    /// Tie strike/dip stations to the traces within a buffer; write one CSV row per tie.
    Tie(tie::TieArgs),
    /// Describe a GOCAD, Shapefile or DEM file: kind, counts, extent, CRS, properties.
    Info(info::InfoArgs),
    /// Fit, shape and sample a Bezier or B-spline curve through nodes from a CSV file.
    Curve(curve::CurveArgs),
    /// Convert between GOCAD ASCII and other formats (CSV, OBJ, VTK, VTP, PLY, DXF;
    /// CSV and Shapefile -> GOCAD).
    Convert(convert::ConvertArgs),
    /// Compare two GOCAD files semantically; exit 1 when they differ.
    Diff(convert::DiffArgs),
    /// Smooth every TSurf of a GOCAD file by Discrete Smooth Interpolation.
    Dsi(dsi::DsiArgs),
    /// Build one horizon's 3D surface: slicing planes along the axis, ribs through the
    /// depth line, skinned and smoothed by DSI.
    Skeleton(skeleton::SkeletonArgs),
    /// Build a surface patch: a Coons patch from four boundary curves, tessellated to a
    /// tolerance (and the exact surface as IGES, OBJ free-form, its control net).
    Patch(patch::PatchArgs),
    /// Draw GOCAD objects as an SVG or PNG picture, in map view or in perspective,
    /// optionally over a DEM's hillshade.
    Render(render::RenderArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) on stdout.
    Completions(completions::CompletionsArgs),
    /// Write man pages (georibbon.1 and one per subcommand) into a folder.
    Man(completions::ManArgs),
}

/// Parse the command line, run it, and map the outcome to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let threads = cli.threads.map(usize::from);
    if let Some(n) = threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: --threads {n}: cannot start the threads: {e}");
            return ExitCode::from(2);
        }
    }
    let result = match &cli.command {
        Command::Run(a) => run::run(a, threads, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Drape(a) => run::drape(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Ribbon(a) => run::ribbon(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Tie(a) => tie::run(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Info(a) => info::run(a).map(|()| ExitCode::SUCCESS),
        Command::Curve(a) => curve::run(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Convert(a) => {
            convert::run_convert(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS)
        }
        Command::Diff(a) => convert::run_diff(a, cli.quiet),
        Command::Dsi(a) => dsi::run(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS),
        Command::Skeleton(a) => {
            skeleton::run(a, cli.quiet, cli.verbose).map(|()| ExitCode::SUCCESS)
        }
        Command::Render(a) => render::run(a, cli.quiet).map(|()| ExitCode::SUCCESS),
        Command::Patch(a) => patch::run(a, cli.quiet).map(|()| ExitCode::SUCCESS),
        Command::Completions(a) => completions::completions(a).map(|()| ExitCode::SUCCESS),
        Command::Man(a) => completions::man(a, cli.quiet).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes joined by ": ", each said once ([`georibbon::message_of`],
/// the one definition the Python package shares).
fn message(e: &anyhow::Error) -> String {
    let texts: Vec<String> = e.chain().map(|c| c.to_string()).collect();
    georibbon::message_of(&texts)
}

#[cfg(test)]
mod tests {
    use super::message;
    use georibbon::plain_io_text;

    #[test]
    fn system_error_texts_in_plain_words() {
        assert_eq!(
            plain_io_text("/d/x.shp: No such file or directory (os error 2)"),
            "/d/x.shp: No such file or directory"
        );
        assert_eq!(
            plain_io_text("/d/dem.tif: TIFF error: Is a directory (os error 21)"),
            "/d/dem.tif: TIFF error: is a folder, not a file"
        );
        assert_eq!(
            plain_io_text("/d/a.csv/t.shp: Not a directory (os error 20)"),
            "/d/a.csv/t.shp: not a directory: a part of the path is a file, not a folder"
        );
        // Text that only looks like a code is kept.
        assert_eq!(plain_io_text("value (os error x)"), "value (os error x)");
    }

    #[test]
    fn a_file_is_named_once() {
        let e = anyhow::anyhow!("/d/st.csv, line 138: value \"x\" is not a number")
            .context("reading /d/st.csv");
        assert_eq!(
            message(&e),
            "/d/st.csv, line 138: value \"x\" is not a number"
        );
        // A context whose file the cause does not name is kept.
        let e = anyhow::anyhow!("unexpected end of data").context("reading /d/a.ts");
        assert_eq!(message(&e), "reading /d/a.ts: unexpected end of data");
        // A cause the message already holds is not repeated.
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let e = anyhow::Error::new(io).context(format!(
            "/d/x.shp: {}",
            std::io::Error::from(std::io::ErrorKind::NotFound)
        ));
        assert_eq!(message(&e), "/d/x.shp: entity not found");
    }
}
