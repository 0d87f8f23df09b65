//! Model Exchange conformance through the C ABI, for an FMU that declares `<ModelExchange>`: the
//! state machine of FMI 2.0.4 section 3.2.3 (every ME call refused before initialization, the
//! modes after it, `fmi2DoStep` refused on an ME instance), argument checks (a wrong `nx`,
//! NULL arrays, non-finite states) and a full life cycle whose derivatives agree with the
//! `der(...)` variables.

use std::ptr;

use fmi_import::{Instance, InstantiateOptions};
use fmi2_abi::*;

use super::Subject;

fn status(what: &str, got: fmi2Status, want: fmi2Status) -> Result<(), String> {
    if got == want {
        Ok(())
    } else {
        Err(format!(
            "{what}: returned {}, expected {}",
            got.name(),
            want.name()
        ))
    }
}

fn expect_error<T>(what: &str, result: Result<T, fmi_import::FmiError>) -> Result<(), String> {
    match result {
        Err(e) if e.status() == Some(fmi2Status::Error) => Ok(()),
        Err(e) => Err(format!("{what}: expected fmi2Error, got {e}")),
        Ok(_) => Err(format!("{what}: accepted")),
    }
}

/// The whole check; an FMU without `<ModelExchange>` is checked to refuse ME instances by
/// [`check_instantiate_refusals`](super::check_instantiate_refusals) instead, and passes here.
pub fn check_model_exchange(subject: &Subject) -> Result<(), String> {
    let md = subject.model_description();
    if md.model_exchange.is_none() {
        return Ok(());
    }
    let nx = md.model_structure.derivatives.len();
    let nz = md.number_of_event_indicators.unwrap_or(0) as usize;
    let functions = *subject
        .fmu
        .model_exchange_functions()
        .ok_or("<ModelExchange> is declared but its functions were not resolved")?;
    let mut instance = Instance::instantiate_model_exchange(
        &subject.fmu,
        "model-exchange",
        InstantiateOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    let mut x = vec![0.0; nx];
    let mut dx = vec![0.0; nx];
    let mut z = vec![0.0; nz];

    // Before initialization ends: no derivatives, no time, no states to set.
    expect_error(
        "fmi2GetDerivatives in instantiated",
        instance.get_derivatives(&mut dx),
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2GetDerivatives before fmi2ExitInitializationMode",
        instance.get_derivatives(&mut dx),
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    expect_error("fmi2SetTime in instantiated", instance.set_time(0.0))?;
    instance.reset().map_err(|e| e.to_string())?;

    // The life cycle: initialization ends in event mode.
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    instance
        .get_continuous_states(&mut x)
        .map_err(|e| e.to_string())?;
    instance
        .exit_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2SetContinuousStates in event mode",
        instance.set_continuous_states(&x),
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    instance
        .exit_initialization_mode()
        .map_err(|e| e.to_string())?;
    let info = instance.new_discrete_states().map_err(|e| e.to_string())?;
    if info.terminate_simulation {
        return Err("fmi2NewDiscreteStates asks to terminate at the start".into());
    }
    instance
        .enter_continuous_time_mode()
        .map_err(|e| e.to_string())?;
    instance.set_time(1e-3).map_err(|e| e.to_string())?;
    instance
        .get_continuous_states(&mut x)
        .map_err(|e| e.to_string())?;
    instance
        .set_continuous_states(&x)
        .map_err(|e| e.to_string())?;
    instance
        .get_derivatives(&mut dx)
        .map_err(|e| e.to_string())?;
    if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
        return Err(format!("derivative {i} is {} with fmi2OK", dx[i]));
    }
    instance
        .get_event_indicators(&mut z)
        .map_err(|e| e.to_string())?;
    let mut nominals = vec![0.0; nx];
    instance
        .get_nominals_of_continuous_states(&mut nominals)
        .map_err(|e| e.to_string())?;
    if let Some(i) = nominals.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(format!("nominal {i} is {}", nominals[i]));
    }
    // The der(...) variables are the derivatives.
    for (k, unknown) in md.model_structure.derivatives.iter().enumerate() {
        let variable = md
            .model_variables
            .get(unknown.index as usize - 1)
            .ok_or("a Derivatives index names no variable")?;
        let mut value = [f64::NAN];
        instance
            .get_real(&[variable.value_reference], &mut value)
            .map_err(|e| e.to_string())?;
        if value[0].to_bits() != dx[k].to_bits() {
            return Err(format!(
                "{} = {} but fmi2GetDerivatives gives {}",
                variable.name, value[0], dx[k]
            ));
        }
    }
    let completion = instance
        .completed_integrator_step(true)
        .map_err(|e| e.to_string())?;
    if completion.terminate_simulation {
        return Err("fmi2CompletedIntegratorStep asks to terminate".into());
    }

    // Arguments the safe API cannot pass.
    let do_step = subject.fmu.functions().fmi2DoStep;
    let (c, _) = instance.raw();
    let wrong_nx = nx + 1;
    let wide = vec![0.0; wrong_nx];
    // SAFETY: `wide` has wrong_nx readable values; the component is live.
    let s = unsafe { (functions.fmi2SetContinuousStates)(c, wide.as_ptr(), wrong_nx) };
    status("fmi2SetContinuousStates with nx + 1", s, fmi2Status::Error)?;
    instance.reset().map_err(|e| e.to_string())?;
    revive(&mut instance)?;
    let (c, _) = instance.raw();
    if nx > 0 {
        // SAFETY: NULL with nx > 0 is what the FMU must refuse; nothing is dereferenced.
        let s = unsafe { (functions.fmi2GetDerivatives)(c, ptr::null_mut(), nx) };
        status("fmi2GetDerivatives into NULL", s, fmi2Status::Error)?;
        instance.reset().map_err(|e| e.to_string())?;
        revive(&mut instance)?;
        let mut bad = x.clone();
        bad[0] = f64::NAN;
        expect_error(
            "fmi2SetContinuousStates with a NaN",
            instance.set_continuous_states(&bad),
        )?;
        instance.reset().map_err(|e| e.to_string())?;
        revive(&mut instance)?;
    }
    let (c, _) = instance.raw();
    // SAFETY: scalar arguments; the component is live.
    let s = unsafe { do_step(c, 0.0, 1e-3, fmi2True) };
    status(
        "fmi2DoStep on a Model Exchange instance",
        s,
        fmi2Status::Error,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    revive(&mut instance)?;
    instance.terminate().map_err(|e| e.to_string())?;
    Ok(())
}

/// Through initialization into continuous-time mode again.
fn revive(instance: &mut Instance) -> Result<(), String> {
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    instance
        .exit_initialization_mode()
        .map_err(|e| e.to_string())?;
    instance.new_discrete_states().map_err(|e| e.to_string())?;
    instance
        .enter_continuous_time_mode()
        .map_err(|e| e.to_string())
}
