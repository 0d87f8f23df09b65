//! FMI 3.0 conformance checks through the C ABI: the `fmi3*` functions of one of our shared
//! libraries, loaded with libloading and driven as a host would, then misused as hosts do (the
//! wrong state, NULL pointers, unknown value references, NaN, the wrong `nValues`, a forged
//! serialized state, an FMI 2.0 instance passed to an FMI 3.0 function). Each misuse must answer
//! `fmi3Error` with a logged message, and the instance must run again after `fmi3Reset`.
//!
//! The value references come from the FMI 3.0 model description the export layer generates, so
//! the checks address the FMU by name, as a user does.

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Mutex;

use fmi3_abi::*;
use model_description::fmi3::ModelDescription;

use crate::Spec;

/// The messages every instance of these checks logged, with their status (the checks run one
/// library at a time per test binary; the lock keeps them apart).
static MESSAGES: Mutex<Vec<(i32, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    _environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    let text = if message.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes a NUL-terminated string valid for the call.
        unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned()
    };
    if let Ok(mut messages) = MESSAGES.lock() {
        messages.push((status.0, text));
    }
}

fn take_messages() -> Vec<(i32, String)> {
    MESSAGES
        .lock()
        .map(|mut m| std::mem::take(&mut *m))
        .unwrap_or_default()
}

/// The FMI 3.0 functions the checks call, resolved from the library.
struct Functions {
    instantiate_cs: fmi3InstantiateCoSimulationTYPE,
    instantiate_me: fmi3InstantiateModelExchangeTYPE,
    free: fmi3FreeInstanceTYPE,
    enter_init: fmi3EnterInitializationModeTYPE,
    exit_init: fmi3ExitInitializationModeTYPE,
    enter_configuration: fmi3EnterConfigurationModeTYPE,
    enter_event_mode: fmi3EnterEventModeTYPE,
    enter_continuous_time_mode: fmi3EnterContinuousTimeModeTYPE,
    terminate: fmi3TerminateTYPE,
    reset: fmi3ResetTYPE,
    get_float64: fmi3GetFloat64TYPE,
    set_float64: fmi3SetFloat64TYPE,
    get_float32: fmi3GetFloat32TYPE,
    do_step: fmi3DoStepTYPE,
    get_state: fmi3GetFMUStateTYPE,
    set_state: fmi3SetFMUStateTYPE,
    free_state: fmi3FreeFMUStateTYPE,
    state_size: fmi3SerializedFMUStateSizeTYPE,
    serialize: fmi3SerializeFMUStateTYPE,
    deserialize: fmi3DeserializeFMUStateTYPE,
    n_dependencies: fmi3GetNumberOfVariableDependenciesTYPE,
    dependencies: fmi3GetVariableDependenciesTYPE,
    n_states: fmi3GetNumberOfContinuousStatesTYPE,
    get_states: fmi3GetContinuousStatesTYPE,
    set_states: fmi3SetContinuousStatesTYPE,
    get_derivatives: fmi3GetContinuousStateDerivativesTYPE,
    directional: fmi3GetDirectionalDerivativeTYPE,
    fmi2_instantiate: fmi2_abi::fmi2InstantiateTYPE,
    fmi2_free: fmi2_abi::fmi2FreeInstanceTYPE,
}

/// A library under FMI 3.0 test, with its generated model description.
pub struct Fmi3Subject {
    _library: libloading::Library,
    functions: Functions,
    md: ModelDescription,
}

fn symbol<T: Copy>(library: &libloading::Library, name: &str) -> Result<T, String> {
    // SAFETY: every name is an fmi3* function of the standard whose type `T` is the standard's
    // typedef (fmi3-abi); the library outlives the copied pointer (both live in Fmi3Subject).
    unsafe { library.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|e| format!("{name}: {e}"))
}

