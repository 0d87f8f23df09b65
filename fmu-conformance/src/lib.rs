//! FMI 2.0 Co-Simulation conformance checks through the C ABI.
//!
//! The checks load a real shared library with the orchestrator's importer and drive it the way a
//! host would, then misuse it the ways hosts do: calls in the wrong state, NULL pointers, unknown
//! value references, non-settable variables, NaN and infinite values, wrong communication points,
//! non-positive steps, steps past the stop time, garbage FMU states. Each misuse must answer
//! `fmi2Error` with a logged message, leave the instance's data as it was, and the instance must
//! run again after `fmi2Reset`.
//!
//! A check returns `Err(description)` on the first violation. [`Subject::from_cargo_build`] builds
//! the subject from the cdylib cargo built next to the running test and a generated model
//! description, so `cargo test` checks the very library it just built.

pub mod allocations;
pub mod batches;
pub mod deserializer;
pub mod fmi3;
pub mod model_exchange;
pub mod sequences;

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::ptr;

use fmi_import::{FmiError, Fmu, Instance};
use fmi2_abi::*;
use model_description::ModelDescription;

/// An FMU under test.
pub struct Subject {
    pub fmu: Fmu,
    /// Keeps the assembled FMU directory alive.
    _dir: tempfile::TempDir,
}

/// What the checks need to know about the FMU under test, by variable name.
pub struct Spec {
    /// A Real input, and a value for it that makes the model move.
    pub input: &'static str,
    pub input_value: f64,
    /// A Real output that changes when the model steps with `input_value`.
    pub output: &'static str,
    /// A Real output nobody may set (`initial="calculated"`).
    pub calculated_output: &'static str,
    /// A fixed Real parameter, and a value for it that initialization must refuse.
    pub fixed_parameter: &'static str,
    pub invalid_value: f64,
}

/// The cdylib `file` as cargo built it for the running test: cargo leaves the build of the
/// test's own dependency graph in `target/<profile>/deps` (next to the test binary) and only
/// copies it up to `target/<profile>` on `cargo build`, so `deps` is the fresh one.
pub fn built_library(file: &str) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("current_exe: {e}"))?;
    let dir = exe.parent().ok_or("the test binary has no folder")?;
    // A test runs from `deps`; an example or bench from `examples` or `deps`, next to `deps`.
    let profile = dir.parent();
    [
        Some(dir.to_path_buf()),
        profile.map(|p| p.join("deps")),
        profile.map(Path::to_path_buf),
    ]
    .into_iter()
    .flatten()
    .map(|dir| dir.join(file))
    .find(|path| path.exists())
    .ok_or_else(|| format!("{file} is not built next to {}", exe.display()))
}

impl Subject {
    /// Assembles an unpacked FMU from `lib<library>.so` of the current cargo profile and the
    /// given modelDescription.xml.
    pub fn from_cargo_build(library: &str, model_description_xml: &str) -> Result<Self, String> {
        let md = ModelDescription::from_xml(model_description_xml).map_err(|e| e.to_string())?;
        let identifier = md
            .co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.clone())
            .ok_or("the model description has no CoSimulation element")?;
        let (platform, ext) = fmi_import::PLATFORM.ok_or("unsupported platform")?;
        let built = built_library(&match ext {
            "dll" => format!("{library}.dll"),
            _ => format!("lib{library}.{ext}"),
        })?;
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let binaries = dir.path().join("binaries").join(platform);
        std::fs::create_dir_all(&binaries).map_err(|e| e.to_string())?;
        std::fs::copy(&built, binaries.join(format!("{identifier}.{ext}")))
            .map_err(|e| format!("copying {}: {e} (is the cdylib built?)", built.display()))?;
        std::fs::write(
            dir.path().join("modelDescription.xml"),
            model_description_xml,
        )
        .map_err(|e| e.to_string())?;
        let fmu = Fmu::open_dir(dir.path()).map_err(|e| e.to_string())?;
        Ok(Self { fmu, _dir: dir })
    }

    pub fn model_description(&self) -> &ModelDescription {
        self.fmu.model_description()
    }

    /// The value reference of variable `name`.
    pub fn vr(&self, name: &str) -> Result<u32, String> {
        self.model_description()
            .variable_by_name(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("no variable {name}"))
    }

    pub fn instantiate(&self, name: &str) -> Result<Instance, String> {
        Instance::instantiate(&self.fmu, name, false, false).map_err(|e| e.to_string())
    }

    /// An instance through initialization, at t = 0, with an optional stop time and parameters.
    pub fn initialized(
        &self,
        name: &str,
        stop: Option<f64>,
        parameters: &[(&str, f64)],
    ) -> Result<Instance, String> {
        let mut instance = self.instantiate(name)?;
        instance
            .setup_experiment(None, 0.0, stop)
            .map_err(|e| e.to_string())?;
        for (parameter, value) in parameters {
            instance
                .set_real(&[self.vr(parameter)?], &[*value])
                .map_err(|e| e.to_string())?;
        }
        instance
            .enter_initialization_mode()
            .map_err(|e| e.to_string())?;
        instance
            .exit_initialization_mode()
            .map_err(|e| e.to_string())?;
        Ok(instance)
    }
}

fn get(subject: &Subject, instance: &mut Instance, name: &str) -> Result<f64, String> {
    let mut value = [f64::NAN];
    instance
        .get_real(&[subject.vr(name)?], &mut value)
        .map_err(|e| e.to_string())?;
    Ok(value[0])
}

/// Steps `n` times by `h` from `t0` with `spec.input` held at `spec.input_value`; returns the
/// output after each step.
fn run(
    subject: &Subject,
    spec: &Spec,
    instance: &mut Instance,
    t0: f64,
    h: f64,
    n: usize,
) -> Result<Vec<f64>, String> {
    let input = subject.vr(spec.input)?;
    let mut outputs = Vec::with_capacity(n);
    for k in 0..n {
        instance
            .set_real(&[input], &[spec.input_value])
            .map_err(|e| e.to_string())?;
        instance
            .do_step(t0 + k as f64 * h, h, false)
            .map_err(|e| e.to_string())?;
        outputs.push(get(subject, instance, spec.output)?);
    }
    Ok(outputs)
}

