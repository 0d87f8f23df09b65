//! The importer against a third-party FMU: `ImporterProbe`, built by pythonfmu (its binary is
//! pythonfmu's C++ wrapper embedding Python). The FMUs are built by
//! `tests/data/pythonfmu/build.sh VENV_PYTHON OUTDIR`; set `ORCHESTRATOR_TEST_PYTHONFMU_DIR=OUTDIR`
//! to run these tests (they print "skipped" otherwise).
//!
//! The probe's behaviour (see `tests/data/pythonfmu/ImporterProbe.py`) is simple enough to predict
//! every output exactly: `x += gain * u * h` while `enabled`, `steps += increment`,
//! `above = x > limit` (a warning is logged when it becomes true), `summary = f"{label}:{steps}"`,
//! a step ending after `fail_at` fails (mode 1: fmi2Discard, mode 2: a Python exception, which
//! pythonfmu reports as fmi2Fatal).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

use fmi_import::{
    CallTrace, CallTraceStyle, FmiErrorKind, Fmu, FmuOptions, Instance, InstantiateOptions,
    preload_global_library,
};
use fmi2_abi::fmi2Status;

const DIR_VARIABLE: &str = "ORCHESTRATOR_TEST_PYTHONFMU_DIR";

/// The directory of the built FMUs, with libpython preloaded; `None` (and a printed reason) when
/// the variable is not set.
fn pythonfmu_dir() -> Option<PathBuf> {
    static PRELOADED: OnceLock<Result<(), String>> = OnceLock::new();
    let Some(dir) = std::env::var_os(DIR_VARIABLE) else {
        eprintln!(
            "skipped: {DIR_VARIABLE} not set (build the FMUs with \
             orchestrator/import/tests/data/pythonfmu/build.sh VENV_PYTHON OUTDIR and set it to OUTDIR)"
        );
        return None;
    };
    let dir = PathBuf::from(dir);
    let preloaded = PRELOADED.get_or_init(|| {
        let libpython = std::fs::read_to_string(dir.join("libpython.txt")).map_err(|e| {
            format!(
                "{}: {e} (run build.sh)",
                dir.join("libpython.txt").display()
            )
        })?;
        preload_global_library(std::path::Path::new(libpython.trim())).map_err(|e| e.to_string())
    });
    if let Err(error) = preloaded {
        panic!("{DIR_VARIABLE} is set but libpython cannot be loaded: {error}");
    }
    Some(dir)
}

/// Serializes the tests of this file. pythonfmu's binary starts an embedded Python interpreter
/// on a worker thread when its first instance is created; two *copies* of the library (two
/// `Fmu::open`s, hence two extraction directories) creating their first instances at the same
/// time crash inside Python (seen: SIGSEGV in `PyErr_Occurred` during interpreter start-up).
/// Instances of one copy may run in parallel (see the threads test), and copies created one
/// after the other coexist.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static SERIAL: Mutex<()> = Mutex::new(());
    SERIAL
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Records the `log` crate's records (FMU messages are routed there) for the assertions.
struct CapturingLogger {
    records: Mutex<Vec<(log::Level, String, String)>>,
}

impl log::Log for CapturingLogger {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        let mut records = self.records.lock().unwrap();
        records.push((
            record.level(),
            record.target().to_owned(),
            record.args().to_string(),
        ));
    }
    fn flush(&self) {}
}

fn logger() -> &'static CapturingLogger {
    static LOGGER: OnceLock<&'static CapturingLogger> = OnceLock::new();
    LOGGER.get_or_init(|| {
        let logger: &'static CapturingLogger = Box::leak(Box::new(CapturingLogger {
            records: Mutex::new(Vec::new()),
        }));
        log::set_logger(logger).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
        logger
    })
}

fn logged(target: &str, level: log::Level, contains: &str) -> bool {
    logger()
        .records
        .lock()
        .unwrap()
        .iter()
        .any(|(l, t, m)| *l == level && t == target && m.contains(contains))
}

/// A call trace that collects its lines.
fn collecting_trace(style: CallTraceStyle) -> (CallTrace, Arc<Mutex<Vec<String>>>) {
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&lines);
    let trace = CallTrace::new(style, move |instance, line| {
        sink.lock().unwrap().push(format!("[{instance}] {line}"));
    });
    (trace, lines)
}

