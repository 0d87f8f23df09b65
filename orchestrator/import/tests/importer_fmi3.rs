//! The FMI 3.0 importer on the Reference FMUs of `<repo>/../shared` (skipped, saying why, when
//! they are absent): opening, refusing Scheduled Execution, every type through the scalar view,
//! arrays, Co-Simulation steps and Model Exchange calls.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use fmi_import::fmi3::{Fmu3, Instance3, Interface, ScalarInstance};
use fmi_import::{AnyFmu, AnyInstance, FmuOptions, InstantiateOptions, StepEnd};

fn reference(name: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/fmus/Reference-FMUs-0.0.41/fmi3")
        .join(format!("{name}.fmu"));
    if path.is_file() {
        Some(path)
    } else {
        println!(
            "skipped: {} is absent (the FMI 3.0 Reference FMUs live in ../shared)",
            path.display()
        );
        None
    }
}

fn open(name: &str) -> Option<Fmu3> {
    let path = reference(name)?;
    Some(Fmu3::open_with(&path, FmuOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}")))
}

fn vr(fmu: &Fmu3, name: &str) -> u32 {
    fmu.view()
        .model_description()
        .variable_by_name(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .value_reference
}

#[test]
fn clocks_is_refused_as_scheduled_execution() {
    let Some(path) = reference("Clocks") else {
        return;
    };
    let error = AnyFmu::open_with(&path, FmuOptions::default())
        .unwrap_err()
        .to_string();
    assert!(error.contains("Scheduled Execution"), "{error}");
    assert!(error.contains("Clocks.fmu"), "{error}");
}

#[test]
fn bouncing_ball_steps_like_fmusim() {
    let Some(fmu) = open("BouncingBall") else {
        return;
    };
    let mut ball =
        ScalarInstance::instantiate_co_simulation(&fmu, "ball", InstantiateOptions::default())
            .unwrap();
    ball.setup_experiment(None, 0.0, Some(3.0)).unwrap();
    ball.enter_initialization_mode().unwrap();
    ball.exit_initialization_mode().unwrap();
    let vrs = [vr(&fmu, "h"), vr(&fmu, "v")];
    let mut y = [0.0; 2];
    ball.get_real(&vrs, &mut y).unwrap();
    assert_eq!(y, [1.0, 0.0]);
    ball.do_step(0.0, 0.01, true).unwrap();
    ball.get_real(&vrs, &mut y).unwrap();
    // fmusim 0.8: 0.01,0.99955855,-0.0981
    assert_eq!(y, [0.99955855, -0.0981]);
    ball.terminate().unwrap();
}

#[test]
fn every_type_passes_through_feedthrough() {
    let Some(fmu) = open("Feedthrough") else {
        return;
    };
    let mut instance =
        ScalarInstance::instantiate_co_simulation(&fmu, "ft", InstantiateOptions::default())
            .unwrap();
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let input = |name: &str| vr(&fmu, &format!("{name}_input"));
    let output = |name: &str| vr(&fmu, &format!("{name}_output"));
    instance
        .set_real(
            &[
                vr(&fmu, "Float32_continuous_input"),
                vr(&fmu, "Float64_continuous_input"),
            ],
            &[0.5, -2.25],
        )
        .unwrap();
    let ints = [
        "Int8",
        "UInt8",
        "Int16",
        "UInt16",
        "Int32",
        "UInt32",
        "Int64",
        "UInt64",
        "Enumeration",
    ];
    let values = [
        -7,
        200,
        -30000,
        60000,
        -2_000_000_000,
        2_000_000_000,
        123_456,
        654_321,
        2,
    ];
    let in_vrs: Vec<u32> = ints.iter().map(|n| input(n)).collect();
    instance.set_integer(&in_vrs, &values).unwrap();
    instance.set_boolean(&[input("Boolean")], &[true]).unwrap();
    instance
        .set_string(&[input("String"), input("Binary")], &["héllo", "00ff10"])
        .unwrap();
    instance.do_step(0.0, 0.1, true).unwrap();
    let mut reals = [0.0; 2];
    instance
        .get_real(
            &[
                vr(&fmu, "Float32_continuous_output"),
                vr(&fmu, "Float64_continuous_output"),
            ],
            &mut reals,
        )
        .unwrap();
    assert_eq!(reals, [0.5, -2.25]);
    let out_vrs: Vec<u32> = ints.iter().map(|n| output(n)).collect();
    let mut got = [0; 9];
    instance.get_integer(&out_vrs, &mut got).unwrap();
    assert_eq!(got, values);
    let mut flag = [false];
    instance
        .get_boolean(&[output("Boolean")], &mut flag)
        .unwrap();
    assert_eq!(flag, [true]);
    let mut texts = [String::new(), String::new()];
    instance
        .get_string(&[output("String"), output("Binary")], &mut texts)
        .unwrap();
    assert_eq!(texts, ["héllo", "00FF10"]);
    // Out of range for the type: refused before the FMU is called.
    let error = instance
        .set_integer(&[input("Int8")], &[300])
        .unwrap_err()
        .to_string();
    assert!(error.contains("does not fit a Int8"), "{error}");
    let error = instance
        .set_integer(&[input("UInt64")], &[-1])
        .unwrap_err()
        .to_string();
    assert!(error.contains("does not fit a UInt64"), "{error}");
    let error = instance
        .set_string(&[input("Binary")], &["xyz"])
        .unwrap_err()
        .to_string();
    assert!(error.contains("hexadecimal"), "{error}");
    // A type mismatch and an unknown value reference are refused too.
    assert!(instance.get_real(&[output("Int8")], &mut [0.0]).is_err());
    assert!(instance.get_real(&[100_000], &mut [0.0]).is_err());
    instance.terminate().unwrap();
}

#[test]
fn arrays_are_read_and_set_element_by_element() {
    let Some(fmu) = open("StateSpace") else {
        return;
    };
    let mut instance =
        ScalarInstance::instantiate_co_simulation(&fmu, "ss", InstantiateOptions::default())
            .unwrap();
    instance.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let y: Vec<u32> = (1..=3).map(|i| vr(&fmu, &format!("y[{i}]"))).collect();
    let mut values = [0.0; 3];
    instance.get_real(&y, &mut values).unwrap();
    // fmusim 0.8: 0,1 2 3 (y = C x + D u with x0 = 0, u = 1 2 3, C = D = I)
    assert_eq!(values, [1.0, 2.0, 3.0]);
    // Setting one element keeps the others.
    instance.set_real(&[vr(&fmu, "u[2]")], &[20.0]).unwrap();
    instance.get_real(&[y[2], y[0], y[1]], &mut values).unwrap();
    assert_eq!(values, [3.0, 1.0, 20.0]);
}

#[test]
fn model_exchange_reports_its_states_and_indicators() {
    let Some(fmu) = open("BouncingBall") else {
        return;
    };
    assert!(fmu.supports(Interface::ModelExchange));
    let mut ball =
        Instance3::instantiate_model_exchange(&fmu, "ball", InstantiateOptions::default()).unwrap();
    assert_eq!(ball.number_of_continuous_states().unwrap(), 2);
    assert_eq!(ball.number_of_event_indicators().unwrap(), 1);
    ball.setup_experiment(None, 0.0, None).unwrap();
    ball.enter_initialization_mode().unwrap();
    ball.exit_initialization_mode().unwrap();
    let info = ball.update_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && !info.terminate_simulation);
    ball.enter_continuous_time_mode().unwrap();
    let mut x = [0.0; 2];
    ball.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [1.0, 0.0]);
    let mut dx = [0.0; 2];
    ball.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [0.0, -9.81]);
    let mut z = [0.0];
    ball.get_event_indicators(&mut z).unwrap();
    assert_eq!(z, [1.0]);
    // A Co-Simulation call on a Model Exchange instance is refused without calling the FMU.
    assert!(ball.do_step(0.0, 0.1, true).is_err());
}