impl Fmi3Subject {
    /// Loads `lib<library>.so` of the current cargo profile (see [`crate::built_library`]).
    pub fn from_cargo_build(library: &str, md: ModelDescription) -> Result<Self, String> {
        let path = crate::built_library(&format!("lib{library}.so"))?;
        // SAFETY: our own cdylib, whose initializers do nothing.
        let lib = unsafe { libloading::Library::new(&path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        for name in fmi3_abi::COMMON_FUNCTION_NAMES
            .iter()
            .chain(&fmi3_abi::CO_SIMULATION_FUNCTION_NAMES)
            .chain(&fmi3_abi::MODEL_EXCHANGE_FUNCTION_NAMES)
            .chain(&fmi3_abi::SCHEDULED_EXECUTION_FUNCTION_NAMES)
        {
            symbol::<unsafe extern "C" fn()>(&lib, name)?;
        }
        let functions = Functions {
            instantiate_cs: symbol(&lib, "fmi3InstantiateCoSimulation")?,
            instantiate_me: symbol(&lib, "fmi3InstantiateModelExchange")?,
            free: symbol(&lib, "fmi3FreeInstance")?,
            enter_init: symbol(&lib, "fmi3EnterInitializationMode")?,
            exit_init: symbol(&lib, "fmi3ExitInitializationMode")?,
            enter_configuration: symbol(&lib, "fmi3EnterConfigurationMode")?,
            enter_event_mode: symbol(&lib, "fmi3EnterEventMode")?,
            enter_continuous_time_mode: symbol(&lib, "fmi3EnterContinuousTimeMode")?,
            terminate: symbol(&lib, "fmi3Terminate")?,
            reset: symbol(&lib, "fmi3Reset")?,
            get_float64: symbol(&lib, "fmi3GetFloat64")?,
            set_float64: symbol(&lib, "fmi3SetFloat64")?,
            get_float32: symbol(&lib, "fmi3GetFloat32")?,
            do_step: symbol(&lib, "fmi3DoStep")?,
            get_state: symbol(&lib, "fmi3GetFMUState")?,
            set_state: symbol(&lib, "fmi3SetFMUState")?,
            free_state: symbol(&lib, "fmi3FreeFMUState")?,
            state_size: symbol(&lib, "fmi3SerializedFMUStateSize")?,
            serialize: symbol(&lib, "fmi3SerializeFMUState")?,
            deserialize: symbol(&lib, "fmi3DeserializeFMUState")?,
            n_dependencies: symbol(&lib, "fmi3GetNumberOfVariableDependencies")?,
            dependencies: symbol(&lib, "fmi3GetVariableDependencies")?,
            n_states: symbol(&lib, "fmi3GetNumberOfContinuousStates")?,
            get_states: symbol(&lib, "fmi3GetContinuousStates")?,
            set_states: symbol(&lib, "fmi3SetContinuousStates")?,
            get_derivatives: symbol(&lib, "fmi3GetContinuousStateDerivatives")?,
            directional: symbol(&lib, "fmi3GetDirectionalDerivative")?,
            fmi2_instantiate: symbol(&lib, "fmi2Instantiate")?,
            fmi2_free: symbol(&lib, "fmi2FreeInstance")?,
        };
        Ok(Self {
            _library: lib,
            functions,
            md,
        })
    }

    fn vr(&self, name: &str) -> Result<u32, String> {
        self.md
            .variable_by_name(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("no variable {name}"))
    }

    fn token(&self) -> CString {
        CString::new(self.md.instantiation_token.clone()).unwrap_or_default()
    }

    /// A Co-Simulation instance (`event_mode_used` as given), or NULL.
    fn instantiate_cs(&self, name: &CStr, token: &CStr, event_mode_used: bool) -> fmi3Instance {
        // SAFETY: valid strings for the call; no intermediate variables; our logger.
        unsafe {
            (self.functions.instantiate_cs)(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                fmi3False,
                fmi3False,
                u8::from(event_mode_used),
                fmi3False,
                ptr::null(),
                0,
                ptr::null_mut(),
                Some(log_message),
                None,
            )
        }
    }

    fn instantiate_me(&self, name: &CStr) -> fmi3Instance {
        let token = self.token();
        // SAFETY: valid strings for the call; our logger.
        unsafe {
            (self.functions.instantiate_me)(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                fmi3False,
                fmi3False,
                ptr::null_mut(),
                Some(log_message),
            )
        }
    }

    fn get(&self, c: fmi3Instance, vr: u32) -> (fmi3Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: one value reference, one writable value.
        let status = unsafe { (self.functions.get_float64)(c, &vr, 1, &mut value, 1) };
        (status, value)
    }

    fn set(&self, c: fmi3Instance, vr: u32, value: f64) -> fmi3Status {
        // SAFETY: one value reference, one value.
        unsafe { (self.functions.set_float64)(c, &vr, 1, &value, 1) }
    }

    fn initialize(&self, c: fmi3Instance) -> Result<(), String> {
        // SAFETY: a live instance of this library.
        let status = unsafe {
            let s = (self.functions.enter_init)(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
            if s != fmi3Status::OK {
                s
            } else {
                (self.functions.exit_init)(c)
            }
        };
        expect_ok(status, "initialization")
    }

    /// `fmi3DoStep(t, h)` with every out-pointer given: the status and the four outputs.
    fn step(&self, c: fmi3Instance, t: f64, h: f64) -> (fmi3Status, [bool; 3], f64) {
        let (mut event, mut terminate, mut early, mut last) = (2u8, 2u8, 2u8, f64::NAN);
        // SAFETY: a live instance; four writable out-values.
        let status = unsafe {
            (self.functions.do_step)(
                c,
                t,
                h,
                fmi3True,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (status, [event != 0, terminate != 0, early != 0], last)
    }

    fn free(&self, c: fmi3Instance) {
        // SAFETY: a live instance of this library (or NULL), freed once.
        unsafe { (self.functions.free)(c) }
    }

    fn reset(&self, c: fmi3Instance) -> fmi3Status {
        // SAFETY: a live instance of this library.
        unsafe { (self.functions.reset)(c) }
    }
}

fn expect_ok(status: fmi3Status, what: &str) -> Result<(), String> {
    if status == fmi3Status::OK {
        Ok(())
    } else {
        Err(format!("{what}: {} instead of fmi3OK", status.name()))
    }
}

/// `what` must have answered `fmi3Error` and logged an error message naming `expected`.
fn expect_error(status: fmi3Status, what: &str, expected: &str) -> Result<(), String> {
    if status != fmi3Status::Error {
        return Err(format!("{what}: {} instead of fmi3Error", status.name()));
    }
    let messages = take_messages();
    if !messages
        .iter()
        .any(|(s, m)| *s == fmi3Status::Error.0 && m.contains(expected))
    {
        return Err(format!(
            "{what}: no error message containing \"{expected}\" (logged: {messages:?})"
        ));
    }
    Ok(())
}

/// Instantiation: a wrong token, a NULL or empty name, `eventModeUsed` are refused (NULL, with a
/// logged reason); Model Exchange exactly when the model description has it.
pub fn check_instantiation(s: &Fmi3Subject) -> Result<(), String> {
    take_messages();
    let name = c"conformance";
    let c = s.instantiate_cs(name, c"{00000000-0000-0000-0000-000000000000}", false);
    if !c.is_null() {
        s.free(c);
        return Err("a wrong instantiation token was accepted".into());
    }
    expect_error(fmi3Status::Error, "wrong token", "does not match")?;
    let c = s.instantiate_cs(c"", &s.token(), false);
    if !c.is_null() {
        s.free(c);
        return Err("an empty instance name was accepted".into());
    }
    expect_error(fmi3Status::Error, "empty name", "instanceName")?;
    let c = s.instantiate_cs(name, &s.token(), true);
    if !c.is_null() {
        s.free(c);
        return Err("eventModeUsed = true was accepted (hasEventMode is false)".into());
    }
    expect_error(fmi3Status::Error, "eventModeUsed", "hasEventMode")?;
    let me = s.instantiate_me(name);
    let declared = s.md.model_exchange.is_some();
    if me.is_null() == declared {
        s.free(me);
        return Err(format!(
            "fmi3InstantiateModelExchange gave {} for an FMU that {} Model Exchange",
            if me.is_null() { "NULL" } else { "an instance" },
            if declared {
                "declares"
            } else {
                "does not declare"
            }
        ));
    }
    s.free(me);
    take_messages();
    Ok(())
}

/// Misuse of a Co-Simulation instance, each refused with `fmi3Error` and a message, and the run
/// after `fmi3Reset` as a clean one; a NULL or foreign instance pointer is refused.
pub fn check_misuse(s: &Fmi3Subject, spec: &Spec, fmi2_guid: &str) -> Result<(), String> {
    let f = &s.functions;
    take_messages();
    let guid = CString::new(fmi2_guid).map_err(|e| e.to_string())?;
    let callbacks = fmi2_abi::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks for the call (the library's own FMI 2.0 GUID).
    let fmi2_instance = unsafe {
        (s.functions.fmi2_instantiate)(
            c"fmi2".as_ptr(),
            fmi2_abi::fmi2Type::CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    if fmi2_instance.is_null() {
        return Err("fmi2Instantiate with the FMI 2.0 GUID failed".into());
    }
    let c = s.instantiate_cs(c"misuse", &s.token(), false);
    if c.is_null() {
        return Err(format!("instantiation failed: {:?}", take_messages()));
    }
    let (input, output) = (s.vr(spec.input)?, s.vr(spec.output)?);
    let outcome = (|| {
        // NULL and foreign instances: fmi3Error, nothing else happens.
        expect_error_silent(s.get(ptr::null_mut(), output).0, "GetFloat64(NULL)")?;
        expect_error_silent(
            s.get(fmi2_instance, output).0,
            "GetFloat64(an FMI 2.0 instance)",
        )?;
        // The wrong state: a get before initialization, a step before initialization.
        expect_error(
            s.get(c, output).0,
            "GetFloat64 in instantiated",
            "not allowed",
        )?;
        expect_ok(s.reset(c), "reset after a refused call")?;
        expect_error(
            s.step(c, 0.0, 0.01).0,
            "DoStep in instantiated",
            "not allowed",
        )?;
        expect_ok(s.reset(c), "reset")?;
        // SAFETY: a live instance.
        let status = unsafe { (f.enter_configuration)(c) };
        expect_error(status, "EnterConfigurationMode", "structural parameters")?;
        expect_ok(s.reset(c), "reset")?;
        // Unknown value references, NaN, NULL arrays, the wrong nValues.
        expect_error(
            s.set(c, 1_000_000, 1.0),
            "SetFloat64(unknown vr)",
            "unknown",
        )?;
        expect_ok(s.reset(c), "reset")?;
        expect_error(s.set(c, input, f64::NAN), "SetFloat64(NaN)", "NaN")?;
        expect_ok(s.reset(c), "reset")?;
        // SAFETY: a NULL value array with one value reference announced: refused, not read.
        let status = unsafe { (f.set_float64)(c, &input, 1, ptr::null(), 1) };
        expect_error(status, "SetFloat64(values NULL)", "NULL")?;
        expect_ok(s.reset(c), "reset")?;
        let two = [0.1, 0.2];
        // SAFETY: two readable values; nValues says 2 for one value reference.
        let status = unsafe { (f.set_float64)(c, &input, 1, two.as_ptr(), 2) };
        expect_error(status, "SetFloat64(nValues 2 for 1)", "nValues")?;
        expect_ok(s.reset(c), "reset")?;
        let mut value = 0.0f32;
        // SAFETY: one value reference, one writable value.
        let status = unsafe { (f.get_float32)(c, &output, 1, &mut value, 1) };
        expect_error(status, "GetFloat32 (no Float32 variables)", "Float32")?;
        expect_ok(s.reset(c), "reset")?;
        // A clean run after all that: initialization, then steps that move the output.
        expect_ok(s.set(c, input, spec.input_value), "SetFloat64(input)")?;
        s.initialize(c)?;
        let (_, before) = s.get(c, output);
        // SAFETY: a live instance in step mode.
        let status = unsafe { (f.enter_event_mode)(c) };
        expect_error(status, "EnterEventMode in Co-Simulation", "hasEventMode")?;
        expect_ok(s.reset(c), "reset")?;
        expect_ok(s.set(c, input, spec.input_value), "SetFloat64(input)")?;
        s.initialize(c)?;
        // NULL out-pointers of fmi3DoStep are refused before the step.
        let (mut a, mut b, mut d) = (0u8, 0u8, 0.0);
        // SAFETY: earlyReturn is NULL: refused before anything is written.
        let status = unsafe {
            (f.do_step)(
                c,
                0.0,
                0.01,
                fmi3True,
                &mut a,
                &mut b,
                ptr::null_mut(),
                &mut d,
            )
        };
        expect_error(status, "DoStep(earlyReturn NULL)", "earlyReturn")?;
        expect_ok(s.reset(c), "reset")?;
        expect_ok(s.set(c, input, spec.input_value), "SetFloat64(input)")?;
        s.initialize(c)?;
        let h = 0.01;
        for k in 0..10 {
            let t = f64::from(k) * h;
            let (status, flags, last) = s.step(c, t, h);
            expect_ok(status, "DoStep")?;
            if flags != [false; 3] || last != t + h {
                return Err(format!(
                    "DoStep({t}, {h}): eventHandlingNeeded/terminateSimulation/earlyReturn \
                     {flags:?}, lastSuccessfulTime {last}"
                ));
            }
        }
        let (status, after) = s.get(c, output);
        expect_ok(status, "GetFloat64(output)")?;
        if after == before {
            return Err(format!("{} did not move in 10 steps", spec.output));
        }
        // A step from the wrong time is refused; lastSuccessfulTime stays the instance's time.
        let (status, _, last) = s.step(c, 5.0, h);
        expect_error(status, "DoStep from the wrong time", "not the FMU's time")?;
        if (last - 10.0 * h).abs() > 1e-12 {
            return Err(format!("a refused step reported lastSuccessfulTime {last}"));
        }
        expect_ok(s.reset(c), "reset")?;
        expect_ok(s.set(c, input, spec.input_value), "SetFloat64(input)")?;
        s.initialize(c)?;
        // SAFETY: a live instance in step mode.
        expect_ok(unsafe { (f.terminate)(c) }, "Terminate")?;
        Ok(())
    })();
    s.free(c);
    // SAFETY: the FMI 2.0 instance made above, freed once.
    unsafe { (s.functions.fmi2_free)(fmi2_instance) };
    take_messages();
    outcome
}

/// A NULL or foreign instance: `fmi3Error` (nothing is logged: there is no instance to log
/// through).
fn expect_error_silent(status: fmi3Status, what: &str) -> Result<(), String> {
    if status == fmi3Status::Error {
        Ok(())
    } else {
        Err(format!("{what}: {} instead of fmi3Error", status.name()))
    }
}

/// FMU state: a state taken, the instance stepped on, the state restored gives the same output
/// again (also through serialize/deserialize); a forged serialized state is refused.
pub fn check_fmu_state(s: &Fmi3Subject, spec: &Spec) -> Result<(), String> {
    let f = &s.functions;
    take_messages();
    let c = s.instantiate_cs(c"state", &s.token(), false);
    if c.is_null() {
        return Err("instantiation failed".into());
    }
    let (input, output) = (s.vr(spec.input)?, s.vr(spec.output)?);
    let outcome = (|| {
        expect_ok(s.set(c, input, spec.input_value), "SetFloat64(input)")?;
        s.initialize(c)?;
        let h = 0.01;
        let mut state: fmi3FMUState = ptr::null_mut();
        // SAFETY: a live instance; a writable state slot.
        expect_ok(unsafe { (f.get_state)(c, &mut state) }, "GetFMUState")?;
        let mut size = 0usize;
        let status =
            // SAFETY: a state of this instance; a writable size.
            unsafe { (f.state_size)(c, state, &mut size) };
        expect_ok(status, "SerializedFMUStateSize")?;
        let mut bytes = vec![0u8; size];
        let status =
            // SAFETY: `size` writable bytes.
            unsafe { (f.serialize)(c, state, bytes.as_mut_ptr(), size) };
        expect_ok(status, "SerializeFMUState")?;
        for k in 0..5 {
            expect_ok(s.step(c, f64::from(k) * h, h).0, "DoStep")?;
        }
        let first = s.get(c, output).1;
        // SAFETY: a state of this instance.
        expect_ok(unsafe { (f.set_state)(c, state) }, "SetFMUState")?;
        for k in 0..5 {
            expect_ok(s.step(c, f64::from(k) * h, h).0, "DoStep after SetFMUState")?;
        }
        let again = s.get(c, output).1;
        if first.to_bits() != again.to_bits() {
            return Err(format!(
                "after SetFMUState the run gives {again}, not {first}"
            ));
        }
        let mut restored: fmi3FMUState = ptr::null_mut();
        let status =
            // SAFETY: `size` readable bytes; a writable state slot.
            unsafe { (f.deserialize)(c, bytes.as_ptr(), size, &mut restored) };
        expect_ok(status, "DeserializeFMUState")?;
        let status =
            // SAFETY: a state of this instance.
            unsafe { (f.set_state)(c, restored) };
        expect_ok(status, "SetFMUState(deserialized)")?;
        for k in 0..5 {
            expect_ok(
                s.step(c, f64::from(k) * h, h).0,
                "DoStep after DeserializeFMUState",
            )?;
        }
        let third = s.get(c, output).1;
        if first.to_bits() != third.to_bits() {
            return Err(format!(
                "after DeserializeFMUState the run gives {third}, not {first}"
            ));
        }
        // A forged state: one byte of the payload flipped (the checksum no longer matches).
        let mut forged = bytes.clone();
        if let Some(b) = forged.last_mut() {
            *b ^= 0x55;
        }
        let mut slot: fmi3FMUState = ptr::null_mut();
        // SAFETY: `size` readable bytes; a writable state slot.
        let status = unsafe { (f.deserialize)(c, forged.as_ptr(), size, &mut slot) };
        if status != fmi3Status::Error || !slot.is_null() {
            return Err(format!("a forged serialized state gave {}", status.name()));
        }
        take_messages();
        expect_ok(s.reset(c), "reset")?;
        for mut st in [state, restored] {
            // SAFETY: states of this instance, freed once.
            expect_ok(unsafe { (f.free_state)(c, &mut st) }, "FreeFMUState")?;
        }
        Ok(())
    })();
    s.free(c);
    take_messages();
    outcome
}

/// `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies` of every output give
/// the `<Output dependencies>` of the model description; a variable that is no unknown is an
/// error; `fmi3GetDirectionalDerivative` is refused (not provided).
pub fn check_dependencies(s: &Fmi3Subject) -> Result<(), String> {
    let f = &s.functions;
    take_messages();
    let c = s.instantiate_cs(c"dependencies", &s.token(), false);
    if c.is_null() {
        return Err("instantiation failed".into());
    }
    let outcome = (|| {
        for unknown in &s.md.model_structure.outputs {
            let vr = unknown.value_reference;
            let expected = unknown.dependencies.clone().unwrap_or_default();
            let mut n = usize::MAX;
            let status =
                // SAFETY: a live instance; a writable count.
                unsafe { (f.n_dependencies)(c, vr, &mut n) };
            expect_ok(status, "GetNumberOfVariableDependencies")?;
            if n != expected.len() {
                return Err(format!(
                    "output {vr}: {n} dependencies, the XML lists {}",
                    expected.len()
                ));
            }
            let (mut own, mut independents, mut theirs) = (vec![9; n], vec![0u32; n], vec![9; n]);
            let mut kinds = vec![fmi3DependencyKind(-1); n];
            // SAFETY: four arrays of n writable elements.
            let status = unsafe {
                (f.dependencies)(
                    c,
                    vr,
                    own.as_mut_ptr(),
                    independents.as_mut_ptr(),
                    theirs.as_mut_ptr(),
                    kinds.as_mut_ptr(),
                    n,
                )
            };
            expect_ok(status, "GetVariableDependencies")?;
            if independents != expected || own.iter().chain(&theirs).any(|&i| i != 0) {
                return Err(format!(
                    "output {vr}: dependencies {independents:?}, the XML lists {expected:?}"
                ));
            }
        }
        let input = s.md.inputs().next().map(|v| v.value_reference);
        if let Some(input) = input {
            let mut n = 0;
            // SAFETY: a live instance; a writable count.
            let status = unsafe { (f.n_dependencies)(c, input, &mut n) };
            expect_error(
                status,
                "GetNumberOfVariableDependencies(an input)",
                "no output",
            )?;
            expect_ok(s.reset(c), "reset")?;
        }
        s.initialize(c)?;
        let (vr, seed, mut sensitivity) = (0u32, 1.0, 0.0);
        // SAFETY: one element behind each pointer.
        let status = unsafe { (f.directional)(c, &vr, 1, &vr, 1, &seed, 1, &mut sensitivity, 1) };
        expect_error(status, "GetDirectionalDerivative", "not provided")?;
        Ok(())
    })();
    s.free(c);
    take_messages();
    outcome
}

/// Model Exchange (for an FMU that declares it): the number of states, states and derivatives
/// read in continuous-time mode, NaN states and a wrong `nContinuousStates` refused, `fmi3DoStep`
/// refused on a Model Exchange instance.
pub fn check_model_exchange(s: &Fmi3Subject) -> Result<(), String> {
    let f = &s.functions;
    if s.md.model_exchange.is_none() {
        return Ok(());
    }
    take_messages();
    let c = s.instantiate_me(c"model exchange");
    if c.is_null() {
        return Err(format!("ME instantiation failed: {:?}", take_messages()));
    }
    let expected = s.md.model_structure.continuous_state_derivatives.len();
    let outcome = (|| {
        let mut n = usize::MAX;
        let status =
            // SAFETY: a live instance; a writable count.
            unsafe { (f.n_states)(c, &mut n) };
        expect_ok(status, "GetNumberOfContinuousStates")?;
        if n != expected {
            return Err(format!(
                "{n} continuous states, the XML has {expected} derivatives"
            ));
        }
        s.initialize(c)?;
        expect_error(
            s.step(c, 0.0, 0.01).0,
            "DoStep on Model Exchange",
            "not allowed",
        )?;
        expect_ok(s.reset(c), "reset")?;
        s.initialize(c)?;
        let status =
            // SAFETY: a live instance in event mode.
            unsafe { (f.enter_continuous_time_mode)(c) };
        expect_ok(status, "EnterContinuousTimeMode")?;
        let mut x = vec![f64::NAN; n];
        let mut dx = vec![f64::NAN; n];
        // SAFETY: n writable values each.
        unsafe {
            expect_ok((f.get_states)(c, x.as_mut_ptr(), n), "GetContinuousStates")?;
            expect_ok(
                (f.get_derivatives)(c, dx.as_mut_ptr(), n),
                "GetContinuousStateDerivatives",
            )?;
        }
        if x.iter().chain(&dx).any(|v| !v.is_finite()) {
            return Err(format!("states {x:?}, derivatives {dx:?}"));
        }
        // The derivatives are the der(...) variables' values.
        for (unknown, &expected) in
            s.md.model_structure
                .continuous_state_derivatives
                .iter()
                .zip(&dx)
        {
            let (status, value) = s.get(c, unknown.value_reference);
            expect_ok(status, "GetFloat64(der(...))")?;
            if value.to_bits() != expected.to_bits() {
                return Err(format!(
                    "der vr {}: {value} vs {expected}",
                    unknown.value_reference
                ));
            }
        }
        let mut bad = x.clone();
        bad[0] = f64::NAN;
        // SAFETY: n readable values.
        let status = unsafe { (f.set_states)(c, bad.as_ptr(), n) };
        expect_error(status, "SetContinuousStates(NaN)", "")?;
        expect_ok(s.reset(c), "reset")?;
        s.initialize(c)?;
        let status =
            // SAFETY: a live instance in event mode.
            unsafe { (f.enter_continuous_time_mode)(c) };
        expect_ok(status, "EnterContinuousTimeMode")?;
        // SAFETY: n - 1 announced, n readable: refused before reading.
        let status = unsafe { (f.set_states)(c, x.as_ptr(), n - 1) };
        expect_error(status, "SetContinuousStates(n - 1)", "nContinuousStates")?;
        Ok(())
    })();
    s.free(c);
    take_messages();
    outcome
}

/// Every check of this module, in order.
pub fn check_all(s: &Fmi3Subject, spec: &Spec, fmi2_guid: &str) -> Result<(), String> {
    check_instantiation(s)?;
    check_misuse(s, spec, fmi2_guid)?;
    check_fmu_state(s, spec)?;
    check_dependencies(s)?;
    check_model_exchange(s)
}