fn open_probe(dir: &std::path::Path) -> Fmu {
    Fmu::open(&dir.join("ImporterProbe.fmu")).unwrap()
}

/// pythonfmu's model descriptions leave outputs with `initial="calculated"` out of
/// ModelStructure/InitialUnknowns, which FMI 2.0 requires: a warning (FMPy and fmusim run such
/// FMUs), so they open by default and the warnings say what is wrong.
#[test]
fn a_pythonfmu_model_description_opens_by_default_with_its_warnings() {
    let Some(dir) = pythonfmu_dir() else {
        return;
    };
    let fmu = Fmu::open(&dir.join("ImporterProbe.fmu")).unwrap();
    let warnings = fmu.model_description_warnings();
    assert!(
        warnings
            .iter()
            .any(|w| w.rule == model_description::Rule::InitialUnknowns),
        "{warnings:?}"
    );
    assert!(warnings.iter().all(|w| !w.is_error()));
    let line = fmu.model_description_warning_line().unwrap();
    assert!(
        line.contains("model-description warning") && line.contains("orchestrator info lists"),
        "{line}"
    );
    // Unchecked (FMPy's validate=False), nothing is kept.
    let unchecked = Fmu::open_with(
        &dir.join("ImporterProbe.fmu"),
        FmuOptions {
            check_model_description: false,
        },
    )
    .unwrap();
    assert!(unchecked.model_description_warnings().is_empty());
}

/// Value references by name, from the model description.
struct Vrs {
    gain: u32,
    limit: u32,
    increment: u32,
    label: u32,
    fail_at: u32,
    fail_mode: u32,
    u: u32,
    enabled: u32,
    x: u32,
    steps: u32,
    above: u32,
    summary: u32,
}

fn vrs(fmu: &Fmu) -> Vrs {
    let vr = |name: &str| {
        fmu.model_description()
            .model_variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    };
    Vrs {
        gain: vr("gain"),
        limit: vr("limit"),
        increment: vr("increment"),
        label: vr("label"),
        fail_at: vr("fail_at"),
        fail_mode: vr("fail_mode"),
        u: vr("u"),
        enabled: vr("enabled"),
        x: vr("x"),
        steps: vr("steps"),
        above: vr("above"),
        summary: vr("summary"),
    }
}

