//! The Model Exchange master on the real Reference FMUs (`../shared/fmus/`: Dahlquist,
//! BouncingBall, Stair; a test skips, saying so, when they are missing) and on the project's probe
//! FMUs of `tests/me_fmus/`: solutions against analytic ones, convergence orders, state and time
//! events, terminateSimulation, Model-Exchange-only binaries, the fixed-step solvers' limits.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod me_support;

use cosim_master::me::solver::SolverSettings;
use cosim_master::{
    MasterError, ModelExchangeRun, ModelExchangeSettings, OpenSystem, Retain, Signals, Silent,
    Solver,
};
use fmi_import::Fmu;

/// A Model Exchange run of the Reference FMU `identifier`, or `None` when it is missing.
fn run(
    identifier: &str,
    stop: f64,
    interval: f64,
    solver: Solver,
    step: f64,
    rtol: f64,
    start_values: &[(&str, &str)],
) -> Option<ModelExchangeRun> {
    let fmu = me_support::open_reference(identifier, "model_exchange")?;
    Some(run_fmu(
        fmu,
        stop,
        interval,
        solver,
        step,
        rtol,
        start_values,
    ))
}

fn run_fmu(
    fmu: Fmu,
    stop: f64,
    interval: f64,
    solver: Solver,
    step: f64,
    rtol: f64,
    start_values: &[(&str, &str)],
) -> ModelExchangeRun {
    let mut open = OpenSystem::single_fmu(fmu).unwrap();
    for (name, value) in start_values {
        open.set_start_value(0, name, value, "test").unwrap();
    }
    let mut settings = ModelExchangeSettings::new(0.0, stop, interval);
    settings.solver = SolverSettings {
        solver,
        fixed_step: step,
        relative_tolerance: rtol,
        max_step: f64::INFINITY,
    };
    open.run_model_exchange(Signals::new(), settings, false, &mut Silent)
        .unwrap()
}

fn column<'a>(run: &'a ModelExchangeRun, name: &str) -> &'a [f64] {
    run.results
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", run.results.names()))
}

fn dahlquist_error(solver: Solver, step: f64, rtol: f64) -> Option<f64> {
    let run = run("Dahlquist", 10.0, 0.1, solver, step, rtol, &[])?;
    let time = run.results.time();
    assert_eq!(time.len(), 101);
    assert_eq!(time[100], 10.0);
    Some(
        time.iter()
            .zip(column(&run, "Dahlquist.x"))
            .map(|(t, x)| (x - (-t).exp()).abs())
            .fold(0.0, f64::max),
    )
}

#[test]
fn dahlquist_matches_exp_minus_t_with_each_solver_at_its_order() {
    // Dormand-Prince: the global error follows the tolerance asked.
    if me_support::reference_fmu("Dahlquist", "dahlquist_matches_exp_minus_t").is_none() {
        return;
    }
    let dahlquist_error = |solver, step, rtol| dahlquist_error(solver, step, rtol).unwrap();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let error = dahlquist_error(Solver::DormandPrince, 0.1, rtol);
        eprintln!("Dahlquist, Dormand-Prince rtol {rtol:e}: max error {error:e}");
        assert!(error < 10.0 * rtol, "rtol {rtol}: error {error:e}");
    }
    // Euler is first order, RK4 fourth: halving the step halves, resp. divides by 16, the error.
    let (e1, e2) = (
        dahlquist_error(Solver::Euler, 1e-2, 1e-6),
        dahlquist_error(Solver::Euler, 5e-3, 1e-6),
    );
    let order = (e1 / e2).log2();
    eprintln!("Dahlquist, Euler: errors {e1:e} (h = 1e-2), {e2:e} (h = 5e-3), order {order:.3}");
    assert!(
        (order - 1.0).abs() < 0.05,
        "Euler order {order} ({e1:e}, {e2:e})"
    );
    let (e1, e2) = (
        dahlquist_error(Solver::Rk4, 0.1, 1e-6),
        dahlquist_error(Solver::Rk4, 0.05, 1e-6),
    );
    let order = (e1 / e2).log2();
    eprintln!("Dahlquist, RK4: errors {e1:e} (h = 0.1), {e2:e} (h = 0.05), order {order:.3}");
    assert!(
        (order - 4.0).abs() < 0.1,
        "RK4 order {order} ({e1:e}, {e2:e})"
    );
}

