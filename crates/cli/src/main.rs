//! The `placekit` command: a thin layer over the `placekit` library.
//!
//! `main` parses the arguments and hands each subcommand to its function, one file each in
//! `commands/` (train, eval, classify, describe, describe-model, make-tour, demo, simulate,
//! compare, learn-parts; eval's runs over frames and its protocols on scans), `bag.rs`
//! (make-bag, classify --bag) and `report.rs`. Images and scans (`--laser-log`) go through
//! the same commands.
//! Below them: `inputs.rs` reads what a command is given, `output.rs` prints results (an
//! evaluation's one [`Outcome`](placekit::eval::report::Outcome), which `report` also draws),
//! `config.rs` merges `--config`'s file with the typed
//! training flags (declared once, in the library's `placekit::config`), `preflight.rs` checks
//! flags before any work, `usage.rs` is the usage error.
//! Every piece of logic lives in the library; the CLI shows progress on stderr (only when it
//! is a terminal, and not with `--quiet`), prints results and maps errors to exit codes: 0
//! success, 1 failure while working, 2 for every invalid argument or parameter value (clap's
//! own code for usage errors, and the library's invalid-parameter errors). A closed stdout
//! (`placekit classify ... | head`) ends quietly with 0.

#[macro_use]
mod output;
mod args;
mod bag;
mod commands;
mod preflight;
mod progress;
mod report;
mod usage;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};

fn main() -> ExitCode {
    let matches = args::Cli::command().get_matches();
    let mut cli = match args::Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    preflight::note_given_flags(&mut cli, &matches);
    if let Err(e) = preflight::check_flags_used(&matches) {
        errln!("placekit: error: {e:#}");
        return ExitCode::from(2);
    }
    if let Some(n) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            errln!("placekit: cannot start {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            errln!("placekit: error: {e:#}");
            ExitCode::from(if is_usage(&e) { 2 } else { 1 })
        }
    }
}

/// Whether `e` comes from writing to a closed stdout (directly, or as a library I/O error).
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    let broken = |io: &std::io::Error| io.kind() == std::io::ErrorKind::BrokenPipe;
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(broken)
            || c.downcast_ref::<serde_json::Error>()
                .is_some_and(|j| j.io_error_kind() == Some(std::io::ErrorKind::BrokenPipe))
            || matches!(
                c.downcast_ref::<placekit::core::Error>(),
                Some(placekit::core::Error::Io { error, .. }) if broken(error)
            )
    })
}

/// Whether `e` is an invalid argument or parameter value (exit 2) rather than a failure while
/// working (exit 1): usage errors (the CLI's and the library's) and invalid parameters.
fn is_usage(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<placekit::core::Error>(),
            Some(
                placekit::core::Error::InvalidParameter { .. }
                    | placekit::core::Error::Output { .. }
                    | placekit::core::Error::Usage(_)
            )
        )
    })
}

/// Runs the parsed command line: one function per subcommand.
fn run(cli: args::Cli) -> anyhow::Result<()> {
    preflight::check(&cli)?;
    let bars = progress::Bars::new(cli.quiet);
    match cli.command {
        args::Command::Train(c) => commands::train(*c, &bars),
        args::Command::Eval(c) => commands::eval(*c, &bars),
        args::Command::Report(c) => report::report(*c, &bars),
        args::Command::Classify(c) => commands::classify(c, &bars),
        args::Command::Describe(c) => commands::describe(c, &bars),
        args::Command::DescribeModel(c) => commands::describe_model(c),
        args::Command::MakeTour(c) => commands::make_tour(c),
        args::Command::Demo(c) => commands::demo(c, &bars),
        args::Command::Simulate(c) => commands::simulate(*c, &bars),
        args::Command::Compare(c) => commands::compare(c),
        args::Command::LearnParts(c) => commands::learn_parts(*c, &bars),
        args::Command::MakeBag(c) => bag::make_bag(c, &bars),
        args::Command::SegmentMap(c) => commands::segment_map(c),
        args::Command::Map(c) => commands::map(*c, &bars),
    }
}
