//! Any ME FMU or system of them as a [`Plant`]: the master's [`ContinuousSystem`] (the system in
//! continuous-time mode, its right-hand side and its `[A B; C D]` from each FMU's directional
//! derivatives, or central differences with steps from the nominals where an FMU has none), and
//! the linearization an engineer asks for: at a trim or at the start point, from chosen open
//! inputs to chosen outputs, with the loops of a feedback system broken at its control inputs.

use std::path::{Path, PathBuf};

use cosim_master::me::jacobian::find_output;
use cosim_master::session;
use cosim_master::{ContinuousSystem, ModelExchangeSettings, OpenInput, OpenSystem};
use fmi_import::{AnyFmu, FmuOptions, JacobianMethod};
use model_description::{BaseType, Causality, VariableKind};
use nalgebra::DMatrix;
use ssp_system::ResolvedSystem;

use crate::LinearError;
use crate::frequency::default_range;
use crate::interconnection::BrokenLoop;
use crate::operating::{self, Linearization, OperatingPoint, Plant, TrimRequest, Variable};
use crate::state_space::StateSpace;
use crate::trim::NewtonOptions;

fn master(e: impl std::fmt::Display) -> LinearError {
    LinearError(e.to_string())
}

/// A [`ContinuousSystem`] with names, as a [`Plant`].
pub struct SystemPlant {
    system: ContinuousSystem,
    states: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    scratch: Vec<f64>,
}

impl SystemPlant {
    pub fn new(system: ContinuousSystem) -> Self {
        let states = system.state_names().to_vec();
        let inputs = system.input_names().to_vec();
        let outputs = system.output_names().to_vec();
        Self {
            system,
            states,
            inputs,
            outputs,
            scratch: Vec::new(),
        }
    }

    /// The states after initialization (the start point).
    pub fn initial_states(&self) -> &[f64] {
        self.system.initial_states()
    }

    /// The open inputs' start values.
    pub fn start_inputs(&self) -> &[f64] {
        self.system.inputs()
    }

    /// How the partials of each component are obtained: `directional derivatives` or
    /// `central differences`.
    pub fn method(&self) -> String {
        let methods = self.system.methods();
        let name = |m: &JacobianMethod| match m {
            JacobianMethod::DirectionalDerivatives => "directional derivatives",
            JacobianMethod::ForwardDifference => "forward differences",
            JacobianMethod::CentralDifference => "central differences",
        };
        let mut names: Vec<&str> = methods.iter().map(name).collect();
        names.dedup();
        names.join(", ")
    }
}

impl Plant for SystemPlant {
    fn states(&self) -> &[String] {
        &self.states
    }
    fn inputs(&self) -> &[String] {
        &self.inputs
    }
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn evaluate(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        y: &mut [f64],
    ) -> Result<(), LinearError> {
        self.system.set_inputs(u).map_err(master)?;
        self.system.derivatives(x, dx).map_err(master)?;
        self.system.outputs(x, y).map_err(master)
    }

    fn jacobians(&mut self, x: &[f64], u: &[f64]) -> Result<[DMatrix<f64>; 4], LinearError> {
        let (n, m, p) = (self.states.len(), self.inputs.len(), self.outputs.len());
        self.system.set_inputs(u).map_err(master)?;
        self.scratch.resize((n + p) * (n + m), 0.0);
        self.system.jacobian(x, &mut self.scratch).map_err(master)?;
        let j = DMatrix::from_row_slice(n + p, n + m, &self.scratch);
        Ok([
            j.view((0, 0), (n, n)).into_owned(),
            j.view((0, n), (n, m)).into_owned(),
            j.view((n, 0), (p, n)).into_owned(),
            j.view((n, n), (p, m)).into_owned(),
        ])
    }
}

