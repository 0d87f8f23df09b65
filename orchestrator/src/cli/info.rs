//! `orchestrator info FMU`: what `fmpy info` shows (model info, default experiment, the inputs,
//! outputs and parameters).

use std::path::Path;

use model_description::Causality;

use crate::importer::Fmu;

use super::CliResult;

fn or_none(value: Option<&str>) -> &str {
    value.unwrap_or("None")
}

fn number(value: Option<f64>) -> String {
    value.map_or("None".to_string(), |v| v.to_string())
}

/// The platform folders under `binaries/`.
fn platforms(unpacked: &Path) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(unpacked.join("binaries"))
        .map(|dir| {
            dir.filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .filter_map(|e| e.file_name().to_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}

pub fn info(path: &Path) -> CliResult {
    let fmu = Fmu::open(path)?;
    let md = fmu.model_description();
    let cs = fmu.co_simulation();
    let mut kinds = vec!["Co-Simulation"];
    if md.has_model_exchange {
        kinds.insert(0, "Model Exchange");
    }
    println!("\nModel Info\n");
    println!("  {:<18} {}", "FMI Version", md.fmi_version);
    println!("  {:<18} {}", "FMI Type", kinds.join(", "));
    println!("  {:<18} {}", "Model Name", md.model_name);
    println!("  {:<18} {}", "Model Identifier", cs.model_identifier);
    println!(
        "  {:<18} {}",
        "Description",
        or_none(md.description.as_deref())
    );
    println!(
        "  {:<18} {}",
        "Platforms",
        platforms(fmu.unpack_dir()).join(", ")
    );
    println!(
        "  {:<18} {}",
        "Event Indicators",
        md.number_of_event_indicators.unwrap_or(0)
    );
    println!("  {:<18} {}", "Variables", md.model_variables.len());
    println!(
        "  {:<18} {}",
        "Generation Tool",
        or_none(md.generation_tool.as_deref())
    );
    println!(
        "  {:<18} {}",
        "Generation Date",
        or_none(md.generation_date_and_time.as_deref())
    );
    println!("  {:<18} {}", "GUID", md.guid);
    let experiment = md.default_experiment.clone().unwrap_or_default();
    println!("\nDefault Experiment\n");
    println!("  {:<18} {}", "Start Time", number(experiment.start_time));
    println!("  {:<18} {}", "Stop Time", number(experiment.stop_time));
    println!("  {:<18} {}", "Tolerance", number(experiment.tolerance));
    println!("  {:<18} {}", "Step Size", number(experiment.step_size));
    println!("\nCapabilities\n");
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
        println!("  {name:<40} {on}");
    }
    println!("\nVariables (input, output, parameter)\n");
    println!(
        "  {:<20} {:<12} {:>14}  {:<10} Description",
        "Name", "Causality", "Start Value", "Unit"
    );
    for v in md.model_variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Input | Causality::Output | Causality::Parameter
        )
    }) {
        println!(
            "  {:<20} {:<12} {:>14}  {:<10} {}",
            v.name,
            v.causality.as_xml_value(),
            v.start_as_string().unwrap_or_default(),
            v.unit(md).unwrap_or(""),
            v.description.as_deref().unwrap_or("")
        );
    }
    let problems = md.check();
    if !problems.is_empty() {
        println!("\nProblems ({})\n", problems.len());
        for p in problems {
            println!("  {p}");
        }
    }
    Ok(())
}
