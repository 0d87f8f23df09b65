//! A comparison: several controllers fly the same scenario with the same options (the paper's
//! Figs. 6-7). What `orchestrator compare` and the Python package's `compare` share: which
//! controllers, and how each one's run is made.

use cosim_master::session::RunObserver;

use crate::StudyError;
use crate::run::{self, ControllerChoice, StudyRequest, StudyRun};

/// The default comparison: the FISC with its default law against the PID.
pub const DEFAULT_CONTROLLERS: [&str; 2] = ["fisc", "pid"];

/// The controllers of a comparison from their texts (`NAME[:VARIANT]`; none: the default), each
/// at most once.
pub fn choices(texts: &[String]) -> Result<Vec<ControllerChoice>, StudyError> {
    let choices = if texts.is_empty() {
        DEFAULT_CONTROLLERS
            .iter()
            .map(|t| t.parse::<ControllerChoice>())
            .collect::<Result<Vec<_>, _>>()?
    } else {
        texts
            .iter()
            .map(|t| t.parse::<ControllerChoice>())
            .collect::<Result<Vec<_>, _>>()?
    };
    for (i, choice) in choices.iter().enumerate() {
        if choices[..i].contains(choice) {
            return Err(StudyError(format!("--controller {choice} is given twice")));
        }
    }
    Ok(choices)
}

/// The run of `choice` in a comparison made with the options of `base` (which says what is kept
/// in memory: `keep_recorded` for a comparison CSV written side by side from memory,
/// `keep_columns` for the overlay; the metrics are computed as the run goes). An error is
/// prefixed with the controller.
pub fn fly(
    base: &StudyRequest,
    choice: &ControllerChoice,
    observer: &mut dyn RunObserver,
) -> Result<StudyRun, StudyError> {
    let request = base.clone().with_controller(choice);
    run::run(&request, observer).map_err(|e| StudyError(format!("{choice}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_fisc_against_the_pid_and_a_repeat_is_refused() {
        let default: Vec<String> = choices(&[])
            .unwrap()
            .iter()
            .map(|c| c.to_string())
            .collect();
        assert_eq!(default, ["fisc", "pid"]);
        let twice = choices(&["pid".into(), "fisc:sign".into(), "pid".into()]).unwrap_err();
        assert_eq!(twice.to_string(), "--controller pid is given twice");
        assert!(choices(&["fisc:".into()]).is_err());
    }
}
