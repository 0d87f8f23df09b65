//! `orchestrator info FMU`: what `fmpy info` shows (model info, default experiment, the inputs,
//! outputs and parameters), read without loading the FMU's binary.

use std::path::Path;

use model_description::Causality;

use fmi_import::{AnyFmuInfo, inspect_any};

use super::CliResult;

fn or_none(value: Option<&str>) -> &str {
    value.unwrap_or("None")
}

fn number(value: Option<f64>) -> String {
    value.map_or("None".to_string(), |v| v.to_string())
}

pub fn info(path: &Path) -> CliResult {
    use std::fmt::Write;
    let mut out = String::new();
    let info = match inspect_any(path)? {
        AnyFmuInfo::Fmi2(info) => info,
        AnyFmuInfo::Fmi3 {
            model_description,
            platforms,
        } => {
            super::print(&super::info3::describe(&model_description, &platforms));
            return Ok(());
        }
    };
    let md = &info.model_description;
    let no_co_simulation = model_description::CoSimulation::default();
    let cs = md.co_simulation.as_ref().unwrap_or(&no_co_simulation);
    let mut kinds = Vec::new();
    if md.has_model_exchange {
        kinds.push("Model Exchange");
    }
    if md.co_simulation.is_some() {
        kinds.push("Co-Simulation");
    }
    let _ = writeln!(out, "\nModel Info\n");
    let _ = writeln!(out, "  {:<18} {}", "FMI Version", md.fmi_version);
    let _ = writeln!(out, "  {:<18} {}", "FMI Type", kinds.join(", "));
    let _ = writeln!(out, "  {:<18} {}", "Model Name", md.model_name);
    // Each interface loads the binary of its own model identifier.
    let identifiers = match (&md.co_simulation, &md.model_exchange) {
        (Some(cs), Some(me)) if cs.model_identifier != me.model_identifier => format!(
            "{} (Co-Simulation), {} (Model Exchange)",
            cs.model_identifier, me.model_identifier
        ),
        (Some(cs), _) => cs.model_identifier.clone(),
        (None, Some(me)) => me.model_identifier.clone(),
        (None, None) => String::new(),
    };
    let _ = writeln!(out, "  {:<18} {identifiers}", "Model Identifier");
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Description",
        or_none(md.description.as_deref())
    );
    let _ = writeln!(out, "  {:<18} {}", "Platforms", info.platforms.join(", "));
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Event Indicators",
        md.number_of_event_indicators.unwrap_or(0)
    );
    let _ = writeln!(out, "  {:<18} {}", "Variables", md.model_variables.len());
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Generation Tool",
        or_none(md.generation_tool.as_deref())
    );
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Generation Date",
        or_none(md.generation_date_and_time.as_deref())
    );
    let _ = writeln!(out, "  {:<18} {}", "GUID", md.guid);
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let _ = writeln!(out, "\nDefault Experiment\n");
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Start Time",
        number(experiment.start_time)
    );
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Stop Time",
        number(experiment.stop_time)
    );
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Tolerance",
        number(experiment.tolerance)
    );
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Step Size",
        number(experiment.step_size)
    );
    let _ = writeln!(out, "\nCapabilities\n");
    for (name, on) in [
        (
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        ),
        ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
        ("canSerializeFMUstate", cs.can_serialize_fmu_state),
        (
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        ),
        ("canInterpolateInputs", cs.can_interpolate_inputs),
    ] {
        let _ = writeln!(out, "  {name:<40} {on}");
    }
    let _ = writeln!(out, "\nVariables (input, output, parameter)\n");
    let _ = writeln!(
        out,
        "  {:<20} {:<12} {:>14}  {:<10} Description",
        "Name", "Causality", "Start Value", "Unit"
    );
    for v in md.model_variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Input | Causality::Output | Causality::Parameter
        )
    }) {
        let _ = writeln!(
            out,
            "  {:<20} {:<12} {:>14}  {:<10} {}",
            v.name,
            v.causality.as_xml_value(),
            v.start_as_string().unwrap_or_default(),
            v.unit(md).unwrap_or(""),
            v.description.as_deref().unwrap_or("")
        );
    }
    // Every problem, marked: an error refuses the FMU (unless --no-check), a warning does not.
    let problems = md.check();
    if !problems.is_empty() {
        let errors = problems.iter().filter(|p| p.is_error()).count();
        let warnings = problems.len() - errors;
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let _ = writeln!(
            out,
            "\nProblems ({errors} error{}, {warnings} warning{}; errors refuse the FMU unless --no-check)\n",
            plural(errors),
            plural(warnings)
        );
        for p in problems {
            let _ = writeln!(out, "  {:<8} {p}", p.severity.as_str());
        }
    }
    super::print(&out);
    Ok(())
}
