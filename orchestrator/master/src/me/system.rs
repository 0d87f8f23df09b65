//! A Model Exchange system held at one instant for analysis: initialized like a run (parameters,
//! initialization mode, the event iteration), then kept in continuous-time mode so that its
//! right-hand side and Jacobian can be evaluated at any states and open-input values. What
//! linearization and trimming need (`A = df/dx`, `B = df/du`, `C = dy/dx`, `D = dy/du` of
//! [`SystemJacobian`]).
//!
//! An open input is a system input connector or an unconnected component input
//! ([`OpenInput`]); it must not be fed by a signal (a signal would overwrite the value set
//! here at every evaluation).

use fmi_import::AnyInstance as Instance;
use fmi_import::jacobian::JacobianMethod;
use model_description::{BaseType, ModelDescription};
use ssp_system::{ResolvedSystem, Value};

use super::super::buffers::Slot;
use super::super::error::MasterError;
use super::super::gauss_seidel::GaussSeidel;
use super::super::signals::Signals;
use super::jacobian::{OpenInput, SystemJacobian};
use super::{Components, ModelExchangeMaster, ModelExchangeSettings, set_parameters, unit_error};

/// How an open input's value reaches the FMUs.
#[derive(Clone, Debug)]
enum Setter {
    /// A slot of the exchange buffers (a system input): the exchange delivers it.
    Slot(Slot),
    /// An unconnected component input without a slot: set on the FMU directly before each
    /// exchange (which never sets it).
    Direct {
        component: usize,
        value_reference: u32,
    },
}

/// A system in continuous-time mode at its start time (see the module documentation).
pub struct ContinuousSystem {
    master: ModelExchangeMaster,
    jacobian: SystemJacobian,
    setters: Vec<Setter>,
    input_values: Vec<f64>,
    state_names: Vec<String>,
    output_names: Vec<String>,
    /// The chosen outputs: (component, value reference).
    output_references: Vec<(usize, u32)>,
    input_names: Vec<String>,
    t: f64,
    x: Vec<f64>,
    terminated: bool,
}