/// What to linearize and where.
#[derive(Clone, Debug, Default)]
pub struct LinearizeRequest {
    /// The linear model's inputs (open inputs by name); empty: every Real open input.
    pub inputs: Vec<String>,
    /// The linear model's outputs (`component.output`, or the bare name with one component);
    /// empty: every Real output.
    pub outputs: Vec<String>,
    /// `NAME=VALUE` held at the trim: states or outputs (equations), or inputs (fixed). Empty:
    /// no trim, the linearization is at the start point.
    pub trim: Vec<(String, f64)>,
    /// Start values of the trim's unknowns (states or inputs) other than the start point's.
    pub guess: Vec<(String, f64)>,
    /// The control inputs at which to break the loop (`component.input` fed by a connection);
    /// each gives a loop transfer function and its margins.
    pub loops: Vec<String>,
    pub newton: NewtonOptions,
}

/// What a linearization gives.
pub struct LinearizeResult {
    pub model: StateSpace,
    pub point: OperatingPoint,
    pub json: Linearization,
    pub loops: Vec<BrokenLoop>,
    /// The eigenvalues of the whole system with every connection closed (the model's own).
    pub frequency_range: (f64, f64),
}

impl LinearizeResult {
    /// The JSON of `orchestrator linearize --output-file`: the linearization's keys, and with
    /// loops broken, `loops` and `closed_loop_poles` (the model's eigenvalues: every connection
    /// closed). The command line and the Python package write it through here.
    pub fn to_json(&self) -> Result<serde_json::Value, LinearError> {
        let json = |e: serde_json::Error| LinearError(e.to_string());
        let mut value = serde_json::to_value(&self.json).map_err(json)?;
        if !self.loops.is_empty() {
            value["loops"] = serde_json::to_value(&self.loops).map_err(json)?;
            value["closed_loop_poles"] =
                serde_json::to_value(&self.json.eigenvalues).map_err(json)?;
        }
        Ok(value)
    }
}

/// Opens what `orchestrator linearize` takes: an ME FMU (a `.fmu` archive or an unpacked
/// folder) as a system of one component, or a system file (`.ssd`, `.ssp`) whose FMUs are
/// found by `fmus` (`COMPONENT=PATH`) and in `fmu_dirs`.
pub fn open_model(
    path: &Path,
    fmus: &[String],
    fmu_dirs: &[PathBuf],
    options: FmuOptions,
) -> Result<OpenSystem, LinearError> {
    let is_fmu = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fmu"))
        || path.is_dir();
    if is_fmu {
        let fmu = AnyFmu::open_with(path, options).map_err(master)?;
        OpenSystem::single_fmu(fmu).map_err(master)
    } else {
        let locator = session::locator(fmus, fmu_dirs.to_vec()).map_err(master)?;
        OpenSystem::open_with(path, &locator, options).map_err(master)
    }
}

/// A decentralized Ziegler-Nichols design from a plant: the pairs' channels of its
/// linearization at a trim.
#[derive(Clone, Debug, Default)]
pub struct ZieglerNicholsRequest {
    /// `(input, output)` per channel.
    pub pairs: Vec<(String, String)>,
    /// Held at the trim (see [`LinearizeRequest::trim`]).
    pub trim: Vec<(String, f64)>,
    /// The trim's start (see [`LinearizeRequest::guess`]).
    pub guess: Vec<(String, f64)>,
    /// `(output, states)`: the states of each pair's subsystem, one per pair or none (then
    /// the nearest-output rule of [`crate::partition`]).
    pub subsystems: Vec<(String, Vec<String>)>,
}

/// The design: the linearization it comes from and one tuning per channel.
pub struct ZieglerNicholsDesign {
    pub linearization: LinearizeResult,
    pub channels: Vec<crate::ziegler_nichols::ChannelTuning>,
}

impl ZieglerNicholsDesign {
    /// The JSON of `orchestrator tune --method ziegler-nichols --output-file`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "method": "ziegler-nichols",
            "rule": "Kp = 0.6 Ku, Ti = Tu / 2, Td = Tu / 8",
            "operating_point": self.linearization.json.operating_point,
            "jacobian": self.linearization.json.jacobian,
            "channels": self.channels,
        })
    }
}

