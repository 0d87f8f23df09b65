//! `orchestrator info FMU` for an FMI 3.0 FMU: the model, its interfaces and capabilities, the
//! default experiment, the inputs, outputs and parameters (arrays with their sizes), and what
//! the check finds, each problem marked error or warning. Nothing is loaded.

use std::fmt::Write;

use model_description::fmi3::{self, Causality, ModelDescription, Severity};

fn or_none(value: Option<&str>) -> &str {
    value.unwrap_or("None")
}

fn number(value: Option<f64>) -> String {
    value.map_or("None".to_string(), |v| v.to_string())
}

/// The text `info` prints.
pub fn describe(md: &ModelDescription, platforms: &[String]) -> String {
    let mut out = String::new();
    let mut kinds = Vec::new();
    let mut identifiers = Vec::new();
    for (kind, interface) in [
        (
            "Model Exchange",
            md.model_exchange.as_ref().map(|me| &me.interface),
        ),
        (
            "Co-Simulation",
            md.co_simulation.as_ref().map(|cs| &cs.interface),
        ),
        (
            "Scheduled Execution",
            md.scheduled_execution.as_ref().map(|se| &se.interface),
        ),
    ] {
        if let Some(interface) = interface {
            kinds.push(kind);
            if !identifiers.contains(&interface.model_identifier.as_str()) {
                identifiers.push(interface.model_identifier.as_str());
            }
        }
    }
    let by_value_reference: std::collections::HashMap<u32, &fmi3::Variable> = md
        .model_variables
        .iter()
        .map(|variable| (variable.value_reference, variable))
        .collect();
    let lookup = |vr: u32| by_value_reference.get(&vr).copied();
    let elements = |vr: u32| {
        lookup(vr)
            .and_then(|variable| {
                md.dimension_sizes(variable, lookup, fmi3::MAX_ARRAY_ELEMENTS)
                    .ok()
            })
            .map_or(0, |sizes| sizes.iter().product::<u64>())
    };
    let states: u64 = md
        .model_structure
        .continuous_state_derivatives
        .iter()
        .map(|unknown| elements(unknown.value_reference))
        .sum();
    let indicators: u64 = md
        .model_structure
        .event_indicators
        .iter()
        .map(|unknown| elements(unknown.value_reference))
        .sum();
    let _ = writeln!(out, "\nModel Info\n");
    let _ = writeln!(out, "  {:<18} {}", "FMI Version", md.fmi_version);
    let _ = writeln!(out, "  {:<18} {}", "FMI Type", kinds.join(", "));
    let _ = writeln!(out, "  {:<18} {}", "Model Name", md.model_name);
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Model Identifier",
        identifiers.join(", ")
    );
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Description",
        or_none(md.description.as_deref())
    );
    let _ = writeln!(out, "  {:<18} {}", "Platforms", platforms.join(", "));
    let _ = writeln!(out, "  {:<18} {states}", "Continuous States");
    let _ = writeln!(out, "  {:<18} {indicators}", "Event Indicators");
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
    let _ = writeln!(
        out,
        "  {:<18} {}",
        "Instantiation Token", md.instantiation_token
    );
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let _ = writeln!(out, "\nDefault Experiment\n");
    for (name, value) in [
        ("Start Time", experiment.start_time),
        ("Stop Time", experiment.stop_time),
        ("Tolerance", experiment.tolerance),
        ("Step Size", experiment.step_size),
    ] {
        let _ = writeln!(out, "  {name:<18} {}", number(value));
    }
    if let Some(cs) = &md.co_simulation {
        let _ = writeln!(out, "\nCapabilities (Co-Simulation)\n");
        for (name, on) in [
            (
                "canHandleVariableCommunicationStepSize",
                cs.can_handle_variable_communication_step_size,
            ),
            (
                "canGetAndSetFMUState",
                cs.interface.can_get_and_set_fmu_state,
            ),
            ("canSerializeFMUState", cs.interface.can_serialize_fmu_state),
            (
                "providesDirectionalDerivatives",
                cs.interface.provides_directional_derivatives,
            ),
            ("hasEventMode", cs.has_event_mode),
            (
                "mightReturnEarlyFromDoStep",
                cs.might_return_early_from_do_step,
            ),
        ] {
            let _ = writeln!(out, "  {name:<40} {on}");
        }
    }
    let _ = writeln!(out, "\nVariables (input, output, parameter)\n");
    let _ = writeln!(
        out,
        "  {:<20} {:<20} {:<12} {:>14}  {:<10} Description",
        "Name", "Causality", "Type", "Start Value", "Unit"
    );
    for variable in md.model_variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Input
                | Causality::Output
                | Causality::Parameter
                | Causality::StructuralParameter
        )
    }) {
        let shape = md
            .dimension_sizes(variable, lookup, fmi3::MAX_ARRAY_ELEMENTS)
            .ok()
            .filter(|sizes| !sizes.is_empty())
            .map(|sizes| {
                let sizes: Vec<String> = sizes.iter().map(u64::to_string).collect();
                format!("[{}]", sizes.join(","))
            })
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "  {:<20} {:<20} {:<12} {:>14}  {:<10} {}",
            variable.name,
            variable.causality.as_xml_value(),
            format!("{}{shape}", variable.kind.element_name()),
            variable.kind.start_as_strings().join(" "),
            variable.unit(md).unwrap_or(""),
            variable.description.as_deref().unwrap_or("")
        );
    }
    let problems = md.check();
    if !problems.is_empty() {
        let errors = problems.iter().filter(|p| p.is_error()).count();
        let _ = writeln!(
            out,
            "\nProblems ({} error{}, {} warning{})\n",
            errors,
            if errors == 1 { "" } else { "s" },
            problems.len() - errors,
            if problems.len() - errors == 1 {
                ""
            } else {
                "s"
            }
        );
        for problem in &problems {
            let mark = match problem.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            let _ = writeln!(out, "  {mark}: {problem}");
        }
    }
    if md.co_simulation.is_none() && md.model_exchange.is_none() {
        let _ = writeln!(
            out,
            "\nThe orchestrator runs FMI 3.0 Co-Simulation and Model Exchange; this FMU has \
             neither (Scheduled Execution is not run)."
        );
    }
    out
}
