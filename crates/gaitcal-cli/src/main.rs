//! `gaitcal`: the command line. Argument parsing, printing and plotting only; every number
//! comes from the `gaitcal` crate.
//!
//! Exit codes: 0 success, 1 a fit that failed (no trial converged at some rate), 2 bad input or
//! usage, 3 an internal error (a bug: please report it).

/// Every line the command line prints, with the core's option markers in its own words
/// ([`render`]): `println!` and `print!` shadowed for the whole crate.
macro_rules! println {
    () => { ::std::println!() };
    ($($t:tt)*) => { ::std::println!("{}", $crate::render(&::std::format!($($t)*))) };
}
macro_rules! print {
    ($($t:tt)*) => { ::std::print!("{}", $crate::render(&::std::format!($($t)*))) };
}

mod calibrate;
mod compare;
mod fit;
mod memory;
mod plot;
mod simulate;
mod stairs;
mod strides;
mod study;
mod track;
mod trajectory;
mod util;

use std::io::Write;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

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
    Compare(compare::CompareArgs),
    Trajectory(trajectory::TrajectoryArgs),
    Simulate(simulate::SimulateArgs),
    #[command(subcommand)]
    Calibrate(calibrate::CalibrateCommand),
}

/// The shared pipeline options (`util::PipelineArgs`) that do not apply to a subcommand: left
/// out of its help, and refused when given (each subcommand's `run` names them; a test runs
/// every option of every help against this table).
const NOT_APPLICABLE: &[(&str, &[&str])] = &[
    (
        "track",
        &[
            "format",
            "maps",
            "header_rows",
            "stance_dps",
            "detector",
            "no_rhythm",
            "allow_missed_stances",
            "axes",
            "no_impact_step",
            "no_tilt_correction",
        ],
    ),
    (
        "strides",
        &["padding", "cutoff", "axes", "allow_missed_stances"],
    ),
    ("compare", &["padding", "allow_missed_stances"]),
    ("trajectory", &["padding", "allow_missed_stances"]),
];

/// The subcommands that read six-axis recordings only, whose help says so of `--format` and
/// `--cutoff`.
const RECORDINGS_ONLY: [&str; 3] = ["strides", "compare", "trajectory"];

/// The command line, each subcommand's help listing only what applies to it.
fn command_line() -> clap::Command {
    let mut cli = Cli::command();
    for (name, hidden) in NOT_APPLICABLE {
        cli = cli.mut_subcommand(*name, |mut s| {
            for id in *hidden {
                s = s.mut_arg(*id, |a| a.hide(true));
            }
            s
        });
    }
    for name in RECORDINGS_ONLY {
        cli = cli.mut_subcommand(name, |s| {
            s.mut_arg("format", |a| {
                a.hide_default_value(true).help(
                    "The recording's layout: six-axis (gyro_x_dps ... acc_z_mps2), \
                     gaitmap-left, gaitmap-right, imucal, pyshoe; or its columns by --map",
                )
            })
            .mut_arg("cutoff", |a| {
                a.help(
                    "Low-pass cut-off (Hz) of a zero-phase Butterworth filter of all six \
                     channels; none by default (impacts would be smeared)",
                )
            })
        });
    }
    cli.mut_subcommand("track", |s| {
        s.mut_arg("cutoff", |a| {
            a.help("Low-pass cut-off (Hz) of the zero-phase Butterworth filter: 15 Hz by default (the paper's)")
        })
    })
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
    memory::one_arena();
    memory::bus_error_is_bad_input();
    // A bug must still not show a raw panic or a backtrace to a user.
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        // `println!` panics when stdout cannot be written. Closed (`gaitcal fit … | head`): the
        // reader chose to stop reading, which is not an error of ours, so end quietly, as a
        // filter would. Full or failing (`> /dev/full`): the report is lost, so say so.
        if let Some(why) = message.strip_prefix("failed printing to stdout: ") {
            if why.contains("Broken pipe") {
                std::process::exit(0);
            }
            std::process::exit(stdout_failed(why));
        }
        // Nothing can be said on a stderr that cannot be written: exit as an error would.
        if message.starts_with("failed printing to stderr") {
            std::process::exit(2);
        }
        let location = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        say(&format!(
            "gaitcal: internal error{location}: {message} (this is a bug; please report it)"
        ));
        std::process::exit(3);
    }));
    // Help, the version and usage errors, printed as clap does, but a failure to print them
    // is said (clap's own `exit` ignores it).
    let cli = match command_line()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(cli) => cli,
        Err(e) => {
            let code = e.exit_code();
            return match e.print().and_then(|()| std::io::stdout().flush()) {
                Err(why) if code == 0 => ExitCode::from(stdout_failed(&why.to_string()) as u8),
                _ => ExitCode::from(code as u8),
            };
        }
    };
    let result = match cli.command {
        Command::Fit(a) => fit::run(a),
        Command::Track(a) => track::run(a),
        Command::Stairs(a) => stairs::run(a),
        Command::Strides(a) => strides::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Trajectory(a) => trajectory::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Calibrate(c) => calibrate::run(c),
    };
    // The report's last bytes may still be buffered: a failure to write them is a failure.
    if let Err(e) = std::io::stdout().flush() {
        return ExitCode::from(stdout_failed(&e.to_string()) as u8);
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Core(e)) => {
            say(&format!("gaitcal: error: {}", one_line(&e.to_string())));
            if e.is_fit_failure() {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
        Err(Failure::Usage(m)) => {
            say(&format!("gaitcal: error: {}", one_line(&m)));
            ExitCode::from(2)
        }
    }
}