/// Trims and linearizes `open` from the pairs' inputs to their outputs, splits the model into
/// the pairs' subsystems and applies the classic rule to each channel.
pub fn ziegler_nichols(
    open: &OpenSystem,
    request: &ZieglerNicholsRequest,
) -> Result<ZieglerNicholsDesign, LinearError> {
    if request.pairs.is_empty() {
        return Err(LinearError(
            "Ziegler-Nichols needs at least one input-output pair".into(),
        ));
    }
    let linearize_request = LinearizeRequest {
        inputs: request.pairs.iter().map(|(i, _)| i.clone()).collect(),
        outputs: request.pairs.iter().map(|(_, o)| o.clone()).collect(),
        trim: request.trim.clone(),
        guess: request.guess.clone(),
        ..LinearizeRequest::default()
    };
    let linearization = linearize(open, &linearize_request)?;
    let model = &linearization.model;
    let indexed: Vec<(usize, usize)> = (0..request.pairs.len()).map(|k| (k, k)).collect();
    let partition = if request.subsystems.is_empty() {
        None
    } else {
        let mut parts = Vec::new();
        for (k, output) in model.outputs.iter().enumerate() {
            let (_, states) = request
                .subsystems
                .iter()
                .find(|(o, _)| output == o || output.ends_with(&format!(".{o}")))
                .ok_or_else(|| {
                    LinearError(format!(
                        "--subsystem: none for the output {} (give one per pair)",
                        request.pairs[k].1
                    ))
                })?;
            let indices = states
                .iter()
                .map(|name| {
                    model
                        .states
                        .iter()
                        .position(|s| s == name || s.ends_with(&format!(".{name}")))
                        .ok_or_else(|| LinearError(format!("--subsystem: no state {name}")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            parts.push(indices);
        }
        Some(parts)
    };
    let channels = crate::ziegler_nichols::decentralized(model, &indexed, partition)?;
    Ok(ZieglerNicholsDesign {
        linearization,
        channels,
    })
}

/// Every Real open input of `system`.
fn all_open_inputs(system: &ResolvedSystem) -> Vec<String> {
    let mut names: Vec<String> = system
        .system_inputs
        .iter()
        .filter(|i| i.base_type == BaseType::Real)
        .map(|i| i.name.clone())
        .collect();
    for (c, component) in system.components.iter().enumerate() {
        for (p, input) in component.inputs.iter().enumerate() {
            if input.base_type == BaseType::Real && system.connection_into(c, p).is_none() {
                names.push(format!("{}.{}", component.name, input.name));
            }
        }
    }
    names
}

/// Every Real output of every component, `component.output`.
fn all_outputs(open: &OpenSystem) -> Vec<String> {
    let mut names = Vec::new();
    for (component, fmu) in open.system.components.iter().zip(&open.fmus) {
        for v in &fmu.model_description().model_variables {
            if v.causality == Causality::Output && matches!(v.kind, VariableKind::Real { .. }) {
                names.push(format!("{}.{}", component.name, v.name));
            }
        }
    }
    names
}

/// `name` as written, or `component.name` when the system has one component.
fn qualified(open: &OpenSystem, name: &str) -> String {
    match open.system.components.as_slice() {
        [only] if !name.starts_with(&format!("{}.", only.name)) => format!("{}.{name}", only.name),
        _ => name.to_string(),
    }
}

/// Finds `name` among the plant's variables (also as `component.name` for one component).
fn plant_variable(
    open: &OpenSystem,
    plant: &dyn Plant,
    name: &str,
) -> Result<Variable, LinearError> {
    operating::variable(plant, name).or_else(|e| {
        let q = qualified(open, name);
        if q == name {
            Err(e)
        } else {
            operating::variable(plant, &q).map_err(|_| e)
        }
    })
}

/// The continuous system of `system` (the components of `open`, with its FMUs) with `inputs`
/// open and `outputs` chosen.
fn continuous(
    open: &OpenSystem,
    system: &ResolvedSystem,
    inputs: &[String],
    outputs: &[String],
) -> Result<SystemPlant, LinearError> {
    let open_inputs = inputs
        .iter()
        .map(|name| {
            OpenInput::find(system, name).ok_or_else(|| {
                LinearError(format!(
                    "no open input \"{name}\" (the open inputs are {})",
                    all_open_inputs(system).join(", ")
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let output_ports = outputs
        .iter()
        .map(|name| {
            find_output(system, name).ok_or_else(|| LinearError(format!("no output \"{name}\"")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let start = system.experiment.start_time.unwrap_or(0.0);
    let settings = ModelExchangeSettings::new(start, start + 1.0, 1.0);
    let units = open.instantiate_model_exchange(false).map_err(master)?;
    let models: Vec<_> = open.fmus.iter().map(|f| f.model_description()).collect();
    let continuous = ContinuousSystem::new(
        system,
        units,
        &models,
        settings,
        &open_inputs,
        &output_ports,
        true,
        JacobianMethod::CentralDifference,
    )
    .map_err(master)?;
    Ok(SystemPlant::new(continuous))
}

/// The unique names of `first` then `second`.
fn union(first: &[String], second: &[String]) -> Vec<String> {
    let mut out = first.to_vec();
    for name in second {
        if !out.contains(name) {
            out.push(name.clone());
        }
    }
    out
}

/// Linearizes `open` as `request` asks.
pub fn linearize(
    open: &OpenSystem,
    request: &LinearizeRequest,
) -> Result<LinearizeResult, LinearError> {
    // Every caller (the command line, the Python package, Ziegler-Nichols) gets this check.
    for (option, values) in [("--trim", &request.trim), ("--guess", &request.guess)] {
        if let Some((name, value)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Err(LinearError(format!(
                "{option} {name}={value}: the value must be finite"
            )));
        }
    }
    let all_inputs = all_open_inputs(&open.system);
    let inputs: Vec<String> = if request.inputs.is_empty() {
        all_inputs.clone()
    } else {
        request
            .inputs
            .iter()
            .map(|n| qualified_input(open, n))
            .collect()
    };
    let outputs: Vec<String> = if request.outputs.is_empty() {
        all_outputs(open)
    } else {
        request.outputs.iter().map(|n| qualified(open, n)).collect()
    };
    // The plant sees every open input (held ones too) and every output the trim holds.
    let trim_outputs: Vec<String> = request
        .trim
        .iter()
        .map(|(n, _)| qualified(open, n))
        .filter(|n| find_output(&open.system, n).is_some())
        .collect();
    let cuts = request
        .loops
        .iter()
        .map(|name| cut(&open.system, name))
        .collect::<Result<Vec<_>, _>>()?;
    let sources: Vec<String> = cuts.iter().map(|c| c.source.clone()).collect();
    let plant_outputs = union(&union(&outputs, &trim_outputs), &sources);
    let mut plant = continuous(open, &open.system, &all_inputs, &plant_outputs)?;
    let x0 = plant.initial_states().to_vec();
    let u0 = plant.start_inputs().to_vec();
    let input_index = |plant: &SystemPlant, name: &str| {
        plant
            .inputs()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| {
                LinearError(format!(
                    "no open input \"{name}\" (the open inputs are {})",
                    plant.inputs().join(", ")
                ))
            })
    };
    let selected_inputs = inputs
        .iter()
        .map(|n| input_index(&plant, n))
        .collect::<Result<Vec<_>, _>>()?;
    let (point, kind) = if request.trim.is_empty() {
        (operating::point(&mut plant, x0, u0)?, "start".to_string())
    } else {
        let mut held = Vec::new();
        for (name, value) in &request.trim {
            held.push((plant_variable(open, &plant, name)?, *value));
        }
        let (mut x, mut u) = (x0, u0);
        for (name, value) in &request.guess {
            match plant_variable(open, &plant, name)? {
                Variable::State(i) => x[i] = *value,
                Variable::Input(i) => u[i] = *value,
                Variable::Output(_) => {
                    return Err(LinearError(format!(
                        "--guess {name}: an output is not an unknown of the trim (guess a state \
                         or an input)"
                    )));
                }
            }
        }
        let trim = TrimRequest {
            held,
            free_inputs: selected_inputs.clone(),
            x0: x,
            u0: u,
            options: request.newton,
        };
        (operating::trim(&mut plant, &trim)?, "trim".to_string())
    };
    let output_index = |name: &str| {
        plant
            .outputs()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| LinearError(format!("no output \"{name}\"")))
    };
    let selected_outputs = outputs
        .iter()
        .map(|n| output_index(n))
        .collect::<Result<Vec<_>, _>>()?;
    let model = operating::linearize(&mut plant, &point, &selected_inputs, &selected_outputs)?;
    let json = Linearization::new(&model, &plant, &point, &kind, &plant.method())?;
    let range = default_range(&model.eigenvalues()?);
    let mut loops = Vec::new();
    for c in &cuts {
        loops.push(break_loop(open, &plant, &point, c, range)?);
    }
    Ok(LinearizeResult {
        model,
        point,
        json,
        loops,
        frequency_range: range,
    })
}

/// An input name as the open inputs are named (`component.input`, or a system connector).
fn qualified_input(open: &OpenSystem, name: &str) -> String {
    if open.system.system_inputs.iter().any(|i| i.name == name) {
        name.to_string()
    } else {
        qualified(open, name)
    }
}

/// A connection to cut: into `input` from `source`, and the system without it.
struct Cut {
    input: String,
    source: String,
    system: ResolvedSystem,
}

/// The cut at `input` (`component.input` fed by a connection from a component's output).
fn cut(system: &ResolvedSystem, input: &str) -> Result<Cut, LinearError> {
    let (component, port) = system
        .components
        .iter()
        .enumerate()
        .find_map(|(c, comp)| {
            let variable = input.strip_prefix(&format!("{}.", comp.name))?;
            comp.input_index(variable).map(|p| (c, p))
        })
        .ok_or_else(|| LinearError(format!("--loop {input}: no component input of that name")))?;
    let index = system
        .connections
        .iter()
        .position(|c| c.component == component && c.input == port)
        .ok_or_else(|| LinearError(format!("--loop {input}: no connection feeds it")))?;
    let source = match &system.connections[index].source {
        ssp_system::Source::Output { component, port } => {
            let c = &system.components[*component];
            format!("{}.{}", c.name, c.outputs[*port].name)
        }
        _ => {
            return Err(LinearError(format!(
                "--loop {input}: it is fed by a system input, not by a component's output"
            )));
        }
    };
    let mut cut_system = system.clone();
    cut_system.connections.remove(index);
    Ok(Cut {
        input: input.to_string(),
        source,
        system: cut_system,
    })
}

/// The loop broken at `cut`: the system without that connection, the cut input open at the
/// value its source has at `point`, linearized there from the cut input to the source output
/// with every other connection closed; `L = -T` (the convention of [`crate::frequency`]).
fn break_loop(
    open: &OpenSystem,
    plant: &SystemPlant,
    point: &OperatingPoint,
    cut: &Cut,
    range: (f64, f64),
) -> Result<BrokenLoop, LinearError> {
    let inputs = all_open_inputs(&cut.system);
    let at = inputs
        .iter()
        .position(|n| *n == cut.input)
        .ok_or_else(|| LinearError(format!("--loop {}: the cut input is not open", cut.input)))?;
    let source = plant
        .outputs()
        .iter()
        .position(|n| *n == cut.source)
        .ok_or_else(|| LinearError(format!("no output {}", cut.source)))?;
    let u = inputs
        .iter()
        .map(|name| {
            if *name == cut.input {
                return Ok(point.y[source]);
            }
            plant
                .inputs()
                .iter()
                .position(|n| n == name)
                .map(|k| point.u[k])
                .ok_or_else(|| LinearError(format!("the open input {name} is not the system's")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut loop_plant = continuous(
        open,
        &cut.system,
        &inputs,
        std::slice::from_ref(&cut.source),
    )?;
    let loop_point = operating::point(&mut loop_plant, point.x.clone(), u)?;
    let mut transfer = operating::linearize(&mut loop_plant, &loop_point, &[at], &[0])?;
    transfer.c *= -1.0;
    transfer.d *= -1.0;
    let grid = crate::frequency::log_grid(range.0, range.1);
    let margins =
        crate::frequency::margins(&mut |w| Ok(transfer.frequency_response(w)?[(0, 0)]), &grid)?;
    Ok(BrokenLoop {
        input: cut.input.clone(),
        output: cut.source.clone(),
        transfer,
        margins,
    })
}