#[test]
fn a_parameter_start_value_reaches_the_model() {
    let Some(run) = run(
        "Dahlquist",
        2.0,
        0.5,
        Solver::DormandPrince,
        0.1,
        1e-10,
        &[("k", "2")],
    ) else {
        return;
    };
    let x = column(&run, "Dahlquist.x");
    assert!((x[4] - (-4.0f64).exp()).abs() < 1e-9, "{}", x[4]);
}

/// The analytic bounce times of the ball dropped from h0 at rest, with restitution e, until the
/// rebound speed falls below v_min (then it rests: the last entry is that bounce). The Reference
/// BouncingBall: h0 = 1 m, g = 9.81 m/s^2, e = 0.7, v_min = 0.1 m/s.
fn analytic_bounces(h0: f64, g: f64, e: f64, v_min: f64, stop: f64) -> Vec<f64> {
    let mut t = (2.0 * h0 / g).sqrt();
    let mut speed = g * t;
    let mut times = Vec::new();
    while t <= stop {
        times.push(t);
        speed *= e;
        if speed < v_min {
            break;
        }
        t += 2.0 * speed / g;
    }
    times
}

#[test]
fn bouncing_ball_bounces_at_the_analytic_times_within_a_microsecond() {
    for solver in [Solver::DormandPrince, Solver::Rk4] {
        let Some(run) = run("BouncingBall", 3.0, 0.01, solver, 0.01, 1e-8, &[]) else {
            return;
        };
        let (time, v) = (run.results.time(), column(&run, "BouncingBall.v"));
        // An event is two rows at one instant: before (falling) and after (rising or at rest).
        let bounces: Vec<f64> = (1..time.len())
            .filter(|&i| time[i] == time[i - 1] && v[i - 1] < 0.0 && v[i] >= 0.0)
            .map(|i| time[i])
            .collect();
        let expected = analytic_bounces(1.0, 9.81, 0.7, 0.1, 3.0);
        assert_eq!(
            bounces.len(),
            expected.len(),
            "{solver:?}: {bounces:?} vs {expected:?}"
        );
        let worst = bounces
            .iter()
            .zip(&expected)
            .map(|(found, exact)| (found - exact).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "BouncingBall, {solver:?}: {} bounces, worst time error {worst:e} s, {:?}",
            bounces.len(),
            run.statistics
        );
        for (found, exact) in bounces.iter().zip(&expected) {
            assert!(
                (found - exact).abs() < 1e-6,
                "{solver:?}: bounce at {found}, expected {exact}"
            );
        }
        assert_eq!(run.statistics.state_events, expected.len() as u64);
        // At rest on the floor afterwards (the Reference FMU keeps h at the smallest normal
        // double there).
        let h = column(&run, "BouncingBall.h");
        assert!(
            h[h.len() - 1].abs() <= f64::MIN_POSITIVE,
            "{}",
            h[h.len() - 1]
        );
        assert_eq!(v[v.len() - 1], 0.0);
        assert_eq!(*time.last().unwrap(), 3.0);
    }
}

#[test]
fn stair_steps_at_each_time_event_with_a_row_before_and_after() {
    // The Reference Stair counts 1, 2, ... at each second and asks to terminate when it
    // reaches 10 (at t = 9).
    let Some(run) = run("Stair", 10.0, 0.2, Solver::DormandPrince, 0.2, 1e-6, &[]) else {
        return;
    };
    let (time, counter) = (run.results.time(), column(&run, "Stair.counter"));
    assert_eq!(run.statistics.time_events, 9);
    for k in 1..=8 {
        let t = k as f64;
        let rows: Vec<usize> = (0..time.len()).filter(|&i| time[i] == t).collect();
        assert_eq!(rows.len(), 2, "t = {t}: rows {rows:?}");
        assert_eq!(counter[rows[0]], k as f64, "before the event at {t}");
        assert_eq!(counter[rows[1]], (k + 1) as f64, "after the event at {t}");
    }
    // Between events the counter is floor(t) + 1 at every output point.
    for (t, c) in time.iter().zip(counter) {
        if t.fract() != 0.0 {
            assert_eq!(*c, t.floor() + 1.0, "t = {t}");
        }
    }
}