#[test]
fn the_probe_simulates_with_every_type_and_a_traced_call_log() {
    let Some(dir) = pythonfmu_dir() else { return };
    let _serial = serial();
    let _ = logger();
    let fmu = open_probe(&dir);
    assert_eq!(fmu.model_identifier(), "ImporterProbe");
    assert_eq!(fmu.model_description().model_variables.len(), 12);
    assert!(fmu.co_simulation().unwrap().can_get_and_set_fmu_state);
    assert!(
        fmu.resource_uri().starts_with("file:///"),
        "{}",
        fmu.resource_uri()
    );
    assert!(
        fmu.resource_uri().ends_with("/resources"),
        "{}",
        fmu.resource_uri()
    );
    assert!(
        fmu.unpack_dir()
            .join("resources/ImporterProbe.py")
            .is_file()
    );
    let unpack_dir = fmu.unpack_dir().to_path_buf();
    let v = vrs(&fmu);

    let (trace, lines) = collecting_trace(CallTraceStyle::Fmusim);
    let mut probe = Instance::instantiate_with(
        &fmu,
        "probe",
        InstantiateOptions {
            visible: false,
            logging_on: true,
            call_trace: Some(trace),
        },
    )
    .unwrap();
    probe.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    // Parameters: fixed before initialization, tunable ones any time.
    probe.set_real(&[v.gain], &[3.0]).unwrap();
    probe.set_integer(&[v.increment], &[2]).unwrap();
    probe.set_string(&[v.label], &["abc"]).unwrap();
    probe.enter_initialization_mode().unwrap();
    probe.exit_initialization_mode().unwrap();

    let mut summary = vec![String::new()];
    probe.get_string(&[v.summary], &mut summary).unwrap();
    assert_eq!(summary, ["probe:0"]);
    let mut limit = [0.0];
    probe.get_real(&[v.limit], &mut limit).unwrap();
    assert_eq!(limit, [1.0]);

    // 10 steps of h = 0.1 with u = 0.5: x grows by 3 * 0.5 * 0.1 per step (same operations as
    // the Python code, so the comparison is exact).
    let h = 0.1;
    let mut expected_x = 0.0f64;
    let mut t = 0.0;
    probe.set_real(&[v.u], &[0.5]).unwrap();
    for n in 1..=10i32 {
        probe.do_step(t, h, true).unwrap();
        t += h;
        expected_x += 3.0 * 0.5 * h;
        let (mut x, mut steps, mut above) = ([0.0], [0], [false]);
        probe.get_real(&[v.x], &mut x).unwrap();
        probe.get_integer(&[v.steps], &mut steps).unwrap();
        probe.get_boolean(&[v.above], &mut above).unwrap();
        probe.get_string(&[v.summary], &mut summary).unwrap();
        assert_eq!(x[0], expected_x, "x after step {n}");
        assert_eq!(steps[0], 2 * n);
        assert_eq!(above[0], expected_x > 1.0, "above after step {n}");
        assert_eq!(summary[0], format!("abc:{}", 2 * n));
    }
    // The crossing warning (pythonfmu logs it with fmi2Warning) reached `log` as a warning of
    // this instance, and is the instance's last message.
    assert!(logged("fmu::probe", log::Level::Warn, "crossed limit=1.0"));
    assert!(
        probe
            .last_logged_message()
            .unwrap()
            .contains("crossed limit=1.0")
    );

    // Booleans in: disabled, x holds while steps go on.
    probe.set_boolean(&[v.enabled], &[false]).unwrap();
    probe.do_step(t, h, true).unwrap();
    t += h;
    let mut values = [0.0, 0.0];
    probe.get_real(&[v.x, v.limit], &mut values).unwrap();
    assert_eq!(values, [expected_x, 1.0]);
    let mut flags = [true, true];
    probe
        .get_boolean(&[v.enabled, v.above], &mut flags)
        .unwrap();
    assert_eq!(flags, [false, true]);
    probe.set_boolean(&[v.enabled], &[true]).unwrap();

    // Length mismatches are refused before the FMU is called: the trace does not grow.
    let calls_before = lines.lock().unwrap().len();
    let error = probe.get_real(&[v.x, v.limit], &mut [0.0]).unwrap_err();
    assert_eq!(
        error.kind(),
        &FmiErrorKind::LengthMismatch {
            value_references: 2,
            values: 1
        }
    );
    assert!(
        error
            .to_string()
            .contains("probe (ImporterProbe): fmi2GetReal not called"),
        "{error}"
    );
    assert!(probe.set_boolean(&[v.enabled], &[true, false]).is_err());
    assert!(probe.set_string(&[v.label, v.summary], &["one"]).is_err());
    assert_eq!(lines.lock().unwrap().len(), calls_before);

    // The trace, in fmusim's format.
    {
        let lines = lines.lock().unwrap();
        let guid = &fmu.model_description().guid;
        let first = &lines[0];
        assert!(
            first.starts_with(&format!(
                "[probe] fmi2Instantiate(instanceName=\"probe\", fmuType=1, fmuGUID=\"{guid}\", \
                 fmuResourceLocation=\"{}\", functions={{logger=0x",
                fmu.resource_uri()
            )),
            "{first}"
        );
        assert!(
            first.ends_with(", visible=0, loggingOn=1) -> OK"),
            "{first}"
        );
        for expected in [
            "[probe] fmi2SetupExperiment(toleranceDefined=0, tolerance=0, startTime=0, stopTimeDefined=1, stopTime=10) -> OK",
            "[probe] fmi2SetReal(vr={0}, nvr=1, value={3}) -> OK",
            "[probe] fmi2SetString(vr={3}, nvr=1, value={\"abc\"}) -> OK",
            "[probe] fmi2EnterInitializationMode() -> OK",
            "[probe] fmi2GetString(vr={11}, nvr=1, value={\"probe:0\"}) -> OK",
            "[probe] fmi2DoStep(currentCommunicationPoint=0, communicationStepSize=0.1, noSetFMUStatePriorToCurrentPoint=1) -> OK",
            "[probe] fmi2DoStep(currentCommunicationPoint=0.2, communicationStepSize=0.1, noSetFMUStatePriorToCurrentPoint=1) -> OK",
            "[probe] fmi2GetReal(vr={8}, nvr=1, value={0.15}) -> OK",
            "[probe] fmi2GetBoolean(vr={7, 10}, nvr=2, value={0, 1}) -> OK",
            "[probe] fmi2SetBoolean(vr={7}, nvr=1, value={0}) -> OK",
        ] {
            assert!(
                lines.iter().any(|line| line == expected),
                "missing: {expected}\n{lines:#?}"
            );
        }
    }

    // FMU state: save, run on, restore; serialize, restore from the bytes.
    let mut x = [0.0];
    probe.get_real(&[v.x], &mut x).unwrap();
    let saved_x = x[0];
    let saved_t = t;
    let state = probe.get_fmu_state().unwrap();
    for _ in 0..3 {
        probe.do_step(t, h, false).unwrap();
        t += h;
    }
    probe.get_real(&[v.x], &mut x).unwrap();
    assert!(x[0] > saved_x);
    probe.set_fmu_state(&state).unwrap();
    probe.get_real(&[v.x], &mut x).unwrap();
    assert_eq!(x[0], saved_x);
    let bytes = probe.serialize_fmu_state(&state).unwrap();
    assert!(!bytes.is_empty());
    probe.free_fmu_state(state).unwrap();
    probe.do_step(saved_t, h, false).unwrap();
    let restored = probe.deserialize_fmu_state(&bytes).unwrap();
    probe.set_fmu_state(&restored).unwrap();
    probe.get_real(&[v.x], &mut x).unwrap();
    assert_eq!(x[0], saved_x);
    let mut steps = [0];
    probe.get_integer(&[v.steps], &mut steps).unwrap();
    assert_eq!(steps[0], 22);
    // Dropped, not freed: the instance frees it at its next call.
    drop(restored);
    probe.get_integer(&[v.steps], &mut steps).unwrap();
    assert!(
        lines
            .lock()
            .unwrap()
            .iter()
            .filter(|l| l.contains("fmi2FreeFMUstate("))
            .count()
            == 2,
        "{:#?}",
        lines.lock().unwrap()
    );

    // fmi2Discard: the FMU refuses the step and says why.
    probe.set_real(&[v.fail_at], &[saved_t + 0.05]).unwrap();
    let error = probe.do_step(saved_t, h, true).unwrap_err();
    assert!(error.is_discard(), "{error}");
    assert_eq!(error.function(), "fmi2DoStep");
    let message = error.to_string();
    assert!(
        message.starts_with("probe (ImporterProbe): fmi2DoStep returned fmi2Discard; the FMU logged: \"probe fails as asked at t="),
        "{message}"
    );
    assert!(logged(
        "fmu::probe",
        log::Level::Error,
        "probe fails as asked"
    ));
    // Not fatal: the instance goes on once the cause is removed.
    probe.set_real(&[v.fail_at], &[-1.0]).unwrap();
    probe.do_step(saved_t, h, true).unwrap();

    probe.terminate().unwrap();
    drop(probe);
    assert!(lines.lock().unwrap().last().unwrap() == "[probe] fmi2FreeInstance() -> OK");
    // The extraction directory lives as long as the Fmu.
    assert!(unpack_dir.is_dir());
    drop(fmu);
    assert!(!unpack_dir.exists(), "{} not removed", unpack_dir.display());
}

