//! The Jacobian assembler on the Reference FMUs (`<repo>/../shared/fmus/Reference-FMUs-0.0.41`):
//! VanDerPol provides `fmi2GetDirectionalDerivative`, so its directional derivatives, central
//! and forward differences are checked against the analytic Jacobian; Dahlquist does not, so
//! only the fallback applies; Feedthrough (Co-Simulation) has a direct input -> output path.
//! The FMI 3.0 VanDerPol, through an [`AnyInstance`] (its scalar view), gets its directional
//! derivatives from `fmi3GetDirectionalDerivative`.
//! Skipped, saying why, where the Reference FMUs are absent.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use fmi_import::jacobian::{KnownKind, UnknownKind};
use fmi_import::{
    AnyFmu, AnyInstance, CallTrace, CallTraceStyle, Fmu, FmuOptions, Instance, InstantiateOptions,
    JacobianAssembler, JacobianLayout, JacobianMethod,
};

fn reference_fmu(name: &str) -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/fmus/Reference-FMUs-0.0.41/fmi2")
        .join(format!("{name}.fmu"));
    if path.is_file() {
        Some(path)
    } else {
        eprintln!(
            "skipped: {} is not there (the Reference FMUs of ../shared)",
            path.display()
        );
        None
    }
}

/// An ME instance of `fmu` in continuous-time mode, with `parameters` set before initialization.
fn model_exchange_instance(fmu: &Fmu, parameters: &[(u32, f64)]) -> Instance {
    let mut instance =
        Instance::instantiate_model_exchange(fmu, "m", InstantiateOptions::default()).unwrap();
    instance.setup_experiment(None, 0.0, None).unwrap();
    for &(vr, value) in parameters {
        instance.set_real(&[vr], &[value]).unwrap();
    }
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let info = instance.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed);
    instance.enter_continuous_time_mode().unwrap();
    instance
}

fn assert_close(what: &str, got: &[f64], want: &[f64], relative: f64) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (k, (&g, &w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= relative * w.abs().max(1.0),
            "{what}[{k}]: got {g}, want {w} (all: {got:?} against {want:?})"
        );
    }
}

/// VanDerPol's Jacobian: rows der(x0), der(x1), the outputs x0, x1; columns x0, x1.
fn van_der_pol_jacobian(mu: f64, x0: f64, x1: f64) -> [f64; 8] {
    [
        0.0,
        1.0,
        -2.0 * mu * x0 * x1 - 1.0,
        mu * (1.0 - x0 * x0),
        1.0,
        0.0,
        0.0,
        1.0,
    ]
}

#[test]
fn van_der_pol_directional_derivatives_and_differences_match_the_analytic_jacobian() {
    let Some(path) = reference_fmu("VanDerPol") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let md = fmu.model_description();
    let mu = 3.0;
    let mut instance = model_exchange_instance(&fmu, &[(5, mu)]);
    let (x0, x1) = (1.3, -0.7);
    instance.set_time(0.5).unwrap();
    instance.set_continuous_states(&[x0, x1]).unwrap();
    // Rows der(x0), der(x1), outputs x0, x1 (which are the states); columns x0, x1.
    let layout = JacobianLayout::model_exchange(md, &[1, 3], &[]).unwrap();
    assert!(layout.provides_directional_derivative);
    assert_eq!(layout.states, 2);
    assert!(matches!(
        layout.knowns[1].kind,
        KnownKind::State { index: 1 }
    ));
    assert!(matches!(
        layout.unknowns[2].kind,
        UnknownKind::StateOutput { index: 0 }
    ));
    // der(x0) = x1 depends on x1 only (declared), der(x1) on both.
    assert_eq!(
        layout.pattern,
        [false, true, true, true, true, false, false, true]
    );
    let analytic = van_der_pol_jacobian(mu, x0, x1);
    let mut jacobian = [f64::NAN; 8];
    for (method, tolerance) in [
        (JacobianMethod::DirectionalDerivatives, 1e-12),
        (JacobianMethod::CentralDifference, 1e-8),
        (JacobianMethod::ForwardDifference, 1e-6),
    ] {
        let mut assembler = JacobianAssembler::new(layout.clone(), method);
        // der(x0) only sees x1 and der(x1) sees both: two groups, no saving.
        assert_eq!(assembler.group_count(), 2);
        assembler.evaluate(&mut instance, &mut jacobian).unwrap();
        assert_close(&format!("{method:?}"), &jacobian, &analytic, tolerance);
        // The perturbations are undone.
        let mut states = [0.0; 2];
        instance.get_continuous_states(&mut states).unwrap();
        assert_eq!(states, [x0, x1], "{method:?}");
    }
    instance.terminate().unwrap();
}