/// terminateSimulation at the event of t = 9: the run ends there, and its last row is the one
/// before the event, once (FMPy and fmusim write the same rows; issue 15 item 5).
#[test]
fn terminate_simulation_ends_the_run_at_that_event_without_a_row_after_it() {
    let Some(run) = run("Stair", 10.0, 0.5, Solver::DormandPrince, 0.5, 1e-6, &[]) else {
        return;
    };
    assert_eq!(run.statistics.terminated_at, Some(9.0));
    let (time, counter) = (run.results.time(), column(&run, "Stair.counter"));
    assert_eq!(*time.last().unwrap(), 9.0);
    assert_eq!(time.iter().filter(|&&t| t == 9.0).count(), 1);
    assert_eq!(*counter.last().unwrap(), 9.0);
    assert_eq!(run.rows, time.len());
    // 0, 0.5, ..., 9 and a second row at each event of 1..8.
    assert_eq!(time.len(), 19 + 8);
}

/// A closed loop of two FMUs, listed against their feedthrough order: the gain u = -k y (direct
/// feedthrough, no state) before the integrator y' = u that feeds it. Under one solver the loop is
/// y' = -k y, so y = exp(-k t): only if every evaluation runs the integrator first, sets y on the
/// gain and delivers u within the same evaluation.
#[test]
fn a_feedthrough_loop_of_two_fmus_integrates_as_one_continuous_system() {
    let root = tempfile::tempdir().unwrap();
    for identifier in ["Gain", "Integrator"] {
        me_support::pack(root.path(), identifier);
    }
    let ssd = root.path().join("loop.ssd");
    std::fs::write(&ssd, me_support::LOOP_SSD).unwrap();
    let locator = cosim_master::session::locator(&[], vec![]).unwrap();
    let open = OpenSystem::open(&ssd, &locator).unwrap();
    assert_eq!(open.system.order, vec![1, 0], "integrator first");
    let mut settings = ModelExchangeSettings::new(0.0, 2.0, 0.1);
    settings.solver.relative_tolerance = 1e-10;
    let run = open
        .run_model_exchange(Signals::new(), settings, false, &mut Silent)
        .unwrap();
    let (time, y, u) = (
        run.results.time(),
        column(&run, "integrator.y"),
        column(&run, "gain.u"),
    );
    assert_eq!(time.len(), 21);
    for i in 0..time.len() {
        let exact = (-2.0 * time[i]).exp();
        assert!(
            (y[i] - exact).abs() < 1e-9,
            "t = {}: y = {} vs {exact}",
            time[i],
            y[i]
        );
        assert!(
            (u[i] + 2.0 * y[i]).abs() < 1e-15,
            "u = -2 y at t = {}",
            time[i]
        );
    }
}

