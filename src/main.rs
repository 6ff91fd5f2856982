//! The `georibbon` command-line tool: one subcommand per stage, plus `run` for a whole
//! pipeline file. See README.md for the reference of every flag.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