#[test]
fn dahlquist_needs_the_fallback_and_gets_minus_k() {
    let Some(path) = reference_fmu("Dahlquist") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let md = fmu.model_description();
    let k = 1e7;
    let mut instance = model_exchange_instance(&fmu, &[(3, k)]);
    instance.set_continuous_states(&[0.25]).unwrap();
    let layout = JacobianLayout::model_exchange(md, &[], &[]).unwrap();
    assert!(!layout.provides_directional_derivative);
    let method = JacobianMethod::preferred(&layout, JacobianMethod::ForwardDifference);
    assert_eq!(method, JacobianMethod::ForwardDifference);
    let mut assembler = JacobianAssembler::new(layout.clone(), method);
    let mut jacobian = [0.0];
    assembler.evaluate(&mut instance, &mut jacobian).unwrap();
    assert_close("forward", &jacobian, &[-k], 1e-7);
    // Directional derivatives on an FMU without them are refused, naming the flag.
    let mut refused = JacobianAssembler::new(layout, JacobianMethod::DirectionalDerivatives);
    let error = refused
        .evaluate(&mut instance, &mut jacobian)
        .unwrap_err()
        .to_string();
    assert!(error.contains("providesDirectionalDerivative"), "{error}");
}

#[test]
fn feedthrough_output_with_respect_to_input_under_co_simulation() {
    let Some(path) = reference_fmu("Feedthrough") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let md = fmu.model_description();
    let mut instance = Instance::instantiate(&fmu, "f", false, false).unwrap();
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance.set_real(&[7], &[0.75]).unwrap();
    // Float64_continuous_output (8) = Float64_continuous_input (7); the discrete output (10)
    // follows the discrete input (9) only: a sparse pattern, one group for two columns.
    let layout = JacobianLayout::co_simulation(md, &[8, 10], &[7, 9]).unwrap();
    assert_eq!(layout.pattern, [true, false, false, true]);
    let mut assembler = JacobianAssembler::new(layout, JacobianMethod::CentralDifference);
    assert_eq!(assembler.group_count(), 1);
    let mut jacobian = [f64::NAN; 4];
    assembler.evaluate(&mut instance, &mut jacobian).unwrap();
    assert_close("central", &jacobian, &[1.0, 0.0, 0.0, 1.0], 1e-9);
    assert_eq!(assembler.evaluations(), 2);
    let mut input = [0.0];
    instance.get_real(&[7], &mut input).unwrap();
    assert_eq!(input, [0.75]);
    instance.terminate().unwrap();
}

