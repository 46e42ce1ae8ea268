//! `gaitcal`: the command line. Argument parsing, printing and plotting only; every number
//! comes from the `gaitcal` crate.
//!
//! Exit codes: 0 success, 1 a fit that failed (no trial converged at some rate), 2 bad input or
//! usage, 3 an internal error (a bug: please report it).

mod calibrate;
mod fit;
mod plot;
mod simulate;
mod stairs;
mod strides;
mod study;
mod track;
mod util;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// In-use calibration of body-mounted gyroscopes and foot trajectories for gait analysis
/// (Scapellato et al., 2005).
#[derive(Debug, Parser)]
#[command(name = "gaitcal", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Fit(fit::FitArgs),
    Track(track::TrackArgs),
    Stairs(stairs::StairsArgs),
    Strides(strides::StridesArgs),
    Simulate(simulate::SimulateArgs),
    #[command(subcommand)]
    Calibrate(calibrate::CalibrateCommand),
}

/// What a command ends with: an error from the core (exit 1 or 2) or a usage problem (exit 2).
#[derive(Debug)]
pub enum Failure {
    /// From the library.
    Core(gaitcal::Error),
    /// A problem with the arguments the parser cannot see (exit 2).
    Usage(String),
}

impl From<gaitcal::Error> for Failure {
    fn from(e: gaitcal::Error) -> Self {
        Self::Core(e)
    }
}

fn main() -> ExitCode {
    // A bug must still not show a raw panic or a backtrace to a user.
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        // `println!` panics when stdout is closed (`gaitcal fit … | head`): the reader chose to
        // stop reading, which is not an error of ours. End quietly, as a filter would.
        if message.contains("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        let location = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("gaitcal: internal error{location}: {message} (this is a bug; please report it)");
        std::process::exit(3);
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Fit(a) => fit::run(a),
        Command::Track(a) => track::run(a),
        Command::Stairs(a) => stairs::run(a),
        Command::Strides(a) => strides::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Calibrate(c) => calibrate::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Core(e)) => {
            eprintln!("gaitcal: error: {}", one_line(&e.to_string()));
            if e.is_fit_failure() {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
        Err(Failure::Usage(m)) => {
            eprintln!("gaitcal: error: {}", one_line(&m));
            ExitCode::from(2)
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
