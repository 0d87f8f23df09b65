//! `orchestrator scenario NAME`: a built-in CE150 experiment flown by one controller.
//!
//! The system is `--system FILE`, else the controller's system (`--controller NAME[:VARIANT]`,
//! default `fisc`) found on the study's search path (`ce150_study::locate`): the folders of
//! `--system-dir`, the executable's folder, `fmu/` beside it, the current folder. FMUs are found
//! next to the system (an `.ssp` carries them), then in `--fmu-dir`, then on the same path.
//! A preset is a parameter set shipped in the controller FMU's `resources/<preset>.ssv`.

use ce150_study::run::{self, ControllerChoice, StudyRequest, SystemChoice};
use ce150_study::scenarios::{self, Scenario};

use super::system_run::{Console, algorithm, report_end};
use super::{CliError, CliResult, Outcome, ScenarioArgs, StudyArgs, SystemArgs, report};

pub fn find_scenario(name: &str) -> CliResult<&'static Scenario> {
    Ok(scenarios::find(name)?)
}

/// The request of the options shared by `scenario` and `compare`.
pub fn request(scenario: &'static Scenario, study: &StudyArgs, a: &SystemArgs) -> StudyRequest {
    let mut search_dirs = study.system_dirs.clone();
    search_dirs.extend(a.fmu_dirs.iter().cloned());
    StudyRequest {
        preset: study.preset.clone(),
        start_values: a.start_values.clone(),
        input_file: a.input_file.clone(),
        fmu_overrides: a.fmus.clone(),
        search_dirs,
        stop_time: a.stop_time,
        step_size: a.step_size,
        algorithm: algorithm(a.algorithm),
        log_fmi_calls: a.outputs.log_fmi_calls,
        relative_tolerance: a.outputs.relative_tolerance,
        output_variables: a.outputs.output_variables.clone(),
        check_model_descriptions: !a.outputs.no_check,
        ..StudyRequest::new(scenario)
    }
}

pub fn scenario(args: &ScenarioArgs, quiet: bool) -> CliResult<Outcome> {
    let scenario = find_scenario(&args.name)?;
    let a = &args.system_args;
    let mut choice: ControllerChoice = match &args.controller {
        Some(text) => text.parse()?,
        None => ControllerChoice {
            name: run::DEFAULT_CONTROLLER.to_string(),
            variant: None,
        },
    };
    if let Some(law) = args.switching {
        if choice.variant.is_some() {
            return Err(CliError(
                "give the switching law either as --switching or in --controller NAME:VARIANT"
                    .into(),
            ));
        }
        choice.variant = Some(law.variant().to_string());
    }
    let mut request = request(scenario, &args.study, a).with_controller(&choice);
    // The metrics are computed as the run goes: columns are kept only for the figure.
    request.keep_columns = a.plot.is_some();
    if let Some(system) = &args.system {
        request.system = SystemChoice::File(system.clone());
    }
    let mut stream = report::output_stream(a);
    let mut console = Console::new(quiet);
    let study = run::run_streaming(
        &request,
        stream.as_mut().map(|s| s as &mut dyn std::io::Write),
        &mut console,
    );
    console.finish();
    let study = study?;
    report::finish(stream)?;
    report_end(&study.run, quiet, false);
    let mut settings = vec![
        ("scenario", scenario.name.to_string()),
        ("controller", study.layout.label.clone()),
        ("preset", args.study.preset.clone()),
    ];
    if let Some(variant) = &study.variant {
        settings.push(("variant", variant.clone()));
        // The values the variant set (e.g. `switching`), under the variable's name.
        if let Ok(Some(values)) = study.layout.variant(Some(variant)) {
            for (name, value) in &values.values {
                settings.push((name.as_str(), value.clone()));
            }
        }
    }
    report::write_study_run(&study, a, quiet, &settings)?;
    match ce150_study::metrics::divergence(&study.metrics) {
        Some(why) => {
            super::warn_diverged(&format!("{} on {}", study.label(), scenario.name), &why);
            Ok(Outcome::Diverged)
        }
        None => Ok(Outcome::Success),
    }
}