#[test]
fn an_fmu_without_model_exchange_is_refused_before_any_call() {
    let root = tempfile::tempdir().unwrap();
    let dir = me_support::build(root.path(), "Integrator");
    let xml = dir.join("modelDescription.xml");
    let text = std::fs::read_to_string(&xml).unwrap();
    std::fs::write(
        &xml,
        text.replace(r#"<ModelExchange modelIdentifier="Integrator"/>"#, ""),
    )
    .unwrap();
    let fmu = fmi_import::Fmu::open_dir(&dir).unwrap();
    assert!(fmu.model_exchange_functions().is_none());
    let error = fmi_import::Instance::instantiate_model_exchange(
        &fmu,
        "d",
        fmi_import::InstantiateOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("does not declare <ModelExchange>"),
        "{error}"
    );
    // A Co-Simulation instance has no Model Exchange calls either.
    let mut instance = fmi_import::Instance::instantiate(&fmu, "d", false, false).unwrap();
    let error = instance.set_time(0.0).unwrap_err().to_string();
    assert!(error.contains("fmi2SetTime not called"), "{error}");
}

#[test]
fn an_fmu_whose_time_events_never_advance_is_an_error_not_a_hang() {
    let root = tempfile::tempdir().unwrap();
    let fmu = me_support::open(root.path(), "Stair");
    let mut open = OpenSystem::single_fmu(fmu).unwrap();
    open.set_start_value(0, "stuck", "1", "test").unwrap();
    // Far more events than the guard allows before the model's own terminateSimulation.
    open.set_start_value(0, "counter_max", "1000000", "test")
        .unwrap();
    let error = open
        .run_model_exchange(
            Signals::new(),
            ModelExchangeSettings::new(0.0, 10.0, 0.5),
            false,
            &mut Silent,
        )
        .unwrap_err()
        .to_string();
    assert!(error.contains("without time advancing"), "{error}");
    assert!(error.contains("t = 1"), "{error}");
}

/// A Model-Exchange-only binary (no Co-Simulation function exported, no `<CoSimulation>`): it
/// loads, runs under Model Exchange, and a Co-Simulation instance is refused before any call.
#[test]
fn a_model_exchange_only_binary_loads_and_runs() {
    let root = tempfile::tempdir().unwrap();
    let dir = me_support::build_model_exchange_only(root.path(), "Integrator");
    let fmu = Fmu::open_dir(&dir).unwrap();
    assert!(fmu.co_simulation().is_none());
    assert_eq!(fmu.model_identifier(), "Integrator");
    assert!(fmu.model_exchange_functions().is_some());
    let error = fmi_import::Instance::instantiate(&fmu, "i", false, false)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("declares Model Exchange only") && error.contains("--interface-type me"),
        "{error}"
    );
    // y' = u with u = -0.5 from y(0) = 1.
    let run = run_fmu(fmu, 2.0, 0.5, Solver::Rk4, 0.1, 1e-6, &[("u", "-0.5")]);
    let (time, y) = (run.results.time(), column(&run, "Integrator.y"));
    assert_eq!(time.len(), 5);
    for (t, y) in time.iter().zip(y) {
        assert!((y - (1.0 - 0.5 * t)).abs() < 1e-12, "t = {t}: y = {y}");
    }
}

/// The Reference BouncingBall with its model description edited to Model Exchange only runs as
/// the original does under Model Exchange.
#[test]
fn a_reference_fmu_edited_to_model_exchange_only_runs_as_the_original() {
    let test = "a_reference_fmu_edited_to_model_exchange_only_runs_as_the_original";
    let root = tempfile::tempdir().unwrap();
    let Some(dir) = me_support::reference_dir(root.path(), "BouncingBall", test, |xml| {
        me_support::without(xml, "<CoSimulation", "</CoSimulation>")
    }) else {
        return;
    };
    let edited = Fmu::open_dir(&dir).unwrap();
    assert!(edited.co_simulation().is_none());
    let original = me_support::open_reference("BouncingBall", test).unwrap();
    let settings = |fmu| run_fmu(fmu, 3.0, 0.01, Solver::DormandPrince, 0.01, 1e-8, &[]);
    let (ours, theirs) = (settings(edited), settings(original));
    assert_eq!(ours.results, theirs.results);
    assert!(ours.statistics.state_events > 5);
}