#[test]
fn a_fatal_error_stops_all_further_calls() {
    let Some(dir) = pythonfmu_dir() else { return };
    let _serial = serial();
    let fmu = open_probe(&dir);
    let v = vrs(&fmu);
    let (trace, lines) = collecting_trace(CallTraceStyle::Fmusim);
    let mut probe = Instance::instantiate_with(
        &fmu,
        "doomed",
        InstantiateOptions {
            visible: false,
            logging_on: true,
            call_trace: Some(trace),
        },
    )
    .unwrap();
    probe.setup_experiment(None, 0.0, None).unwrap();
    probe.enter_initialization_mode().unwrap();
    probe.exit_initialization_mode().unwrap();
    probe.set_integer(&[v.fail_mode], &[2]).unwrap();
    probe.set_real(&[v.fail_at], &[0.0]).unwrap();
    let error = probe.do_step(0.0, 0.1, true).unwrap_err();
    assert_eq!(error.status(), Some(fmi2Status::Fatal), "{error}");
    let message = error.to_string();
    assert!(
        message.contains("doomed (ImporterProbe): fmi2DoStep returned fmi2Fatal"),
        "{message}"
    );
    assert!(
        message.contains("probe raised as asked at t=0"),
        "{message}"
    );
    assert!(probe.is_fatal());

    let calls = lines.lock().unwrap().len();
    let error = probe.get_real(&[v.x], &mut [0.0]).unwrap_err();
    assert_eq!(error.kind(), &FmiErrorKind::AfterFatal);
    assert_eq!(
        error.to_string(),
        "doomed (ImporterProbe): fmi2GetReal not called: an earlier call returned fmi2Fatal"
    );
    assert!(probe.terminate().is_err());
    drop(probe);
    // Neither the calls after Fatal nor fmi2FreeInstance reached the FMU.
    assert_eq!(lines.lock().unwrap().len(), calls);
}