/// `Err` unless `result` is an `fmi2Error` that the FMU explained through the logger.
fn expect_error<T>(
    what: &str,
    result: Result<T, FmiError>,
    instance: &Instance,
) -> Result<(), String> {
    match result {
        Ok(_) => Err(format!("{what}: the call succeeded, expected fmi2Error")),
        Err(e) if e.status() != Some(fmi2Status::Error) => {
            Err(format!("{what}: expected fmi2Error, got {e}"))
        }
        Err(_) => match instance.last_logged_message() {
            Some(m) if !m.is_empty() => Ok(()),
            _ => Err(format!("{what}: fmi2Error without a logged message")),
        },
    }
}

/// Resets, initializes again and takes a few steps: the instance survived.
fn revive(
    subject: &Subject,
    spec: &Spec,
    instance: &mut Instance,
    what: &str,
) -> Result<(), String> {
    let context = |e: String| format!("{what}: after the misuse, {e}");
    instance.reset().map_err(|e| context(e.to_string()))?;
    instance
        .setup_experiment(None, 0.0, None)
        .map_err(|e| context(e.to_string()))?;
    instance
        .enter_initialization_mode()
        .map_err(|e| context(e.to_string()))?;
    instance
        .exit_initialization_mode()
        .map_err(|e| context(e.to_string()))?;
    run(subject, spec, instance, 0.0, 0.01, 3).map_err(context)?;
    Ok(())
}

/// `fmi2Instantiate` refuses a wrong GUID, an unknown fmuType, a NULL callback struct and, for
/// an FMU without `<ModelExchange>`, Model Exchange (NULL).
pub fn check_instantiate_refusals(subject: &Subject) -> Result<(), String> {
    let f = subject.fmu.functions();
    let name = CString::new("refused").map_err(|e| e.to_string())?;
    let guid = CString::new(subject.model_description().guid.clone()).map_err(|e| e.to_string())?;
    let wrong =
        CString::new("{00000000-0000-0000-0000-000000000000}").map_err(|e| e.to_string())?;
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let mut cases: Vec<(&str, &CString, fmi2Type, *const fmi2CallbackFunctions)> = vec![
        ("a wrong GUID", &wrong, fmi2Type::CoSimulation, &callbacks),
        ("NULL callbacks", &guid, fmi2Type::CoSimulation, ptr::null()),
        ("fmuType 7", &guid, fmi2Type(7), &callbacks),
    ];
    // An FMU without <ModelExchange> must refuse that interface.
    if subject.model_description().model_exchange.is_none() {
        cases.push(("Model Exchange", &guid, fmi2Type::ModelExchange, &callbacks));
    }
    for (what, guid, kind, functions) in cases {
        // SAFETY: every pointer is a live NUL-terminated string or NULL where the check wants it;
        // the FMU must not keep `functions` beyond the call.
        let c = unsafe {
            (f.fmi2Instantiate)(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                ptr::null(),
                functions,
                0,
                0,
            )
        };
        if !c.is_null() {
            // SAFETY: c is a live instance this check just received.
            unsafe { (f.fmi2FreeInstance)(c) };
            return Err(format!("fmi2Instantiate accepted {what}"));
        }
    }
    Ok(())
}