/// The FMI 3.0 VanDerPol through [`AnyInstance`]: its scalar view's layout declares
/// directional derivatives (the FMU does, and every variable is a Float64), the assembler's
/// directional evaluation calls `fmi3GetDirectionalDerivative` (seen in the call trace) and
/// gives the analytic Jacobian, the differences agree and call nothing of the kind.
#[test]
fn fmi3_van_der_pol_directional_derivatives_come_from_fmi3_get_directional_derivative() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/fmus/Reference-FMUs-0.0.41/fmi3/VanDerPol.fmu");
    if !path.is_file() {
        eprintln!(
            "skipped: {} is not there (the Reference FMUs of ../shared)",
            path.display()
        );
        return;
    }
    let fmu = AnyFmu::open_with(&path, FmuOptions::default()).unwrap();
    let md = fmu.model_description().clone();
    let vr = |name: &str| md.variable_by_name(name).unwrap().value_reference;
    let lines = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = Arc::clone(&lines);
    let options = InstantiateOptions {
        call_trace: Some(CallTrace::new(CallTraceStyle::default(), move |_, line| {
            sink.lock().unwrap().push(line.to_owned());
        })),
        ..InstantiateOptions::default()
    };
    let mut instance = AnyInstance::instantiate_model_exchange(&fmu, "m", options).unwrap();
    let mu = 3.0;
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.set_real(&[vr("mu")], &[mu]).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let info = instance.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed);
    instance.enter_continuous_time_mode().unwrap();
    let (x0, x1) = (1.3, -0.7);
    instance.set_time(0.5).unwrap();
    instance.set_continuous_states(&[x0, x1]).unwrap();
    let layout = JacobianLayout::model_exchange(&md, &[vr("x0"), vr("x1")], &[]).unwrap();
    assert!(layout.provides_directional_derivative);
    assert_eq!(layout.states, 2);
    assert_eq!(
        layout.pattern,
        [false, true, true, true, true, false, false, true]
    );
    let analytic = van_der_pol_jacobian(mu, x0, x1);
    let called = |lines: &Mutex<Vec<String>>| {
        lines
            .lock()
            .unwrap()
            .iter()
            .filter(|line| line.contains("fmi3GetDirectionalDerivative"))
            .count()
    };
    let mut jacobian = [f64::NAN; 8];
    for (method, tolerance, calls) in [
        (JacobianMethod::DirectionalDerivatives, 1e-12, 2),
        (JacobianMethod::CentralDifference, 1e-8, 0),
        (JacobianMethod::ForwardDifference, 1e-6, 0),
    ] {
        let before = called(&lines);
        let mut assembler = JacobianAssembler::new(layout.clone(), method);
        assert_eq!(assembler.group_count(), 2);
        assembler.evaluate(&mut instance, &mut jacobian).unwrap();
        assert_close(&format!("{method:?}"), &jacobian, &analytic, tolerance);
        // One call per column group, and only by the directional method.
        assert_eq!(called(&lines) - before, calls, "{method:?}");
        let mut states = [0.0; 2];
        instance.get_continuous_states(&mut states).unwrap();
        assert_eq!(states, [x0, x1], "{method:?}");
    }
    instance.terminate().unwrap();
}

/// The scalar view declares directional derivatives only where every variable a Jacobian can
/// name is a Float64 (its `fmi3GetDirectionalDerivative` passes Float64 only): the FMI 3.0
/// VanDerPol's description declares them for both interfaces, the same description with its
/// state `x0` a Float32 for neither (its Jacobian is then taken by differences).
#[test]
fn fmi3_view_declares_directional_derivatives_for_float64_jacobians_only() {
    use std::io::Read;
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/fmus/Reference-FMUs-0.0.41/fmi3/VanDerPol.fmu");
    if !path.is_file() {
        eprintln!(
            "skipped: {} is not there (the Reference FMUs of ../shared)",
            path.display()
        );
        return;
    }
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut xml = String::new();
    archive
        .by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let declared = |xml: &str| {
        let md = model_description::fmi3::ModelDescription::from_xml(xml).unwrap();
        let view = fmi_import::fmi3::ScalarView::new(&md).unwrap();
        let md = view.model_description();
        (
            md.model_exchange
                .as_ref()
                .unwrap()
                .provides_directional_derivative,
            md.co_simulation
                .as_ref()
                .unwrap()
                .provides_directional_derivative,
        )
    };
    assert_eq!(declared(&xml), (true, true));
    let float32 = xml.replace(r#"<Float64 name="x0""#, r#"<Float32 name="x0""#);
    assert_ne!(float32, xml);
    assert_eq!(declared(&float32), (false, false));
}
