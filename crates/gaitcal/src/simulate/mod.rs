//! Simulators with known truth, for the tests and the accuracy tables:
//!
//! | what | module |
//! |---|---|
//! | the paper's analog sensor and ADC, and its lab sensor file | `sensor`, `adc` |
//! | step-ups and stair climbs (sagittal trials) | `trials` |
//! | the lab recordings: ±1 g poses, a turn, a temperature log | `lab` |
//! | six-axis walks and climbs for the stride pipeline | `walk` |
//! | a whole session as files, with its sensor file and truth | `session` |
//!
//! Everything is seeded (ChaCha8): a seed always gives the same recording.

mod adc;
mod lab;
mod sensor;
mod session;
mod trials;
mod walk;

pub use adc::Adc;
pub use lab::{simulate_static_pose, simulate_temperature_log, simulate_turn};
pub use sensor::{SimSensor, lab_sensor_file};
pub use session::{SessionKind, simulate_session};
pub use trials::{
    GaitStyle, Movement, Range, SimulatedTrial, StairsConfig, StepUpConfig, TemperatureProfile,
    Truth, simulate_stairs, simulate_stepup, simulate_stepups,
};
pub use walk::{SimulatedWalk, WalkConfig, simulate_walk};

#[cfg(test)]
mod tests;
