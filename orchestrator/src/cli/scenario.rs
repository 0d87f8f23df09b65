//! `orchestrator scenario NAME`: the bundled CE150 + FISC system with a built-in experiment.
//!
//! The bundled system is `systems/ce150-fisc.ssd` of this repository; its FMUs are looked for
//! next to it (`resources/`), then in the folders of `--fmu-dir`, then in the repository's
//! `target/fmu` (where `cargo xtask fmus` packages them) and the current directory.
//! A preset is a parameter set shipped in FISC.fmu's `resources/<preset>.ssv`.

use std::path::{Path, PathBuf};

use ce150_study::scenarios;
use cosim_master::{Signal, Signals};
use ssp_system::{Location, ParameterValue, read_ssv};

use super::system_run::{self, OpenSystem};
use super::{CliError, CliResult, ScenarioArgs, report};

/// The repository the binary was built from.
fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The bundled system file.
pub fn bundled_system() -> PathBuf {
    repository().join("systems").join("ce150-fisc.ssd")
}

/// Where the FMUs packaged by the build are.
pub fn packaged_fmus() -> Vec<PathBuf> {
    vec![repository().join("target").join("fmu"), PathBuf::from(".")]
}

/// Applies the preset `name` from the controller FMU's `resources/<name>.ssv`.
fn apply_preset(open: &mut OpenSystem, controller: usize, name: &str) -> CliResult {
    let resources = open.fmus[controller].unpack_dir().join("resources");
    let file = resources.join(format!("{name}.ssv"));
    // A preset is a file name in resources/, never a path.
    let plain_name = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !plain_name || !file.exists() {
        let mut available: Vec<String> = std::fs::read_dir(&resources)
            .map(|dir| {
                dir.filter_map(|e| e.ok())
                    .filter_map(|e| {
                        e.file_name()
                            .to_str()?
                            .strip_suffix(".ssv")
                            .map(str::to_string)
                    })
                    .collect()
            })
            .unwrap_or_default();
        available.sort();
        return Err(CliError(format!(
            "no preset \"{name}\" in the controller FMU (it ships: {})",
            if available.is_empty() {
                "none".to_string()
            } else {
                available.join(", ")
            }
        )));
    }
    let set = read_ssv(&file)?;
    for parameter in &set.parameters {
        open.set_value(
            controller,
            &parameter.name,
            &parameter.value,
            &parameter.location,
        )?;
    }
    Ok(())
}

pub fn scenario(args: &ScenarioArgs, quiet: bool) -> CliResult {
    let scenario = scenarios::scenario(&args.name).ok_or_else(|| {
        CliError(format!(
            "no scenario \"{}\" (choose one of {})",
            args.name,
            scenarios::names().join(", ")
        ))
    })?;
    let a = &args.system_args;
    let system_file = args.system.clone().unwrap_or_else(bundled_system);
    let mut open = system_run::open_system(&system_file, a, &packaged_fmus())?;
    let controller = open.component("controller")?;
    apply_preset(&mut open, controller, &args.preset)?;
    if let Some(law) = args.switching {
        let value = ParameterValue::Enumeration(law.item().to_string());
        let location = Location::file(Path::new("--switching"));
        open.set_value(controller, "switching", &value, &location)?;
    }
    open.apply_start_values(&a.start_values)?;

    // An input file may replace some of the scenario's signals; every other system input
    // follows the scenario (0 where the scenario does not drive it).
    let mut signals = Signals::new();
    system_run::add_input_file(&mut signals, a.input_file.as_deref())?;
    let from_file: Vec<String> = signals.names().map(str::to_string).collect();
    for input in &open.system.system_inputs {
        if !from_file.contains(&input.name) {
            signals.insert(
                input.name.clone(),
                Signal::function(scenario.signal(&input.name)),
            );
        }
    }
    let settings = system_run::settings(&open.system, a, Some(scenario.stop_time))?;
    let run = system_run::run_master(&open, signals, settings, a.outputs.log_fmi_calls, quiet)?;
    let switching = args
        .switching
        .map_or("takagi_sugeno (FMU default)", |s| s.item());
    report::write(
        &run,
        Some(scenario),
        a,
        quiet,
        &[
            ("scenario", scenario.name.to_string()),
            ("preset", args.preset.clone()),
            ("switching", switching.to_string()),
        ],
    )
}
