//! Fixed-step Jacobi (see [`Algorithm::Jacobi`]).
//!
//! The buffer holds every output as read right after the previous step (after initialization:
//! the initial exchange). At each t_k:
//! 1. signals are evaluated at t_k, and t_k is recorded;
//! 2. every component gets all its inputs from the buffer (one batch);
//! 3. every component steps from t_k with h;
//! 4. every component's outputs are read into the buffer: its outputs at t_{k+1}, computed from
//!    the inputs of t_k.
//!
//! With threads, steps 2-4 of each component run in parallel: on persistent worker threads, one
//! per component but the last, which the main thread steps itself. The main thread gathers the
//! inputs before and stores the outputs after, between two barriers, so the values are identical
//! to the sequential run.
//!
//! [`Algorithm::Jacobi`]: super::Algorithm::Jacobi

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use super::algorithm::MasterAlgorithm;
use super::buffers::{Buffers, InputValues};
use super::error::MasterError;
use super::plan::{Plan, UnitPlan};
use super::recorder::Recorder;
use super::settings::TimeGrid;
use super::unit::CoSimulationUnit;

/// Sequential Jacobi; its batch layout: per component, the values of all its inputs.
pub(crate) struct Jacobi {
    inputs: Vec<InputValues>,
}

impl Jacobi {
    pub fn new(plan: &Plan) -> Self {
        Self {
            inputs: plan.units.iter().map(|io| io.all.values()).collect(),
        }
    }
}

/// Jacobi with the components stepping in parallel (see [`run_threaded`]); its batch layout
/// lives in the per-thread exchange slots, built when the run starts.
pub(crate) struct JacobiThreads;

impl<U: CoSimulationUnit + Send> MasterAlgorithm<U> for Jacobi {
    fn run(
        &mut self,
        units: &mut [U],
        plan: &Plan,
        buffers: &mut Buffers,
        grid: &TimeGrid,
        recorder: &mut Recorder<'_>,
    ) -> Result<(), MasterError> {
        run(units, plan, &mut self.inputs, buffers, grid, recorder)
    }
}

impl<U: CoSimulationUnit + Send> MasterAlgorithm<U> for JacobiThreads {
    fn run(
        &mut self,
        units: &mut [U],
        plan: &Plan,
        buffers: &mut Buffers,
        grid: &TimeGrid,
        recorder: &mut Recorder<'_>,
    ) -> Result<(), MasterError> {
        run_threaded(units, plan, buffers, grid, recorder)
    }
}

/// The sequential run from t_0 to t_n (after initialization).
fn run<U: CoSimulationUnit>(
    units: &mut [U],
    plan: &Plan,
    inputs: &mut [InputValues],
    buffers: &mut Buffers,
    grid: &TimeGrid,
    recorder: &mut Recorder<'_>,
) -> Result<(), MasterError> {
    for k in 0..=grid.steps() {
        let t = grid.time(k);
        plan.write_signals(t, buffers);
        recorder.record(k, t, buffers)?;
        if k == grid.steps() {
            break;
        }
        let h = grid.step_size(k);
        for (c, unit) in units.iter_mut().enumerate() {
            let io = &plan.units[c];
            io.all
                .set(unit, buffers, &mut inputs[c])
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t, e))?;
        }
        for (c, unit) in units.iter_mut().enumerate() {
            unit.do_step(t, h)
                .map_err(|e| MasterError::unit(&plan.units[c].name, "fmi2DoStep", t, e))?;
        }
        let t_next = grid.time(k + 1);
        for (c, unit) in units.iter_mut().enumerate() {
            let io = &plan.units[c];
            io.outputs
                .get(unit, buffers)
                .map_err(|(call, e)| MasterError::unit(&io.name, call, t_next, e))?;
        }
    }
    Ok(())
}

/// What the main thread and one worker exchange each step.
struct WorkerIo {
    inputs: InputValues,
    outputs: InputValues,
    t: f64,
    h: f64,
    failure: Option<MasterError>,
}

/// A reusable barrier that spins briefly before yielding. At millisecond steps a step's work is
/// a few microseconds, far less than the cost of parking and waking a thread, which is what
/// `std::sync::Barrier` does.
struct SpinBarrier {
    parties: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    const SPINS_BEFORE_YIELDING: u32 = 2000;

    fn new(parties: usize) -> Self {
        Self {
            parties,
            arrived: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
        }
    }

    fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.parties {
            // Last to arrive: reset for the next round, then release the others.
            self.arrived.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0;
        while self.generation.load(Ordering::Acquire) == generation {
            if spins < Self::SPINS_BEFORE_YIELDING {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Sets the inputs, steps and reads the outputs of one component (the work of one thread).
fn step_one<U: CoSimulationUnit>(
    unit: &mut U,
    io: &UnitPlan,
    inputs: &InputValues,
    outputs: &mut InputValues,
    t: f64,
    h: f64,
) -> Result<(), MasterError> {
    io.all
        .apply(unit, inputs)
        .map_err(|(call, e)| MasterError::unit(&io.name, call, t, e))?;
    unit.do_step(t, h)
        .map_err(|e| MasterError::unit(&io.name, "fmi2DoStep", t, e))?;
    io.outputs
        .get_into(
            unit,
            &mut outputs.real,
            &mut outputs.integer,
            &mut outputs.boolean,
        )
        .map_err(|(call, e)| MasterError::unit(&io.name, call, t + h, e))
}

/// [`step_one`], with a panic of the unit turned into an error: a panicking unit must not leave
/// the other threads waiting at a barrier forever.
fn step_one_guarded<U: CoSimulationUnit>(unit: &mut U, io: &UnitPlan, slot: &Mutex<WorkerIo>) {
    let mut guard = slot.lock().unwrap_or_else(PoisonError::into_inner);
    let WorkerIo {
        inputs,
        outputs,
        t,
        h,
        failure,
    } = &mut *guard;
    let (t, h) = (*t, *h);
    match catch_unwind(AssertUnwindSafe(|| {
        step_one(unit, io, inputs, outputs, t, h)
    })) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => *failure = Some(e),
        Err(_) => {
            *failure = Some(MasterError::WorkerPanicked {
                component: io.name.clone(),
            });
        }
    }
}

/// The run from t_0 to t_n, the components stepping in parallel: one worker thread per
/// component but the last, which the main thread steps itself between gathering the inputs and
/// storing the outputs.
fn run_threaded<U: CoSimulationUnit + Send>(
    units: &mut [U],
    plan: &Plan,
    buffers: &mut Buffers,
    grid: &TimeGrid,
    recorder: &mut Recorder<'_>,
) -> Result<(), MasterError> {
    let Some((own_unit, worker_units)) = units.split_last_mut() else {
        // No component: nothing steps, the signals are still recorded.
        return run(&mut [] as &mut [U], plan, &mut [], buffers, grid, recorder);
    };
    let slots: Vec<Mutex<WorkerIo>> = plan
        .units
        .iter()
        .map(|io| {
            Mutex::new(WorkerIo {
                inputs: io.all.values(),
                outputs: io.outputs.values(),
                t: 0.0,
                h: 0.0,
                failure: None,
            })
        })
        .collect();
    let Some((own_slot, worker_slots)) = slots.split_last() else {
        return Ok(());
    };
    let own_io = &plan.units[worker_units.len()];
    let start = SpinBarrier::new(worker_units.len() + 1);
    let done = SpinBarrier::new(worker_units.len() + 1);
    let stop = AtomicBool::new(false);

    std::thread::scope(|scope| {
        for ((unit, io), slot) in worker_units.iter_mut().zip(&plan.units).zip(worker_slots) {
            let (start, done, stop) = (&start, &done, &stop);
            scope.spawn(move || {
                loop {
                    start.wait();
                    if stop.load(Ordering::Acquire) {
                        return;
                    }
                    step_one_guarded(unit, io, slot);
                    done.wait();
                }
            });
        }
        let result = (|| {
            for k in 0..=grid.steps() {
                let t = grid.time(k);
                plan.write_signals(t, buffers);
                recorder.record(k, t, buffers)?;
                if k == grid.steps() {
                    break;
                }
                let h = grid.step_size(k);
                for (io, slot) in plan.units.iter().zip(&slots) {
                    let mut guard = slot.lock().unwrap_or_else(PoisonError::into_inner);
                    io.all.gather(buffers, &mut guard.inputs);
                    guard.t = t;
                    guard.h = h;
                }
                start.wait();
                step_one_guarded(own_unit, own_io, own_slot);
                done.wait();
                for (io, slot) in plan.units.iter().zip(&slots) {
                    let mut guard = slot.lock().unwrap_or_else(PoisonError::into_inner);
                    if let Some(failure) = guard.failure.take() {
                        return Err(failure);
                    }
                    io.outputs.store(&guard.outputs, buffers);
                }
            }
            Ok(())
        })();
        // Release the workers, waiting at the start barrier.
        stop.store(true, Ordering::Release);
        start.wait();
        result
    })
}