impl ContinuousSystem {
    /// Instantiated `units` (Model Exchange instances of `system.components`, in order) are
    /// initialized at `settings.start_time`; the Jacobian's columns are the states then
    /// `open_inputs`, its rows the state derivatives then `outputs` (`(component, output port)`).
    /// Partials come from directional derivatives where an FMU provides them (and `directional`
    /// is true), else from `fallback`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        system: &ResolvedSystem,
        units: Vec<Instance>,
        model_descriptions: &[&ModelDescription],
        settings: ModelExchangeSettings,
        open_inputs: &[OpenInput],
        outputs: &[(usize, usize)],
        directional: bool,
        fallback: JacobianMethod,
    ) -> Result<Self, MasterError> {
        let mut settings = settings;
        // The run's own Jacobian is not needed: this one has the chosen rows and columns.
        settings.solver.solver = super::Solver::DormandPrince;
        let master =
            ModelExchangeMaster::new(system, units, model_descriptions, Signals::new(), settings)?;
        let jacobian = SystemJacobian::new(
            system,
            model_descriptions,
            open_inputs,
            outputs,
            directional,
            fallback,
        )?;
        let mut setters = Vec::with_capacity(open_inputs.len());
        let mut input_names = Vec::with_capacity(open_inputs.len());
        for open in open_inputs {
            match *open {
                OpenInput::System(i) => {
                    let input = &system.system_inputs[i];
                    let slot = master.plan.system_input_slots[i]
                        .filter(|_| input.base_type == BaseType::Real)
                        .ok_or_else(|| {
                            MasterError::InvalidSettings(format!(
                                "the open input '{}' is not a Real system input",
                                input.name
                            ))
                        })?;
                    setters.push(Setter::Slot(slot));
                    input_names.push(input.name.clone());
                }
                OpenInput::Component { component, port } => {
                    let c = &system.components[component];
                    let input = &c.inputs[port];
                    let name = format!("{}.{}", c.name, input.name);
                    if input.base_type != BaseType::Real {
                        return Err(MasterError::InvalidSettings(format!(
                            "the open input '{name}' is not Real"
                        )));
                    }
                    let setter = match master.plan.units[component]
                        .all
                        .real_slot(input.value_reference)
                    {
                        Some(slot) => Setter::Slot(slot),
                        None => Setter::Direct {
                            component,
                            value_reference: input.value_reference,
                        },
                    };
                    setters.push(setter);
                    input_names.push(name);
                }
            }
        }
        let mut input_values = Vec::with_capacity(open_inputs.len());
        for (open, setter) in open_inputs.iter().zip(&setters) {
            let start = match (open, setter) {
                (_, Setter::Slot(slot)) => master.buffers.read(*slot),
                (OpenInput::Component { component, port }, Setter::Direct { .. }) => {
                    system.components[*component].inputs[*port]
                        .start
                        .as_ref()
                        .map_or(0.0, |v| match v {
                            Value::Real(r) => *r,
                            _ => 0.0,
                        })
                }
                (OpenInput::System(_), Setter::Direct { .. }) => 0.0,
            };
            input_values.push(start);
        }
        let state_names = system
            .components
            .iter()
            .zip(model_descriptions)
            .flat_map(|(c, md)| {
                md.model_structure.derivatives.iter().map(move |d| {
                    let state = md
                        .model_variables
                        .get((d.index as usize).wrapping_sub(1))
                        .and_then(|v| match v.kind {
                            model_description::VariableKind::Real {
                                derivative: Some(s),
                                ..
                            } => md.model_variables.get((s as usize).wrapping_sub(1)),
                            _ => None,
                        })
                        .map_or_else(|| format!("state{}", d.index), |v| v.name.clone());
                    format!("{}.{state}", c.name)
                })
            })
            .collect();
        let output_references = outputs
            .iter()
            .map(|&(c, q)| (c, system.components[c].outputs[q].value_reference))
            .collect();
        let output_names = outputs
            .iter()
            .map(|&(c, q)| {
                format!(
                    "{}.{}",
                    system.components[c].name, system.components[c].outputs[q].name
                )
            })
            .collect();
        let signal_fed: Vec<Slot> = master.plan.signals.iter().map(|s| s.slot).collect();
        if let Some(k) = setters
            .iter()
            .position(|s| matches!(s, Setter::Slot(slot) if signal_fed.contains(slot)))
        {
            return Err(MasterError::InvalidSettings(format!(
                "the open input '{}' is fed by a signal",
                input_names[k]
            )));
        }
        let mut this = Self {
            x: vec![0.0; master.states],
            master,
            jacobian,
            setters,
            input_values,
            state_names,
            output_names,
            output_references,
            input_names,
            t: 0.0,
            terminated: false,
        };
        this.initialize()?;
        Ok(this)
    }

    fn components(&mut self) -> Components<'_> {
        Components {
            units: &mut self.master.units,
            plan: &self.master.plan,
            buffers: &mut self.master.buffers,
            exchange: GaussSeidel::new(&self.master.plan),
            layout: &self.master.layout,
        }
    }

    /// Writes the open inputs' values where they are read from.
    fn apply_inputs(&mut self) -> Result<(), MasterError> {
        for (setter, &value) in self.setters.iter().zip(&self.input_values) {
            match *setter {
                Setter::Slot(slot) => self.master.buffers.write(slot, value),
                Setter::Direct {
                    component,
                    value_reference,
                } => self.master.units[component]
                    .set_real(&[value_reference], &[value])
                    .map_err(|e| {
                        unit_error(&self.master.plan, component, "fmi2SetReal", self.t, e)
                    })?,
            }
        }
        Ok(())
    }

    fn initialize(&mut self) -> Result<(), MasterError> {
        let start = self.master.settings.start_time;
        let stop = self.master.grid.time(self.master.grid.steps());
        self.t = start;
        for c in 0..self.master.units.len() {
            let plan = &self.master.plan;
            let unit = &mut self.master.units[c];
            let fail = |call| move |e| unit_error(plan, c, call, start, e);
            unit.setup_experiment(self.master.settings.tolerance, start, Some(stop))
                .map_err(fail("fmi2SetupExperiment"))?;
            set_parameters(unit, &self.master.parameters[c])
                .map_err(|(call, e)| MasterError::unit(&plan.units[c].name, call, start, e))?;
            unit.enter_initialization_mode()
                .map_err(fail("fmi2EnterInitializationMode"))?;
        }
        self.apply_inputs()?;
        let mut next = vec![None; self.master.units.len()];
        let mut x = std::mem::take(&mut self.x);
        let result = (|| {
            let mut components = self.components();
            components.exchange_at(start)?;
            components.for_each(start, "fmi2ExitInitializationMode", |u| {
                u.exit_initialization_mode()
            })?;
            let outcome = components.event_iteration(start, &mut next)?;
            if outcome.terminate {
                return Err(MasterError::InvalidSettings(format!(
                    "a component asked to terminate at its initialization (t = {start})"
                )));
            }
            components.for_each(start, "fmi2EnterContinuousTimeMode", |u| {
                u.enter_continuous_time_mode()
            })?;
            components.states(start, &mut x)
        })();
        self.x = x;
        result?;
        let mut nominals = vec![1.0; self.master.states];
        self.components().nominals(start, &mut nominals)?;
        self.jacobian.set_state_nominals(&nominals);
        Ok(())
    }

    /// The time the system is held at (its start time).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The states after initialization, `component.state` named in [`Self::state_names`].
    pub fn initial_states(&self) -> &[f64] {
        &self.x
    }

    pub fn state_names(&self) -> &[String] {
        &self.state_names
    }

    /// The open inputs' names (`component.input` or the system connector).
    pub fn input_names(&self) -> &[String] {
        &self.input_names
    }

    /// The chosen outputs' names (`component.output`).
    pub fn output_names(&self) -> &[String] {
        &self.output_names
    }

    /// The open inputs' current values (their start values until set).
    pub fn inputs(&self) -> &[f64] {
        &self.input_values
    }

    /// Sets the open inputs (in [`Self::input_names`] order) for the next evaluations.
    pub fn set_inputs(&mut self, values: &[f64]) -> Result<(), MasterError> {
        if values.len() != self.input_values.len() {
            return Err(MasterError::InvalidSettings(format!(
                "{} open-input values for {} open inputs",
                values.len(),
                self.input_values.len()
            )));
        }
        self.input_values.copy_from_slice(values);
        Ok(())
    }

    /// `dx = f(t, x, u)` at the held time, the states `x` and the current open inputs.
    pub fn derivatives(&mut self, x: &[f64], dx: &mut [f64]) -> Result<(), MasterError> {
        self.check_states(x, dx.len())?;
        self.apply_inputs()?;
        let t = self.t;
        super::RightHandSide::derivatives(&mut self.components(), t, x, dx)
    }

    /// The chosen outputs at `x` and the current open inputs.
    pub fn outputs(&mut self, x: &[f64], y: &mut [f64]) -> Result<(), MasterError> {
        self.check_states(x, self.x.len())?;
        if y.len() != self.output_names.len() {
            return Err(MasterError::InvalidSettings(format!(
                "{} values for {} outputs",
                y.len(),
                self.output_names.len()
            )));
        }
        self.apply_inputs()?;
        let t = self.t;
        self.components().set_point(t, x)?;
        for (value, &(c, vr)) in y.iter_mut().zip(&self.output_references) {
            let mut read = [0.0];
            self.master.units[c]
                .get_real(&[vr], &mut read)
                .map_err(|e| unit_error(&self.master.plan, c, "fmi2GetReal", t, e))?;
            *value = read[0];
        }
        Ok(())
    }

    /// The Jacobian at `x` and the current open inputs, row-major: rows the state derivatives
    /// then the chosen outputs, columns the states then the open inputs (`[A B; C D]`).
    pub fn jacobian(&mut self, x: &[f64], jacobian: &mut [f64]) -> Result<(), MasterError> {
        self.check_states(x, self.x.len())?;
        self.apply_inputs()?;
        let t = self.t;
        let mut components = Components {
            units: &mut self.master.units,
            plan: &self.master.plan,
            buffers: &mut self.master.buffers,
            exchange: GaussSeidel::new(&self.master.plan),
            layout: &self.master.layout,
        };
        components.jacobian(&mut self.jacobian, t, x, jacobian)
    }

    /// How each component's partials are obtained.
    pub fn methods(&self) -> Vec<JacobianMethod> {
        self.jacobian.methods()
    }

    fn check_states(&self, x: &[f64], n: usize) -> Result<(), MasterError> {
        if x.len() != self.x.len() || n != self.x.len() {
            return Err(MasterError::InvalidSettings(format!(
                "{} states (and {n} derivatives) for a system of {}",
                x.len(),
                self.x.len()
            )));
        }
        Ok(())
    }

    /// Terminates every component (also done on drop, without the errors).
    pub fn terminate(mut self) -> Result<(), MasterError> {
        self.terminated = true;
        let t = self.t;
        self.components()
            .for_each(t, "fmi2Terminate", |u| u.terminate())
    }
}

impl Drop for ContinuousSystem {
    fn drop(&mut self) {
        if !self.terminated {
            let t = self.t;
            let _ = self
                .components()
                .for_each(t, "fmi2Terminate", |u| u.terminate());
        }
    }
}
