//! The `placekit` command: a thin layer over the `placekit` library.
//!
//! Subcommands: `train`, `eval`, `classify`, `describe`, `describe-model`, `make-tour`,
//! `demo`, `simulate`, `compare`; laser scans are handled in `laser.rs`. Every piece of logic lives in the library; this file parses arguments, shows
//! progress on stderr (only when it is a terminal, and not with `--quiet`), prints results and
//! maps errors to exit codes: 0 success, 1 failure, 2 bad usage (clap's own code for usage
//! errors). A closed stdout (`placekit classify ... | head`) ends quietly with 0.

mod args;
mod commands;
mod laser;
mod output;
mod progress;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    if let Some(n) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("placekit: cannot start {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("placekit: error: {e:#}");
            ExitCode::from(if e.downcast_ref::<commands::UsageError>().is_some() {
                2
            } else {
                1
            })
        }
    }
}