/// Every call outside its allowed states is an error, and a full life cycle works.
pub fn check_state_machine(subject: &Subject, spec: &Spec) -> Result<(), String> {
    let output = subject.vr(spec.output)?;
    let mut instance = subject.instantiate("state-machine")?;
    let mut value = [0.0];
    expect_error(
        "fmi2DoStep in instantiated",
        instance.do_step(0.0, 0.01, false),
        &instance,
    )?;
    revive(subject, spec, &mut instance, "fmi2DoStep in instantiated")?;
    instance.reset().map_err(|e| e.to_string())?;
    expect_error(
        "fmi2GetReal in instantiated",
        instance.get_real(&[output], &mut value),
        &instance,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    expect_error(
        "fmi2ExitInitializationMode in instantiated",
        instance.exit_initialization_mode(),
        &instance,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    expect_error(
        "fmi2Terminate in instantiated",
        instance.terminate(),
        &instance,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2SetupExperiment in initializationMode",
        instance.setup_experiment(None, 0.0, None),
        &instance,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2EnterInitializationMode twice",
        instance.enter_initialization_mode(),
        &instance,
    )?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2DoStep in initializationMode",
        instance.do_step(0.0, 0.01, false),
        &instance,
    )?;

    // A full life cycle: run, terminate, read in terminated, no more steps, reset, run again.
    revive(subject, spec, &mut instance, "a full life cycle")?;
    instance.terminate().map_err(|e| e.to_string())?;
    instance
        .get_real(&[output], &mut value)
        .map_err(|e| e.to_string())?;
    expect_error(
        "fmi2DoStep in terminated",
        instance.do_step(0.03, 0.01, false),
        &instance,
    )?;
    revive(subject, spec, &mut instance, "fmi2DoStep in terminated")?;
    expect_error(
        "fmi2CancelStep without a step in progress",
        instance.cancel_step(),
        &instance,
    )?;
    revive(subject, spec, &mut instance, "fmi2CancelStep")?;
    Ok(())
}

/// One misuse of an initialized instance that has taken a few steps.
type Misuse = fn(&Subject, &Spec, &mut Instance) -> Result<(), FmiError>;

fn misuses() -> Vec<(&'static str, Misuse)> {
    vec![
        (
            "a communication point that is not the FMU's time",
            |_, _, i| i.do_step(0.5, 0.01, false),
        ),
        ("a zero step", |_, _, i| i.do_step(0.03, 0.0, false)),
        ("a negative step", |_, _, i| i.do_step(0.03, -0.01, false)),
        ("a NaN step", |_, _, i| i.do_step(0.03, f64::NAN, false)),
        ("a NaN communication point", |_, _, i| {
            i.do_step(f64::NAN, 0.01, false)
        }),
        ("a step past the stop time", |_, _, i| {
            i.do_step(0.03, 5.0, false)
        }),
        ("setting an unknown value reference", |_, _, i| {
            i.set_real(&[999_999], &[1.0])
        }),
        ("getting an unknown value reference", |_, _, i| {
            i.get_real(&[999_999], &mut [0.0])
        }),
        ("getting an unknown Integer", |_, _, i| {
            i.get_integer(&[999_999], &mut [0])
        }),
        ("getting an unknown Boolean", |_, _, i| {
            i.get_boolean(&[999_999], &mut [false])
        }),
        ("getting an unknown String", |_, _, i| {
            i.get_string(&[999_999], &mut [String::new()])
        }),
        ("a NaN input", |s, spec, i| {
            i.set_real(&[vr(s, spec.input)], &[f64::NAN])
        }),
        ("an infinite input", |s, spec, i| {
            i.set_real(&[vr(s, spec.input)], &[f64::INFINITY])
        }),
        ("setting a calculated output", |s, spec, i| {
            i.set_real(&[vr(s, spec.calculated_output)], &[0.25])
        }),
        (
            "setting a fixed parameter after initialization",
            |s, spec, i| i.set_real(&[vr(s, spec.fixed_parameter)], &[0.5]),
        ),
        ("a batch whose second entry is unknown", |s, spec, i| {
            i.set_real(&[vr(s, spec.input), 999_999], &[0.123, 1.0])
        }),
        ("deserializing garbage", |_, _, i| {
            i.deserialize_fmu_state(&[7u8; 200]).map(|_| ())
        }),
        ("deserializing an empty buffer", |_, _, i| {
            i.deserialize_fmu_state(&[]).map(|_| ())
        }),
        (
            "a directional derivative with respect to a parameter",
            |s, spec, i| {
                let (o, p) = (vr(s, spec.output), vr(s, spec.fixed_parameter));
                i.get_directional_derivative(&[o], &[p], &[1.0], &mut [0.0])
            },
        ),
        ("a directional derivative along NaN", |s, spec, i| {
            let (o, n) = (vr(s, spec.output), vr(s, spec.input));
            i.get_directional_derivative(&[o], &[n], &[f64::NAN], &mut [0.0])
        }),
        (
            "a directional derivative of an unknown value reference",
            |s, spec, i| {
                let n = vr(s, spec.input);
                i.get_directional_derivative(&[999_999], &[n], &[1.0], &mut [0.0])
            },
        ),
        ("NULL value references with nvr = 1", |_, _, i| {
            raw_status(i, RawMisuse::NullVr)
        }),
        ("a NULL value array with nvr = 1", |_, _, i| {
            raw_status(i, RawMisuse::NullValues)
        }),
        ("fmi2SetBoolean with nvr = 2^40", |_, _, i| {
            raw_status(i, RawMisuse::HugeSetBoolean)
        }),
        ("fmi2GetReal with nvr = 2^40", |_, _, i| {
            raw_status(i, RawMisuse::HugeGetReal)
        }),
        ("fmi2SetReal with nvr = 2^40", |_, _, i| {
            raw_status(i, RawMisuse::HugeSetReal)
        }),
        ("fmi2SetDebugLogging with nCategories = 2^40", |_, _, i| {
            raw_status(i, RawMisuse::HugeDebugLogging)
        }),
        ("fmi2DeSerializeFMUstate with size = 2^40", |_, _, i| {
            raw_status(i, RawMisuse::HugeDeserialize)
        }),
        ("a NULL FMU state to restore", |_, _, i| {
            raw_status(i, RawMisuse::NullState)
        }),
        ("a foreign FMU state pointer", |_, _, i| {
            raw_status(i, RawMisuse::ForeignState)
        }),
        ("a serialization buffer of the wrong size", |_, _, i| {
            raw_status(i, RawMisuse::WrongSize)
        }),
    ]
}

/// A value reference the checks already resolved once (spec names are validated up front).
fn vr(subject: &Subject, name: &str) -> u32 {
    subject.vr(name).unwrap_or(u32::MAX)
}

/// A size argument no FMU has that many of: 2^40.
const HUGE: usize = 1 << 40;

#[derive(Clone, Copy)]
enum RawMisuse {
    NullVr,
    NullValues,
    HugeSetBoolean,
    HugeGetReal,
    HugeSetReal,
    HugeDebugLogging,
    HugeDeserialize,
    NullState,
    ForeignState,
    WrongSize,
}

/// The FMU-state functions, which the importer resolves only when the capability flags declare
/// them: all six, or `None`.
struct StateFunctions {
    get: fmi2GetFMUstateTYPE,
    set: fmi2SetFMUstateTYPE,
    free: fmi2FreeFMUstateTYPE,
    size: fmi2SerializedFMUstateSizeTYPE,
    serialize: fmi2SerializeFMUstateTYPE,
    deserialize: fmi2DeSerializeFMUstateTYPE,
}

impl StateFunctions {
    fn of(f: &fmi_import::Fmi2Functions) -> Option<Self> {
        Some(Self {
            get: f.fmi2GetFMUstate?,
            set: f.fmi2SetFMUstate?,
            free: f.fmi2FreeFMUstate?,
            size: f.fmi2SerializedFMUstateSize?,
            serialize: f.fmi2SerializeFMUstate?,
            deserialize: f.fmi2DeSerializeFMUstate?,
        })
    }
}

/// Raw C calls the safe API cannot express, mapped to the importer's error type through a
/// harmless safe call that reports the status the raw call left (`fmi2Error` puts the instance
/// in the error state, where `fmi2DoStep` is refused again).
fn raw_status(instance: &mut Instance, misuse: RawMisuse) -> Result<(), FmiError> {
    let (c, f) = instance.raw();
    // The FMU-state functions are optional in the importer (absent unless the capability is
    // declared). An FMU under these checks declares canGetAndSetFMUstate and
    // canSerializeFMUstate, so the importer found them; if one is missing all the same, the
    // misuse cannot be refused and the check fails (reported as a call that did not fail).
    let Some(StateFunctions {
        get: get_state,
        set: set_state,
        free: free_state,
        size: state_size,
        serialize,
        deserialize,
    }) = StateFunctions::of(f)
    else {
        return Ok(());
    };
    let status = match misuse {
        // SAFETY: vr is NULL on purpose with nvr = 1; value points at one writable double.
        RawMisuse::NullVr => unsafe { (f.fmi2GetReal)(c, ptr::null(), 1, &mut 0.0) },
        RawMisuse::NullValues => {
            let vr = 0u32;
            // SAFETY: value is NULL on purpose; vr points at one value reference.
            unsafe { (f.fmi2SetReal)(c, &vr, 1, ptr::null()) }
        }
        // SAFETY: the size is 2^40 on purpose, behind one-element buffers (here and in the four
        // Huge cases below): the FMU must refuse it before touching or allocating the elements.
        RawMisuse::HugeSetBoolean => unsafe { (f.fmi2SetBoolean)(c, &0, HUGE, &fmi2True) },
        // SAFETY: as above.
        RawMisuse::HugeGetReal => unsafe { (f.fmi2GetReal)(c, &0, HUGE, &mut 0.0) },
        // SAFETY: as above.
        RawMisuse::HugeSetReal => unsafe { (f.fmi2SetReal)(c, &0, HUGE, &0.0) },
        RawMisuse::HugeDebugLogging => {
            let category = c"logAll".as_ptr();
            // SAFETY: as above, with one category name.
            unsafe { (f.fmi2SetDebugLogging)(c, fmi2True, HUGE, &category) }
        }
        RawMisuse::HugeDeserialize => {
            let bytes = [0 as fmi2Byte; 16];
            let mut state: fmi2FMUstate = ptr::null_mut();
            // SAFETY: as above, with 16 bytes and a writable state slot.
            unsafe { deserialize(c, bytes.as_ptr(), HUGE, &mut state) }
        }
        // SAFETY: a NULL state on purpose.
        RawMisuse::NullState => unsafe { set_state(c, ptr::null_mut()) },
        RawMisuse::ForeignState => {
            let mut not_a_state = [0u64; 32];
            // SAFETY: the pointer is to readable memory the FMU did not allocate: it must be
            // refused without being dereferenced as a state.
            unsafe { set_state(c, not_a_state.as_mut_ptr().cast()) }
        }
        RawMisuse::WrongSize => {
            let mut state: fmi2FMUstate = ptr::null_mut();
            // SAFETY: a writable state slot.
            let got = unsafe { get_state(c, &mut state) };
            if got != fmi2Status::OK {
                got
            } else {
                let mut size = 0usize;
                // SAFETY: state was just created by this instance; size is writable.
                unsafe { state_size(c, state, &mut size) };
                let mut buffer = vec![0 as fmi2Byte; size + 16];
                // SAFETY: the buffer has size + 16 bytes; we announce size + 1, which is wrong.
                let status = unsafe { serialize(c, state, buffer.as_mut_ptr(), size + 1) };
                // SAFETY: state belongs to this instance; freeing is allowed in the error state.
                unsafe { free_state(c, &mut state) };
                status
            }
        }
    };
    if status != fmi2Status::Error {
        // Anything but fmi2Error fails the check (reported as "the call succeeded").
        return Ok(());
    }
    // The safe API cannot wrap a raw status: surface the error state the raw call left through
    // a safe call that the error state refuses.
    instance.do_step(0.0, 1.0, false)
}

/// Every misuse of [`misuses`] is an `fmi2Error`, leaves the output as it was, and the instance
/// runs again after `fmi2Reset`.
pub fn check_misuse(subject: &Subject, spec: &Spec) -> Result<(), String> {
    for name in [
        spec.input,
        spec.output,
        spec.calculated_output,
        spec.fixed_parameter,
    ] {
        subject.vr(name)?;
    }
    for (what, misuse) in misuses() {
        let mut instance = subject.initialized("misuse", Some(1.0), &[])?;
        run(subject, spec, &mut instance, 0.0, 0.01, 3).map_err(|e| format!("{what}: {e}"))?;
        let before = get(subject, &mut instance, spec.output)?;
        let input_before = get(subject, &mut instance, spec.input)?;
        expect_error(what, misuse(subject, spec, &mut instance), &instance)?;
        let after = get(subject, &mut instance, spec.output)?;
        let input_after = get(subject, &mut instance, spec.input)?;
        if after.to_bits() != before.to_bits() || input_after.to_bits() != input_before.to_bits() {
            return Err(format!(
                "{what}: the data changed ({} {before} -> {after}, {} {input_before} -> {input_after})",
                spec.output, spec.input
            ));
        }
        revive(subject, spec, &mut instance, what)?;
    }
    Ok(())
}

/// The Real variables of the subject with the given causality (all with `None`), by name and
/// value reference.
fn real_variables(
    subject: &Subject,
    causality: Option<model_description::Causality>,
) -> Vec<(String, u32)> {
    subject
        .model_description()
        .model_variables
        .iter()
        .filter(|v| v.kind.base_type() == model_description::BaseType::Real)
        .filter(|v| causality.is_none_or(|c| v.causality == c))
        .map(|v| (v.name.clone(), v.value_reference))
        .collect()
}

/// Reads every Real variable; `Err` if one comes back non-finite with `fmi2OK`, or refused
/// otherwise than by an `fmi2Error` whose logged message names the variable. Returns the
/// refusals.
fn read_all_reals(
    instance: &mut Instance,
    variables: &[(String, u32)],
    what: &str,
) -> Result<Vec<String>, String> {
    let mut refusals = Vec::new();
    for (name, vr) in variables {
        let mut value = [0.0];
        match instance.get_real(&[*vr], &mut value) {
            Ok(()) if value[0].is_finite() => {}
            Ok(()) => {
                return Err(format!(
                    "{what}: fmi2GetReal(\"{name}\") returned {} with fmi2OK",
                    value[0]
                ));
            }
            Err(e) if e.status() == Some(fmi2Status::Error) => {
                let message = instance.last_logged_message().unwrap_or_default();
                if !message.contains(&format!("\"{name}\"")) {
                    return Err(format!(
                        "{what}: fmi2GetReal(\"{name}\") refused without naming it: {message}"
                    ));
                }
                refusals.push(format!("{what}: {message}"));
            }
            Err(e) => return Err(format!("{what}: fmi2GetReal(\"{name}\"): {e}")),
        }
    }
    Ok(refusals)
}

/// Sets each Real input in turn to +-1e308 (finite: setters take it) on an initialized
/// instance, reads every Real variable and, if none was refused, takes a step and reads them
/// again: no value comes back
/// non-finite with `fmi2OK`; a refusal is an `fmi2Error` naming the variable, and `fmi2Reset`
/// revives the instance. Returns every refusal's message, prefixed with the input and value.
pub fn check_huge_inputs(subject: &Subject, spec: &Spec) -> Result<Vec<String>, String> {
    let inputs = real_variables(subject, Some(model_description::Causality::Input));
    let variables = real_variables(subject, None);
    let mut refusals = Vec::new();
    for (input, vr) in &inputs {
        for value in [1e308, -1e308] {
            let what = format!("{input} = {value:e}");
            let mut instance = subject.initialized("huge-input", None, &[])?;
            instance
                .set_real(&[*vr], &[value])
                .map_err(|e| format!("{what}: a finite value is refused: {e}"))?;
            let read = read_all_reals(&mut instance, &variables, &what)?;
            if !read.is_empty() {
                // A refusal left the instance in the error state: no step.
                refusals.extend(read);
                revive(subject, spec, &mut instance, &what)?;
                continue;
            }
            match instance.do_step(0.0, 0.01, false) {
                Ok(()) => {
                    let after = format!("{what}, after a step");
                    refusals.extend(read_all_reals(&mut instance, &variables, &after)?);
                }
                Err(e) if e.status() == Some(fmi2Status::Error) => {
                    let message = instance.last_logged_message().unwrap_or_default();
                    if message.is_empty() {
                        return Err(format!("{what}: fmi2DoStep refused without a message"));
                    }
                    refusals.push(format!("{what}: {message}"));
                }
                Err(e) => return Err(format!("{what}: fmi2DoStep: {e}")),
            }
            revive(subject, spec, &mut instance, &what)?;
        }
    }
    Ok(refusals)
}

/// A parameter value the model cannot work with is refused at `fmi2ExitInitializationMode`.
pub fn check_invalid_parameter(subject: &Subject, spec: &Spec) -> Result<(), String> {
    let mut instance = subject.instantiate("invalid-parameter")?;
    instance
        .set_real(&[subject.vr(spec.fixed_parameter)?], &[spec.invalid_value])
        .map_err(|e| e.to_string())?;
    instance
        .enter_initialization_mode()
        .map_err(|e| e.to_string())?;
    expect_error(
        &format!("{} = {}", spec.fixed_parameter, spec.invalid_value),
        instance.exit_initialization_mode(),
        &instance,
    )?;
    let message = instance.last_logged_message().unwrap_or_default();
    if !message.contains(spec.fixed_parameter) {
        return Err(format!(
            "the refusal does not name {}: {message}",
            spec.fixed_parameter
        ));
    }
    revive(subject, spec, &mut instance, "an invalid parameter")
}

/// Runs the subject on one thread per parameter set, concurrently; returns each output
/// trajectory (n steps of h with the spec's input).
pub fn run_on_threads(
    subject: &Subject,
    spec: &Spec,
    parameter_sets: &[Vec<(&'static str, f64)>],
    h: f64,
    n: usize,
) -> Result<Vec<Vec<f64>>, String> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = parameter_sets
            .iter()
            .enumerate()
            .map(|(k, parameters)| {
                scope.spawn(move || {
                    let mut instance =
                        subject.initialized(&format!("thread-{k}"), None, parameters)?;
                    run(subject, spec, &mut instance, 0.0, h, n)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().map_err(|_| "a thread panicked".to_string())?)
            .collect()
    })
}

/// Get/set FMU state and serialize/deserialize give bit-identical continuations.
pub fn check_fmu_state(subject: &Subject, spec: &Spec) -> Result<(), String> {
    let mut instance = subject.initialized("fmu-state", None, &[])?;
    let h = 0.01;
    run(subject, spec, &mut instance, 0.0, h, 20)?;
    let state = instance.get_fmu_state().map_err(|e| e.to_string())?;
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    let first = bits(run(subject, spec, &mut instance, 20.0 * h, h, 30)?);
    instance.set_fmu_state(&state).map_err(|e| e.to_string())?;
    if bits(run(subject, spec, &mut instance, 20.0 * h, h, 30)?) != first {
        return Err("fmi2SetFMUstate: the continuation differs".to_string());
    }
    let bytes = instance
        .serialize_fmu_state(&state)
        .map_err(|e| e.to_string())?;
    let restored = instance
        .deserialize_fmu_state(&bytes)
        .map_err(|e| e.to_string())?;
    instance
        .set_fmu_state(&restored)
        .map_err(|e| e.to_string())?;
    if bits(run(subject, spec, &mut instance, 20.0 * h, h, 30)?) != first {
        return Err("fmi2DeSerializeFMUstate: the continuation differs".to_string());
    }
    // A corrupted copy is refused and restores nothing.
    let mut corrupt = bytes.clone();
    let middle = corrupt.len() / 2;
    corrupt[middle] ^= 0x10;
    expect_error(
        "a corrupted serialized state",
        instance.deserialize_fmu_state(&corrupt),
        &instance,
    )?;
    instance.free_fmu_state(state).map_err(|e| e.to_string())?;
    instance
        .free_fmu_state(restored)
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Where the payload of a serialized state of `fmi_export` starts (layout in
/// `fmi_export::snapshot`), if the header is complete.
fn payload_start(bytes: &[u8]) -> Option<usize> {
    let length = |at: usize| -> Option<usize> {
        let field = bytes.get(at..at + 4)?;
        Some(u32::from_le_bytes(field.try_into().ok()?) as usize)
    };
    let identifier = 8 + 4;
    let guid = identifier + 4 + length(identifier)?;
    let start = guid + 4 + length(guid)? + 8;
    (start < bytes.len()).then_some(start)
}

/// Recomputes the checksum of a serialized state (its last 8 bytes): what a forger does.
fn reseal(bytes: &mut [u8]) {
    let body = bytes.len().saturating_sub(8);
    let checksum = fmi_export::snapshot::fnv1a64(&bytes[..body]);
    bytes[body..].copy_from_slice(&checksum.to_le_bytes());
}

/// Serialized states whose contents were changed and whose checksum was recomputed (time NaN,
/// state fatal, the fixed parameter at the value initialization refuses) are refused with a
/// logged `fmi2Error`; the instance's data is as before, and a state it saved earlier restores
/// and continues bit for bit as before.
pub fn check_forged_states(subject: &Subject, spec: &Spec) -> Result<(), String> {
    check_forged_parameters(subject, spec, &[(spec.fixed_parameter, spec.invalid_value)])
}

/// [`check_forged_states`] with each of `parameters` forged in turn to its value (one that
/// `fmi2ExitInitializationMode` refuses), besides time = NaN and state fatal.
pub fn check_forged_parameters(
    subject: &Subject,
    spec: &Spec,
    parameters: &[(&str, f64)],
) -> Result<(), String> {
    check_forged(subject, spec, parameters, false, &[])
}

/// [`check_forged_states`], plus each of `variables` (Reals the FMU state holds, e.g. a model's
/// internal states exposed as locals for Model Exchange) forged to NaN where its value (read
/// after a few steps, and found exactly once in the payload) was saved.
pub fn check_forged_variables(
    subject: &Subject,
    spec: &Spec,
    variables: &[&str],
) -> Result<(), String> {
    check_forged(subject, spec, &[], false, variables)
}

/// [`check_forged_states`], plus the last 8 bytes the model saved set to a NaN: for a model
/// whose `save` ends with a Real of its internal state (both of ours do), which no variable
/// shows and only `Model::validate_internal_state` can refuse.
pub fn check_forged_internal_state(subject: &Subject, spec: &Spec) -> Result<(), String> {
    check_forged(subject, spec, &[], true, &[])
}

fn check_forged(
    subject: &Subject,
    spec: &Spec,
    parameters: &[(&str, f64)],
    last_real: bool,
    variables: &[&str],
) -> Result<(), String> {
    let fail = |e: FmiError| e.to_string();
    let mut instance = subject.instantiate("forged-state")?;
    instance.setup_experiment(None, 0.0, None).map_err(fail)?;
    instance.enter_initialization_mode().map_err(fail)?;
    // Values of the parameters that no other variable holds, so that their bytes can be found.
    let mut marked = Vec::with_capacity(parameters.len());
    for &(name, _) in parameters {
        let vr = subject.vr(name)?;
        let mut start = [0.0];
        instance.get_real(&[vr], &mut start).map_err(fail)?;
        let value = if start[0] == 0.0 {
            1e-9
        } else {
            start[0] * (1.0 + 1e-9)
        };
        instance.set_real(&[vr], &[value]).map_err(fail)?;
        marked.push(value);
    }
    instance.exit_initialization_mode().map_err(fail)?;
    let h = 0.01;
    run(subject, spec, &mut instance, 0.0, h, 3)?;
    let kept = instance.get_fmu_state().map_err(fail)?;
    let valid = instance.serialize_fmu_state(&kept).map_err(fail)?;
    let continuation = |instance: &mut Instance| -> Result<Vec<u64>, String> {
        instance.reset().map_err(fail)?;
        instance.set_fmu_state(&kept).map_err(fail)?;
        let outputs = run(subject, spec, instance, 3.0 * h, h, 5)?;
        Ok(outputs.into_iter().map(f64::to_bits).collect())
    };
    let expected = continuation(&mut instance)?;
    instance.set_fmu_state(&kept).map_err(fail)?;

    let forge = |at: usize, value: &[u8]| {
        let mut bytes = valid.clone();
        bytes[at..at + value.len()].copy_from_slice(value);
        reseal(&mut bytes);
        bytes
    };
    let payload = payload_start(&valid).ok_or("the serialized state has no payload")?;
    let mut cases = vec![
        (
            "time = NaN".to_string(),
            forge(payload + 5, &f64::NAN.to_le_bytes()),
        ),
        (
            "machine state fatal".to_string(),
            forge(payload + 1, &7u32.to_le_bytes()),
        ),
    ];
    if last_real {
        let at = valid.len().saturating_sub(16);
        cases.push((
            "the model's last saved Real = NaN".to_string(),
            forge(at, &f64::NAN.to_le_bytes()),
        ));
    }
    let unique = |value: f64, name: &str| -> Result<usize, String> {
        let bytes = value.to_le_bytes();
        let found: Vec<usize> = (payload..valid.len().saturating_sub(8))
            .filter(|&at| valid[at..at + 8] == bytes)
            .collect();
        match found[..] {
            [at] => Ok(at),
            _ => Err(format!(
                "{name} = {value} is in the serialized state {} times, expected once",
                found.len()
            )),
        }
    };
    for &name in variables {
        let value = get(subject, &mut instance, name)?;
        let at = unique(value, name)?;
        cases.push((format!("{name} = NaN"), forge(at, &f64::NAN.to_le_bytes())));
    }
    for (&(name, invalid), &value) in parameters.iter().zip(&marked) {
        let at = unique(value, name)?;
        cases.push((
            format!("{name} = {invalid}"),
            forge(at, &invalid.to_le_bytes()),
        ));
    }
    for (what, bytes) in cases {
        let what = format!("a forged serialized state ({what}, checksum recomputed)");
        let output_before = get(subject, &mut instance, spec.output)?;
        expect_error(&what, instance.deserialize_fmu_state(&bytes), &instance)?;
        let output_after = get(subject, &mut instance, spec.output)?;
        if output_after.to_bits() != output_before.to_bits() {
            return Err(format!(
                "{what}: {} changed from {output_before} to {output_after}",
                spec.output
            ));
        }
        if continuation(&mut instance)? != expected {
            return Err(format!(
                "{what}: the state saved before continues differently"
            ));
        }
        instance.set_fmu_state(&kept).map_err(fail)?;
    }
    let restored = instance
        .deserialize_fmu_state(&valid)
        .map_err(|e| format!("the unforged state: {e}"))?;
    instance.free_fmu_state(restored).map_err(fail)?;
    instance.free_fmu_state(kept).map_err(fail)?;
    Ok(())
}

/// Every function of `subject`'s library that takes a component, given an initialized
/// instance of `foreign` (another FMU, loaded in the same process), answers `fmi2Error`
/// (`fmi2FreeInstance` returns nothing and must leave it), and the foreign instance then
/// continues bit for bit like an instance nobody touched. Run under valgrind, it also shows
/// that only the foreign block's first word is read.
pub fn check_foreign_instance(
    subject: &Subject,
    foreign: &Subject,
    foreign_spec: &Spec,
) -> Result<(), String> {
    let h = 0.01;
    let mut victim = foreign.initialized("foreign", None, &[])?;
    let mut untouched = foreign.initialized("untouched", None, &[])?;
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    if bits(run(foreign, foreign_spec, &mut victim, 0.0, h, 3)?)
        != bits(run(foreign, foreign_spec, &mut untouched, 0.0, h, 3)?)
    {
        return Err("two fresh instances of the foreign FMU differ".to_string());
    }
    let (c, _) = victim.raw();
    let f = subject.fmu.functions();
    let Some(StateFunctions {
        get: get_state,
        set: set_state,
        free: free_state,
        size: state_size,
        serialize,
        deserialize,
    }) = StateFunctions::of(f)
    else {
        return Err(
            "the foreign-instance check calls the FMU-state functions; this FMU lacks some"
                .to_string(),
        );
    };
    let vr = [0u32];
    let (mut real, mut integer, mut boolean) = ([0.0], [0], [fmi2False]);
    let mut string: [fmi2String; 1] = [ptr::null()];
    let category = c"logAll".as_ptr();
    let mut state: fmi2FMUstate = ptr::null_mut();
    let (mut size, mut bytes) = (0usize, [0 as fmi2Byte; 64]);
    let mut status = fmi2Status::OK;
    let v = vr.as_ptr();
    // SAFETY: `c` is a live component of another FMU, which each function must refuse after
    // reading its first word; every other pointer is to a live local with the announced length.
    let statuses = unsafe {
        [
            (
                "fmi2SetDebugLogging",
                (f.fmi2SetDebugLogging)(c, fmi2True, 1, &category),
            ),
            (
                "fmi2SetupExperiment",
                (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (f.fmi2EnterInitializationMode)(c),
            ),
            (
                "fmi2ExitInitializationMode",
                (f.fmi2ExitInitializationMode)(c),
            ),
            ("fmi2DoStep", (f.fmi2DoStep)(c, 3.0 * h, h, fmi2True)),
            ("fmi2CancelStep", (f.fmi2CancelStep)(c)),
            ("fmi2GetReal", (f.fmi2GetReal)(c, v, 1, real.as_mut_ptr())),
            ("fmi2SetReal", (f.fmi2SetReal)(c, v, 1, real.as_ptr())),
            (
                "fmi2GetInteger",
                (f.fmi2GetInteger)(c, v, 1, integer.as_mut_ptr()),
            ),
            (
                "fmi2SetInteger",
                (f.fmi2SetInteger)(c, v, 1, integer.as_ptr()),
            ),
            (
                "fmi2GetBoolean",
                (f.fmi2GetBoolean)(c, v, 1, boolean.as_mut_ptr()),
            ),
            (
                "fmi2SetBoolean",
                (f.fmi2SetBoolean)(c, v, 1, boolean.as_ptr()),
            ),
            (
                "fmi2GetString",
                (f.fmi2GetString)(c, v, 1, string.as_mut_ptr()),
            ),
            ("fmi2SetString", (f.fmi2SetString)(c, v, 1, string.as_ptr())),
            ("fmi2GetFMUstate", get_state(c, &mut state)),
            ("fmi2SetFMUstate", set_state(c, state)),
            ("fmi2FreeFMUstate", free_state(c, &mut state)),
            (
                "fmi2SerializedFMUstateSize",
                state_size(c, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                serialize(c, state, bytes.as_mut_ptr(), bytes.len()),
            ),
            (
                "fmi2DeSerializeFMUstate",
                deserialize(c, bytes.as_ptr(), bytes.len(), &mut state),
            ),
            (
                "fmi2GetStatus",
                (f.fmi2GetStatus)(c, fmi2StatusKind::DoStepStatus, &mut status),
            ),
            (
                "fmi2GetRealStatus",
                (f.fmi2GetRealStatus)(c, fmi2StatusKind::LastSuccessfulTime, &mut real[0]),
            ),
            (
                "fmi2GetIntegerStatus",
                (f.fmi2GetIntegerStatus)(c, fmi2StatusKind::DoStepStatus, &mut integer[0]),
            ),
            (
                "fmi2GetBooleanStatus",
                (f.fmi2GetBooleanStatus)(c, fmi2StatusKind::Terminated, &mut boolean[0]),
            ),
            (
                "fmi2GetStringStatus",
                (f.fmi2GetStringStatus)(c, fmi2StatusKind::PendingStatus, &mut string[0]),
            ),
            ("fmi2Terminate", (f.fmi2Terminate)(c)),
            ("fmi2Reset", (f.fmi2Reset)(c)),
        ]
    };
    // SAFETY: as above; the foreign instance must survive it.
    unsafe { (f.fmi2FreeInstance)(c) };
    let mut statuses = statuses.to_vec();
    // The optional functions the importer found (our FMUs export them all).
    // SAFETY: as above.
    unsafe {
        if let Some(directional) = f.fmi2GetDirectionalDerivative {
            let status = directional(c, v, 1, v, 1, real.as_ptr(), real.as_mut_ptr());
            statuses.push(("fmi2GetDirectionalDerivative", status));
        }
        if let Some(input_derivatives) = f.fmi2SetRealInputDerivatives {
            let status = input_derivatives(c, v, 1, integer.as_ptr(), real.as_ptr());
            statuses.push(("fmi2SetRealInputDerivatives", status));
        }
        if let Some(output_derivatives) = f.fmi2GetRealOutputDerivatives {
            let status = output_derivatives(c, v, 1, integer.as_ptr(), real.as_mut_ptr());
            statuses.push(("fmi2GetRealOutputDerivatives", status));
        }
    }
    if let Some((name, status)) = statuses.iter().find(|(_, s)| *s != fmi2Status::Error) {
        return Err(format!(
            "{name} given an instance of {} answered {}, not fmi2Error",
            foreign.model_description().model_name,
            status.name()
        ));
    }
    if !state.is_null() {
        return Err("a function handed out an FMU state for a foreign instance".to_string());
    }
    let after = bits(run(foreign, foreign_spec, &mut victim, 3.0 * h, h, 5)?);
    if after != bits(run(foreign, foreign_spec, &mut untouched, 3.0 * h, h, 5)?) {
        return Err(
            "the foreign instance continues differently after the refused calls".to_string(),
        );
    }
    Ok(())
}

/// Environment variables of the cross-process check.
const CHILD_STATE: &str = "FMU_CONFORMANCE_CHILD_STATE";
const CHILD_OUTPUT: &str = "FMU_CONFORMANCE_CHILD_OUTPUT";
const CROSS_H: f64 = 0.01;
const CROSS_SPLIT: usize = 25;
const CROSS_AFTER: usize = 25;

/// The parent side of the cross-process check: runs, serializes the state at step
/// `CROSS_SPLIT`, has a child process (the test binary itself, running `child_test`) restore it
/// and continue, and compares the child's outputs with its own continuation bit for bit.
pub fn check_state_across_processes(
    subject: &Subject,
    spec: &Spec,
    child_test: &str,
) -> Result<(), String> {
    let mut instance = subject.initialized("parent", None, &[])?;
    run(subject, spec, &mut instance, 0.0, CROSS_H, CROSS_SPLIT)?;
    let state = instance.get_fmu_state().map_err(|e| e.to_string())?;
    let bytes = instance
        .serialize_fmu_state(&state)
        .map_err(|e| e.to_string())?;
    let expected = run(
        subject,
        spec,
        &mut instance,
        CROSS_SPLIT as f64 * CROSS_H,
        CROSS_H,
        CROSS_AFTER,
    )?;

    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (state_file, output_file) = (dir.path().join("state.bin"), dir.path().join("out.txt"));
    std::fs::write(&state_file, &bytes).map_err(|e| e.to_string())?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let status = std::process::Command::new(exe)
        .args([
            child_test,
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_STATE, &state_file)
        .env(CHILD_OUTPUT, &output_file)
        // The child's own test summary would read like ours: keep only its errors.
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| format!("starting the child process: {e}"))?;
    if !status.success() {
        return Err(format!("the child process failed ({status})"));
    }
    let text = std::fs::read_to_string(&output_file).map_err(|e| format!("child output: {e}"))?;
    let child: Vec<u64> = text
        .split_whitespace()
        .map(|w| w.parse::<u64>().map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    let parent: Vec<u64> = expected.into_iter().map(f64::to_bits).collect();
    if child != parent {
        return Err(format!(
            "the state restored in another process continues differently: {} of {} outputs differ",
            child.iter().zip(&parent).filter(|(a, b)| a != b).count()
                + child.len().abs_diff(parent.len()),
            parent.len()
        ));
    }
    Ok(())
}

/// The child side: when started by [`check_state_across_processes`], restores the state and
/// writes its continuation; otherwise (a plain `--ignored` run) does nothing and says so.
pub fn state_across_processes_child(subject: &Subject, spec: &Spec) -> Result<(), String> {
    let (Ok(state_file), Ok(output_file)) =
        (std::env::var(CHILD_STATE), std::env::var(CHILD_OUTPUT))
    else {
        return Ok(());
    };
    let bytes = std::fs::read(&state_file).map_err(|e| e.to_string())?;
    let mut instance = subject.initialized("child", None, &[])?;
    let state = instance
        .deserialize_fmu_state(&bytes)
        .map_err(|e| e.to_string())?;
    instance.set_fmu_state(&state).map_err(|e| e.to_string())?;
    let outputs = run(
        subject,
        spec,
        &mut instance,
        CROSS_SPLIT as f64 * CROSS_H,
        CROSS_H,
        CROSS_AFTER,
    )?;
    let text: Vec<String> = outputs.iter().map(|v| v.to_bits().to_string()).collect();
    std::fs::write(&output_file, text.join(" ")).map_err(|e| e.to_string())
}

/// Emits the `#[test]` functions of every check above for one FMU: `subject` is an expression
/// that builds the [`Subject`] (evaluated in each test), `spec` a [`Spec`].
///
/// ```ignore
/// fmu_conformance::c_abi_tests!(subject(), SPEC);
/// ```
#[macro_export]
macro_rules! c_abi_tests {
    ($subject:expr, $spec:expr) => {
        #[test]
        fn instantiate_refuses_wrong_guid_model_exchange_and_null_callbacks() {
            $crate::check_instantiate_refusals(&$subject).unwrap();
        }

        #[test]
        fn model_exchange_follows_its_state_machine_and_refuses_misuse() {
            $crate::model_exchange::check_model_exchange(&$subject).unwrap();
        }

        #[test]
        fn the_state_machine_refuses_calls_in_the_wrong_state() {
            $crate::check_state_machine(&$subject, &$spec).unwrap();
        }

        #[test]
        fn every_misuse_is_an_error_and_the_instance_survives_reset() {
            $crate::check_misuse(&$subject, &$spec).unwrap();
        }

        #[test]
        fn huge_inputs_never_give_a_non_finite_value_with_ok() {
            $crate::check_huge_inputs(&$subject, &$spec).unwrap();
        }

        #[test]
        fn a_bad_parameter_is_refused_at_initialization() {
            $crate::check_invalid_parameter(&$subject, &$spec).unwrap();
        }

        #[test]
        fn fmu_state_gives_bit_identical_continuations() {
            $crate::check_fmu_state(&$subject, &$spec).unwrap();
        }

        #[test]
        fn forged_fmu_states_are_refused_and_nothing_is_lost() {
            $crate::check_forged_states(&$subject, &$spec).unwrap();
        }

        #[test]
        fn serialized_state_restores_in_another_process() {
            $crate::check_state_across_processes(&$subject, &$spec, "child_process_continuation")
                .unwrap();
        }

        /// Run by `serialized_state_restores_in_another_process` in a child process.
        #[test]
        #[ignore = "started by serialized_state_restores_in_another_process"]
        fn child_process_continuation() {
            $crate::state_across_processes_child(&$subject, &$spec).unwrap();
        }
    };
}