/// An FMU whose `<ModelExchange>` has its own model identifier loads each interface from its
/// own binary (`binaries/linux64/<identifier>.so`): both run as the original; without the Model
/// Exchange binary the FMU still runs as Co-Simulation, and a Model Exchange instance is refused
/// naming the missing binary.
#[test]
fn two_model_identifiers_load_two_binaries() {
    let test = "two_model_identifiers_load_two_binaries";
    let root = tempfile::tempdir().unwrap();
    let Some(dir) = me_support::reference_dir(root.path(), "BouncingBall", test, |xml| {
        xml.replacen(
            r#"<ModelExchange
    modelIdentifier="BouncingBall""#,
            r#"<ModelExchange
    modelIdentifier="BouncingBall_ME""#,
            1,
        )
    }) else {
        return;
    };
    let (platform, extension) = fmi_import::PLATFORM.unwrap();
    let binaries = dir.join("binaries").join(platform);
    let me_binary = binaries.join(format!("BouncingBall_ME.{extension}"));
    std::fs::copy(
        binaries.join(format!("BouncingBall.{extension}")),
        &me_binary,
    )
    .unwrap();
    let fmu = Fmu::open_dir(&dir).unwrap();
    assert_eq!(
        fmu.model_description()
            .model_exchange
            .as_ref()
            .unwrap()
            .model_identifier,
        "BouncingBall_ME"
    );
    assert!(
        fmu.library_path()
            .ends_with(format!("BouncingBall.{extension}"))
    );
    assert!(
        fmu.model_exchange_library_path()
            .unwrap()
            .ends_with(format!("BouncingBall_ME.{extension}"))
    );
    let original = me_support::open_reference("BouncingBall", test).unwrap();
    let me = |fmu| run_fmu(fmu, 3.0, 0.01, Solver::DormandPrince, 0.01, 1e-8, &[]);
    let cs = |fmu: Fmu| {
        let open = OpenSystem::single_fmu(fmu).unwrap();
        let settings = cosim_master::MasterSettings::new(0.0, 3.0, 0.01);
        open.run(Signals::new(), settings, false, &mut Silent)
            .unwrap()
            .results
    };
    assert_eq!(
        me(Fmu::open_dir(&dir).unwrap()).results,
        me(original).results
    );
    let original = me_support::open_reference("BouncingBall", test).unwrap();
    assert_eq!(cs(fmu), cs(original));

    std::fs::remove_file(&me_binary).unwrap();
    let fmu = Fmu::open_dir(&dir).unwrap();
    assert!(fmu.model_exchange_functions().is_none());
    let error = fmi_import::Instance::instantiate_model_exchange(
        &fmu,
        "ball",
        fmi_import::InstantiateOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains(&format!("binaries/{platform}/BouncingBall_ME.{extension}")),
        "{error}"
    );
    assert!(cs(fmu).len() > 300);
}

/// Euler and RK4 have the co-simulation master's limits: a step that is not finite and positive,
/// 10^12 steps or more, or a step below the time's resolution are refused before anything runs,
/// with a message naming the solver and the step.
#[test]
fn fixed_step_solvers_are_refused_beyond_their_limits() {
    let settings = |solver, step: f64, start: f64, stop: f64| {
        let mut settings = ModelExchangeSettings::new(start, stop, (stop - start) / 10.0);
        settings.solver.solver = solver;
        settings.solver.fixed_step = step;
        settings.check()
    };
    let refused = |result: Result<(), MasterError>| match result {
        Err(MasterError::InvalidSettings(message)) => message,
        other => panic!("not refused: {other:?}"),
    };
    let message = refused(settings(Solver::Euler, 1e-300, 0.0, 50.0));
    assert!(
        message.starts_with("euler with the fixed step 1e-300: "),
        "{message}"
    );
    assert!(message.contains("too many"), "{message}");
    let message = refused(settings(Solver::Rk4, 1e-12, 0.0, 1.0));
    assert!(
        message.contains("1e12 steps from 0 to 1: too many"),
        "{message}"
    );
    let message = refused(settings(Solver::Rk4, 1e-3, 1e15, 1e15 + 1.0));
    assert!(message.contains("does not advance the time"), "{message}");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let message = refused(settings(Solver::Euler, bad, 0.0, 1.0));
        assert!(message.contains("finite and positive"), "{message}");
    }
    // Just inside, and Dormand-Prince (adaptive: no fixed step) whatever the step field says.
    assert!(settings(Solver::Rk4, 1e-11, 0.0, 1.0).is_ok());
    assert!(settings(Solver::DormandPrince, 1e-300, 0.0, 50.0).is_ok());
    // The master refuses the same before instantiating anything.
    let Some(fmu) = me_support::open_reference("Dahlquist", "fixed_step_solvers_are_refused")
    else {
        return;
    };
    let open = OpenSystem::single_fmu(fmu).unwrap();
    let mut settings = ModelExchangeSettings::new(0.0, 10.0, 0.1);
    settings.solver.solver = Solver::Euler;
    settings.solver.fixed_step = 1e-300;
    let error = open
        .run_model_exchange(Signals::new(), settings, false, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("euler with the fixed step 1e-300"),
        "{error}"
    );
}