#[test]
fn instances_run_on_other_threads_and_trace_in_fmpy_style() {
    let Some(dir) = pythonfmu_dir() else { return };
    let _serial = serial();
    let fmu = Arc::new(open_probe(&dir));
    let v = vrs(&fmu);
    let workers: Vec<_> = (0..2)
        .map(|k| {
            let fmu = Arc::clone(&fmu);
            let (trace, lines) = collecting_trace(CallTraceStyle::Fmpy);
            let mut instance = Instance::instantiate_with(
                &fmu,
                &format!("worker{k}"),
                InstantiateOptions {
                    call_trace: Some(trace),
                    ..InstantiateOptions::default()
                },
            )
            .unwrap();
            let (u, x) = (v.u, v.x);
            // The instance moves to its thread (Instance is Send).
            std::thread::spawn(move || {
                instance.setup_experiment(None, 0.0, None).unwrap();
                instance.enter_initialization_mode().unwrap();
                instance.exit_initialization_mode().unwrap();
                instance.set_real(&[u], &[f64::from(k + 1)]).unwrap();
                let mut t = 0.0;
                for _ in 0..50 {
                    instance.do_step(t, 0.01, true).unwrap();
                    t += 0.01;
                }
                let mut value = [0.0];
                instance.get_real(&[x], &mut value).unwrap();
                drop(instance);
                (value[0], lines)
            })
        })
        .collect();
    for (k, worker) in workers.into_iter().enumerate() {
        let (x, lines) = worker.join().unwrap();
        let mut expected = 0.0;
        for _ in 0..50 {
            expected += 2.0 * f64::from(k as u32 + 1) * 0.01;
        }
        assert_eq!(x, expected, "worker {k}");
        let lines = lines.lock().unwrap();
        let name = format!("[worker{k}] ");
        let instantiate = &lines[0];
        assert!(
            instantiate.starts_with(&format!(
                "{name}fmi2Instantiate(instanceName=\"worker{k}\", fmuType=1, guid=\""
            )),
            "{instantiate}"
        );
        assert!(
            instantiate.contains(", callbacks=fmi2CallbackFunctions(logger=0x"),
            "{instantiate}"
        );
        assert!(
            instantiate.contains("visible=False, loggingOn=False) -> 0x"),
            "{instantiate}"
        );
        // FMPy: fmi2DoStep(c=0x55e047c26360, currentCommunicationPoint=0.0, communicationStepSize=0.2,
        // noSetFMUStatePriorToCurrentPoint=1) -> OK
        let step = lines.iter().find(|l| l.contains("fmi2DoStep(")).unwrap();
        let component = step.split("c=").nth(1).unwrap().split(',').next().unwrap();
        assert!(component.starts_with("0x") && component.len() > 2, "{step}");
        assert_eq!(
            step,
            &format!(
                "{name}fmi2DoStep(c={component}, currentCommunicationPoint=0.0, communicationStepSize=0.01, noSetFMUStatePriorToCurrentPoint=1) -> OK"
            )
        );
        assert!(lines.contains(&format!(
            "{name}fmi2SetReal(c={component}, vr=[6], nvr=1, value=[{}.0]) -> OK",
            k + 1
        )));
        assert_eq!(
            lines.last().unwrap(),
            &format!("{name}fmi2FreeInstance(c={component})")
        );
    }
}