/// Writes a line to stderr; one that cannot be written is lost (there is nowhere else to say
/// it), without the panic `eprintln!` would raise.
pub fn say(line: &str) {
    let _ = writeln!(std::io::stderr(), "{}", render(line));
}

/// `text` with the options the core's messages point to ([`gaitcal::Hint`]) named as this
/// command line's flags.
pub fn render(text: &str) -> std::borrow::Cow<'_, str> {
    gaitcal::hint::render(text, |hint, value| {
        use gaitcal::Hint;
        let flag = match hint {
            Hint::Rate => "--rate",
            Hint::Map => "--map",
            Hint::Format => "--format",
            Hint::Bracket => "--bracket",
            Hint::MinConverged => "--min-converged",
            Hint::Axes => "--axes",
            Hint::TotalHeight => "--total-height",
            Hint::TotalDistance => "--total-distance",
            Hint::Targets => "--targets",
            Hint::ChunkSamples => "--chunk-samples",
            Hint::Cutoff => "--cutoff",
            Hint::Json => return "or print JSON with --json".into(),
            Hint::Stream => return "`gaitcal strides` and `gaitcal fit --stream`".into(),
            _ => return hint.key().into(),
        };
        match (hint, value) {
            (_, Some(v)) => format!("{flag} {v}"),
            (Hint::Rate, None) => "--rate HZ".into(),
            (_, None) => flag.into(),
        }
    })
}

/// Says that the output could not be written to standard output, and gives the exit code (2:
/// where the output goes is part of the usage).
fn stdout_failed(why: &str) -> i32 {
    say(&format!(
        "gaitcal: error: the output could not be written to standard output: {why} (write it \
         to a file with the command's output options, or free space on the device)"
    ));
    2
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Every option the core's messages can point to is rendered as a flag that some
    /// subcommand takes, and no marker is left.
    #[test]
    fn every_hint_renders_as_a_flag_of_this_command_line() {
        let cli = super::Cli::command();
        let mut longs = Vec::new();
        fn collect(c: &clap::Command, out: &mut Vec<String>) {
            out.extend(
                c.get_arguments()
                    .filter_map(|a| a.get_long().map(String::from)),
            );
            for s in c.get_subcommands() {
                collect(s, out);
            }
        }
        collect(&cli, &mut longs);
        for hint in gaitcal::Hint::ALL {
            for text in [hint.to_string(), hint.with("x")] {
                let rendered = super::render(&text);
                assert!(!gaitcal::hint::has_marker(&rendered), "{rendered}");
                let flags: Vec<&str> = rendered
                    .split([' ', '`'])
                    .filter_map(|w| w.strip_prefix("--"))
                    .collect();
                assert!(!flags.is_empty(), "{hint:?}: {rendered}");
                for f in flags {
                    assert!(longs.iter().any(|l| l == f), "{hint:?}: no --{f}");
                }
            }
        }
    }

    /// The default `fit --help` states is the core's budget.
    #[test]
    fn the_memory_budget_the_help_states_is_the_cores() {
        let cli = super::Cli::command();
        let fit = cli.find_subcommand("fit").unwrap();
        let arg = fit
            .get_arguments()
            .find(|a| a.get_long() == Some("memory-mib"))
            .unwrap();
        let mib = gaitcal::fit::FitOptions::default().memory_budget_bytes >> 20;
        let help = arg.get_help().unwrap().to_string();
        assert!(help.contains(&format!("default {mib})")), "{help}");
    }
}