/// A fixed-step solver that makes a state non-finite stops with an error naming the solver, the
/// state and the time (issue 18 item 4): Dahlquist with k = 1e7 under Euler at h = 0.01.
#[test]
fn fixed_step_solvers_refuse_non_finite_states_naming_them() {
    let Some(fmu) = me_support::open_reference("Dahlquist", "fixed_step_solvers_refuse") else {
        return;
    };
    let mut open = OpenSystem::single_fmu(fmu).unwrap();
    open.set_start_value(0, "k", "1e7", "test").unwrap();
    for (solver, name) in [(Solver::Euler, "euler"), (Solver::Rk4, "rk4")] {
        let mut settings = ModelExchangeSettings::new(0.0, 10.0, 0.1);
        settings.solver.solver = solver;
        settings.solver.fixed_step = 0.01;
        let error = open
            .run_model_exchange(Signals::new(), settings, false, &mut Silent)
            .unwrap_err();
        let message = error.to_string();
        assert!(
            message.starts_with(&format!("{name}: the state Dahlquist.x became ")),
            "{message}"
        );
        assert!(message.contains(" at t = "), "{message}");
        // An SessionError carries the master's message; the time is where the state left the
        // finite numbers, within the first second (|1 - k h| = 99999 per step).
        let at: f64 = message
            .split(" at t = ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .unwrap()
            .parse()
            .unwrap();
        assert!(at > 0.0 && at < 1.0, "{message}");
    }
}

/// The results of a run that keeps nothing are streamed, byte for byte those a kept run writes;
/// the output selection is the co-simulation master's; keeping more output points than the
/// memory bound is refused before the run.
#[test]
fn model_exchange_results_stream_on_the_memory_bound() {
    let test = "model_exchange_results_stream_on_the_memory_bound";
    let Some(path) = me_support::reference_fmu("BouncingBall", test) else {
        return;
    };
    let open = OpenSystem::single_fmu(Fmu::open(&path).unwrap()).unwrap();
    let settings = || ModelExchangeSettings::new(0.0, 3.0, 0.01);
    let kept = open
        .run_model_exchange(Signals::new(), settings(), false, &mut Silent)
        .unwrap();
    let mut expected = Vec::new();
    kept.results.write_csv_to(&mut expected).unwrap();
    let mut streamed = Vec::new();
    let mut nothing = settings();
    nothing.retain = Retain::Nothing;
    let options = cosim_master::RunOptions {
        stream: Some(&mut streamed),
        ..cosim_master::RunOptions::default()
    };
    let run = open
        .run_model_exchange_with(Signals::new(), nothing, options, &mut Silent)
        .unwrap();
    assert_eq!(
        String::from_utf8(streamed).unwrap(),
        String::from_utf8(expected).unwrap()
    );
    assert!(run.results.is_empty());
    assert_eq!(run.rows, kept.results.len());
    // A pattern selects as in Co-Simulation; a name that is no variable is refused.
    let mut selected = settings();
    selected.recording = cosim_master::Recording::Patterns(vec!["BouncingBall.?".to_owned()]);
    let run = open
        .run_model_exchange(Signals::new(), selected, false, &mut Silent)
        .unwrap();
    assert_eq!(
        run.results.names(),
        &[
            "time".to_owned(),
            "BouncingBall.h".to_owned(),
            "BouncingBall.v".to_owned()
        ]
    );
    let mut unknown = settings();
    unknown.recording = cosim_master::Recording::Patterns(vec!["BouncingBall.nope".to_owned()]);
    assert!(
        open.run_model_exchange(Signals::new(), unknown, false, &mut Silent)
            .is_err()
    );
    // 10^12 output points of three columns cannot be kept; streamed they can be run.
    let mut huge = ModelExchangeSettings::new(0.0, 1e9, 1e-3);
    let error = open
        .run_model_exchange(Signals::new(), huge.clone(), false, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(error.contains("in memory"), "{error}");
    huge.retain = Retain::Nothing;
    assert!(huge.check().is_ok());
}