#[test]
fn two_extracted_copies_live_side_by_side_and_clean_up_separately() {
    let Some(dir) = pythonfmu_dir() else { return };
    let _serial = serial();
    let first = open_probe(&dir);
    let second = open_probe(&dir);
    assert_ne!(first.unpack_dir(), second.unpack_dir());
    let v = vrs(&first);
    let mut a = Instance::instantiate(&first, "a", false, true).unwrap();
    let mut b = Instance::instantiate(&second, "b", false, true).unwrap();
    for instance in [&mut a, &mut b] {
        instance.setup_experiment(None, 0.0, None).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
    }
    b.set_integer(&[v.increment], &[5]).unwrap();
    for k in 0..10 {
        a.do_step(f64::from(k) * 0.1, 0.1, true).unwrap();
        b.do_step(f64::from(k) * 0.1, 0.1, true).unwrap();
    }
    // The first copy goes away (instance, library, directory); the second is unaffected.
    let first_dir = first.unpack_dir().to_path_buf();
    drop(a);
    drop(first);
    assert!(!first_dir.exists());
    b.do_step(1.0, 0.1, true).unwrap();
    let mut summary = vec![String::new()];
    b.get_string(&[v.summary], &mut summary).unwrap();
    assert_eq!(summary, ["probe:55"]);
}

#[test]
fn undeclared_capabilities_are_refused_without_calling_the_fmu() {
    let Some(dir) = pythonfmu_dir() else { return };
    let _serial = serial();
    // An extracted copy whose model description no longer declares the FMU-state capabilities.
    let extracted = tempfile::tempdir().unwrap();
    let mut archive =
        zip::ZipArchive::new(std::fs::File::open(dir.join("ImporterProbe.fmu")).unwrap()).unwrap();
    archive.extract(extracted.path()).unwrap();
    let description = extracted.path().join("modelDescription.xml");
    let xml = std::fs::read_to_string(&description).unwrap();
    let edited = xml
        .replace(
            "canGetAndSetFMUstate=\"true\"",
            "canGetAndSetFMUstate=\"false\"",
        )
        .replace(
            "canSerializeFMUstate=\"true\"",
            "canSerializeFMUstate=\"false\"",
        );
    assert_ne!(xml, edited);
    std::fs::write(&description, edited).unwrap();

    let fmu = Fmu::open_dir(extracted.path()).unwrap();
    assert_eq!(fmu.unpack_dir(), extracted.path());
    let (trace, lines) = collecting_trace(CallTraceStyle::Fmusim);
    let mut probe = Instance::instantiate_with(
        &fmu,
        "stateless",
        InstantiateOptions {
            visible: false,
            logging_on: true,
            call_trace: Some(trace),
        },
    )
    .unwrap();
    let calls = lines.lock().unwrap().len();
    let error = probe.get_fmu_state().unwrap_err();
    assert_eq!(
        error.kind(),
        &FmiErrorKind::Unsupported("canGetAndSetFMUstate")
    );
    assert_eq!(
        error.to_string(),
        "stateless (ImporterProbe): fmi2GetFMUstate not called: the model description does not \
         declare canGetAndSetFMUstate=\"true\""
    );
    let error = probe.deserialize_fmu_state(b"{}").unwrap_err();
    assert_eq!(
        error.kind(),
        &FmiErrorKind::Unsupported("canSerializeFMUstate")
    );
    assert_eq!(lines.lock().unwrap().len(), calls);
    drop(probe);
    drop(fmu);
    // open_dir leaves the caller's directory in place.
    assert!(description.is_file());
}
