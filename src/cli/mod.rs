//! Command-line front end (clap). Each subcommand lives in its own file; this one only
//! parses and dispatches, and turns errors into one-paragraph messages.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod convert;
mod curve;

/// georibbon: a field geologist's 2D map to 3D structural objects (GOCAD ASCII).
#[derive(Debug, Parser)]
#[command(name = "georibbon", version, about, long_about = None)]
pub struct Cli {
    /// Print nothing but errors (no progress bars, no summaries).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fit, shape and sample a Bezier or B-spline curve through nodes from a CSV file.
    Curve(curve::CurveArgs),
    /// Convert between GOCAD ASCII and other formats (CSV, OBJ, VTK, Shapefile -> GOCAD).
    Convert(convert::ConvertArgs),
    /// Compare two GOCAD files semantically; exit 1 when they differ.
    Diff(convert::DiffArgs),
}

/// Parse the command line, run it, and map the outcome to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Curve(a) => curve::run(a, cli.quiet).map(|()| ExitCode::SUCCESS),
        Command::Convert(a) => convert::run_convert(a, cli.quiet).map(|()| ExitCode::SUCCESS),
        Command::Diff(a) => convert::run_diff(a, cli.quiet),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
