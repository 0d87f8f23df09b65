//! The CE150 study: the paper's experiments on any system that carries the study annotation.
//!
//! - [`scenarios`]: the five scenarios of the paper's Figs. 6-9 (docs/model.md section 8);
//! - [`compare`]: several controllers on one scenario;
//! - [`layout`]: what the study reads from a system file: the controller component, its axes,
//!   variants, figure panels and where its presets are;
//! - [`locate`]: where systems and FMUs are found at run time;
//! - [`run`]: one scenario flown by one controller, with its metrics;
//! - [`metrics`]: the per-axis metrics (section 9);
//! - [`plot`]: the figure of one run, and the overlay of several;
//! - [`bode`]: the Bode figure of a linearization and its loops;
//! - [`report`]: the whole study as one HTML page, with the paper's claims checked;
//! - [`sweep`]: parameter grids and Monte Carlo studies of one scenario;
//! - [`tune`]: robust tuning of a controller's parameters over scenarios and a Monte Carlo
//!   sample (argmin's Nelder-Mead on the sweep engine), the best written as a preset;
//! - [`spec_file`]: the reader of the batch commands' TOML specs (one size cap, one-line errors);
//! - [`jobs`]: how many worker threads a batch command starts (one rule);
//! - [`output`]: results files created only for an accepted run; no writing through links.
#![forbid(unsafe_code)]
use std::fmt;

pub mod bode;
pub mod compare;
pub mod jobs;
pub mod layout;
pub mod locate;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod report;
pub mod run;
pub mod scenarios;
pub mod spec_file;
pub mod sweep;
pub mod tune;

/// An error message on one line, as the front ends show it (the command line's error line, the
/// Python package's exception): its non-empty lines trimmed and joined by `; ` (a list of
/// problems stays readable).
pub fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Why a study run could not be made: one message for the user.
#[derive(Debug)]
pub struct StudyError(pub String);

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StudyError {}

impl From<cosim_master::SessionError> for StudyError {
    fn from(e: cosim_master::SessionError) -> Self {
        StudyError(e.0)
    }
}

impl From<ssp_system::SystemError> for StudyError {
    fn from(e: ssp_system::SystemError) -> Self {
        StudyError(e.to_string())
    }
}