#[test]
fn stair_asks_to_terminate() {
    let Some(path) = reference("Stair") else {
        return;
    };
    let fmu = AnyFmu::open_with(&path, FmuOptions::default()).unwrap();
    let mut stair =
        AnyInstance::instantiate_co_simulation(&fmu, "stair", InstantiateOptions::default())
            .unwrap();
    stair.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    stair.enter_initialization_mode().unwrap();
    stair.exit_initialization_mode().unwrap();
    let mut ended = None;
    for k in 0..50 {
        let t = f64::from(k) * 0.2;
        match stair.do_step_fmi3(t, 0.2).unwrap().unwrap() {
            StepEnd::Completed => {}
            StepEnd::Terminated { time } => {
                ended = Some(time);
                break;
            }
        }
    }
    // fmusim 0.8 ends the Stair run at t = 9 (with a row there): the step to 9 counts, the
    // next one ends the run.
    let ended = ended.expect("Stair never asked to terminate");
    assert!((ended - 9.0).abs() < 1e-9, "{ended}");
}

/// A copy of a Reference FMU at `to` with its modelDescription.xml edited.
fn edited_copy(fmu: &Path, to: &Path, edit: impl Fn(&str) -> String) {
    use std::io::{Read, Write};
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut writer = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).unwrap();
        let name = entry.name().to_owned();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            bytes = edit(&String::from_utf8(bytes).unwrap()).into_bytes();
        }
        let options = zip::write::SimpleFileOptions::default();
        if entry.is_dir() {
            writer.add_directory(name, options).unwrap();
        } else {
            writer.start_file(name, options).unwrap();
            writer.write_all(&bytes).unwrap();
        }
    }
    writer.finish().unwrap();
}

/// What an FMU must not make the importer do: allocate for arrays of 2^40 elements, load a
/// library from outside `binaries/` - refused with a message, with and without the check.
#[test]
fn hostile_fmi3_model_descriptions_are_refused_before_anything_is_loaded() {
    let Some(path) = reference("StateSpace") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let huge = dir.path().join("huge.fmu");
    edited_copy(&path, &huge, |xml| {
        xml.replace(
            r#"<UInt64 name="n" valueReference="2" description="Number of states" causality="structuralParameter" variability="tunable" start="3""#,
            r#"<UInt64 name="n" valueReference="2" description="Number of states" causality="structuralParameter" variability="tunable" start="1099511627776""#,
        )
    });
    for check in [true, false] {
        let options = FmuOptions {
            check_model_description: check,
        };
        let error = AnyFmu::open_with(&huge, options).unwrap_err().to_string();
        assert!(error.contains("more than"), "{check}: {error}");
    }
    let evil = dir.path().join("evil.fmu");
    edited_copy(&path, &evil, |xml| {
        xml.replace(
            r#"modelIdentifier="StateSpace""#,
            r#"modelIdentifier="../../evil""#,
        )
    });
    let error = AnyFmu::open_with(&evil, FmuOptions::default())
        .unwrap_err()
        .to_string();
    assert!(error.contains("is not a C identifier"), "{error}");
    let error = AnyFmu::open_with(
        &evil,
        FmuOptions {
            check_model_description: false,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("../../evil"), "{error}");
}
