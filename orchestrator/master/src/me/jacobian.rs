//! The Jacobian of a whole Model Exchange system: the partial derivatives of the master's
//! right-hand side (every component's state derivatives, with the connections resolved as the
//! master resolves them) with respect to the system's states and, optionally, open inputs, and
//! of chosen outputs with respect to the same.
//!
//! Each component's own Jacobian comes from `fmi_import::jacobian` (directional derivatives where
//! the FMU provides them, else finite differences): rows its state derivatives and the outputs
//! that feed a connection (or were chosen), columns its states and its inputs that are fed by a
//! connection (or are chosen open inputs). The chain rule then runs in the Gauss-Seidel order:
//! an output's total derivative is its partials times the total derivatives of what it depends
//! on (its own states: unit rows; a connected input: the total derivative of the output that
//! feeds it, already computed because a feedthrough input's source comes earlier in the order);
//! the state derivatives' rows are assembled last, when every output is known. An input fed by
//! a signal or a constant is not a variable of the system and has no column unless chosen.
//!
//! Everything is allocated in [`SystemJacobian::new`]; an evaluation allocates nothing.

use fmi_import::AnyInstance as Instance;
use fmi_import::jacobian::{JacobianAssembler, JacobianLayout, JacobianMethod};
use model_description::{BaseType, ModelDescription};
use ssp_system::{ResolvedSystem, Source};

use super::super::error::MasterError;
use super::super::unit::UnitError;

/// An open input of the system, a column of the Jacobian after the states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenInput {
    /// A system input connector (index into `ResolvedSystem::system_inputs`): every component
    /// input connected to it.
    System(usize),
    /// A component input that no connection feeds: `(component, input port)`.
    Component { component: usize, port: usize },
}

impl OpenInput {
    /// The open input named `name`: a system input connector, or `component.input` of an input
    /// that no connection feeds (with one component, the bare input name too).
    pub fn find(system: &ResolvedSystem, name: &str) -> Option<Self> {
        if let Some(i) = system.system_inputs.iter().position(|s| s.name == name) {
            return Some(Self::System(i));
        }
        component_port(system, name, |c, variable| c.input_index(variable)).and_then(
            |(component, port)| {
                system
                    .connection_into(component, port)
                    .is_none()
                    .then_some(Self::Component { component, port })
            },
        )
    }
}

/// `(component, output port)` of the output named `component.output` (with one component, the
/// bare output name too).
pub fn find_output(system: &ResolvedSystem, name: &str) -> Option<(usize, usize)> {
    component_port(system, name, |c, variable| c.output_index(variable))
}

fn component_port(
    system: &ResolvedSystem,
    name: &str,
    port: impl Fn(&ssp_system::ResolvedComponent, &str) -> Option<usize>,
) -> Option<(usize, usize)> {
    for (c, component) in system.components.iter().enumerate() {
        if let Some(variable) = name
            .strip_prefix(component.name.as_str())
            .and_then(|rest| rest.strip_prefix('.'))
            && let Some(p) = port(component, variable)
        {
            return Some((c, p));
        }
    }
    if system.components.len() == 1 {
        return port(&system.components[0], name).map(|p| (0, p));
    }
    None
}

/// Where a component input's total derivative comes from.
#[derive(Clone, Copy, Debug)]
enum InputSource {
    /// The total derivative row `row` of an output (in `SystemJacobian::totals`).
    Output(usize),
    /// The unit row of system column `column`.
    Column(usize),
}

#[derive(Debug)]
struct ComponentJacobian {
    assembler: JacobianAssembler,
    /// The component's Jacobian, row-major: derivatives then outputs x states then inputs.
    local: Vec<f64>,
    states: usize,
    /// The component's first state in the system state vector.
    state_offset: usize,
    /// Per local input column (after the states).
    inputs: Vec<InputSource>,
    /// Per local output row (after the derivatives): its row in `SystemJacobian::totals`.
    output_rows: Vec<usize>,
}

/// The Jacobian of a Model Exchange system (see the module documentation).
#[derive(Debug)]
pub struct SystemJacobian {
    components: Vec<ComponentJacobian>,
    order: Vec<usize>,
    states: usize,
    columns: usize,
    /// Total derivatives of the outputs, one row of `columns` each.
    totals: Vec<f64>,
    /// Rows of `totals` that are the chosen outputs, in order.
    chosen_outputs: Vec<usize>,
    scratch: Vec<f64>,
    /// The components' names, for errors.
    names: Vec<String>,
}

impl SystemJacobian {
    /// Plans the Jacobian of `system` (one model description per component, `state_counts` its
    /// number of states): rows the system's state derivatives then `outputs` (`(component,
    /// output port)`), columns the states then `open_inputs`. Each component's partials come
    /// from its directional derivatives when its model description declares
    /// `providesDirectionalDerivative` for Model Exchange and `directional` is true, else from
    /// `fallback` (a finite-difference method).
    pub fn new(
        system: &ResolvedSystem,
        model_descriptions: &[&ModelDescription],
        open_inputs: &[OpenInput],
        outputs: &[(usize, usize)],
        directional: bool,
        fallback: JacobianMethod,
    ) -> Result<Self, MasterError> {
        let count = system.components.len();
        if model_descriptions.len() != count {
            return Err(MasterError::UnitCount {
                components: count,
                units: model_descriptions.len(),
            });
        }
        let states_of: Vec<usize> = model_descriptions
            .iter()
            .map(|md| md.model_structure.derivatives.len())
            .collect();
        let states: usize = states_of.iter().sum();
        let columns = states + open_inputs.len();
        // Which outputs need a total derivative: those feeding a Real connection, and the chosen.
        let mut needed: Vec<Vec<usize>> = vec![Vec::new(); count];
        let mut need = |c: usize, q: usize| {
            if !needed[c].contains(&q) {
                needed[c].push(q);
            }
        };
        for connection in &system.connections {
            if let Source::Output { component, port } = connection.source
                && connection.base_type == BaseType::Real
            {
                need(component, port);
            }
        }
        for &(c, q) in outputs {
            if c >= count
                || q >= system.components[c].outputs.len()
                || system.components[c].outputs[q].base_type != BaseType::Real
            {
                return Err(MasterError::InvalidSettings(format!(
                    "the Jacobian's output ({c}, {q}) is not a Real output of the system"
                )));
            }
            need(c, q);
        }
        // Rows of `totals`: numbered component by component.
        let mut total_row = vec![Vec::new(); count];
        let mut rows = 0;
        for (c, list) in needed.iter_mut().enumerate() {
            list.retain(|&q| system.components[c].outputs[q].base_type == BaseType::Real);
            list.sort_unstable();
            total_row[c] = (rows..rows + list.len()).collect::<Vec<usize>>();
            rows += list.len();
        }
        let row_of = |c: usize, q: usize| -> Option<usize> {
            needed[c]
                .iter()
                .position(|&p| p == q)
                .map(|k| total_row[c][k])
        };
        let mut components = Vec::with_capacity(count);
        let mut offset = 0;
        for (c, component) in system.components.iter().enumerate() {
            let mut input_vrs = Vec::new();
            let mut sources = Vec::new();
            for (p, port) in component.inputs.iter().enumerate() {
                if port.base_type != BaseType::Real {
                    continue;
                }
                let chosen = |open: &OpenInput| {
                    *open
                        == OpenInput::Component {
                            component: c,
                            port: p,
                        }
                };
                let source = match system.connection_into(c, p).map(|k| k.source) {
                    Some(Source::Output {
                        component: s,
                        port: q,
                    }) => row_of(s, q).map(InputSource::Output),
                    Some(Source::SystemInput(i)) => open_inputs
                        .iter()
                        .position(|open| *open == OpenInput::System(i))
                        .map(|k| InputSource::Column(states + k)),
                    None => open_inputs
                        .iter()
                        .position(chosen)
                        .map(|k| InputSource::Column(states + k)),
                };
                if let Some(source) = source {
                    input_vrs.push(port.value_reference);
                    sources.push(source);
                }
            }
            let output_vrs: Vec<u32> = needed[c]
                .iter()
                .map(|&q| component.outputs[q].value_reference)
                .collect();
            let layout =
                JacobianLayout::model_exchange(model_descriptions[c], &output_vrs, &input_vrs)
                    .map_err(|e| {
                        MasterError::InvalidSettings(format!(
                            "the Jacobian of component '{}': {e}",
                            component.name
                        ))
                    })?;
            let method = if directional {
                JacobianMethod::preferred(&layout, fallback)
            } else {
                fallback
            };
            let size = layout.unknowns.len() * layout.knowns.len();
            components.push(ComponentJacobian {
                assembler: JacobianAssembler::new(layout, method),
                local: vec![0.0; size],
                states: states_of[c],
                state_offset: offset,
                inputs: sources,
                output_rows: total_row[c].clone(),
            });
            offset += states_of[c];
        }
        for open in open_inputs {
            let valid = match *open {
                OpenInput::System(i) => i < system.system_inputs.len(),
                OpenInput::Component { component, port } => {
                    component < count
                        && port < system.components[component].inputs.len()
                        && system.connection_into(component, port).is_none()
                }
            };
            if !valid {
                return Err(MasterError::InvalidSettings(format!(
                    "the Jacobian's input {open:?} is not an open input of the system"
                )));
            }
        }
        let chosen_outputs = outputs.iter().filter_map(|&(c, q)| row_of(c, q)).collect();
        Ok(Self {
            components,
            order: system.order.clone(),
            states,
            columns,
            totals: vec![0.0; rows * columns],
            chosen_outputs,
            scratch: vec![0.0; columns],
            names: system.components.iter().map(|c| c.name.clone()).collect(),
        })
    }

    /// The number of rows: the system's states, then the chosen outputs.
    pub fn rows(&self) -> usize {
        self.states + self.chosen_outputs.len()
    }

    /// The number of columns: the system's states, then the open inputs.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// How each component's partials are obtained, in component order.
    pub fn methods(&self) -> Vec<JacobianMethod> {
        self.components
            .iter()
            .map(|c| c.assembler.method())
            .collect()
    }

    /// FMU evaluations made for the Jacobian so far (directional-derivative calls, or
    /// evaluations at perturbed points), over every component.
    pub fn evaluations(&self) -> u64 {
        self.components
            .iter()
            .map(|c| c.assembler.evaluations())
            .sum()
    }

    /// Updates the finite-difference step scales of the states (the system's nominals).
    pub fn set_state_nominals(&mut self, nominals: &[f64]) {
        for component in &mut self.components {
            if let Some(slice) =
                nominals.get(component.state_offset..component.state_offset + component.states)
            {
                component.assembler.set_state_nominals(slice);
            }
        }
    }

    /// `row += weight * (total derivative of local column j)`.
    fn accumulate(
        component: &ComponentJacobian,
        totals: &[f64],
        columns: usize,
        j: usize,
        weight: f64,
        row: &mut [f64],
    ) {
        if weight == 0.0 {
            return;
        }
        if j < component.states {
            row[component.state_offset + j] += weight;
            return;
        }
        match component.inputs[j - component.states] {
            InputSource::Column(column) => row[column] += weight,
            InputSource::Output(r) => {
                for (out, &t) in row.iter_mut().zip(&totals[r * columns..(r + 1) * columns]) {
                    *out += weight * t;
                }
            }
        }
    }

    /// Fills `jacobian` (row-major, [`Self::rows`] x [`Self::columns`]) at the current point of
    /// `units`: every instance in continuous-time mode with its time, states and inputs set (the
    /// master's exchange done).
    pub fn evaluate(
        &mut self,
        units: &mut [Instance],
        t: f64,
        jacobian: &mut [f64],
    ) -> Result<(), MasterError> {
        let columns = self.columns;
        if jacobian.len() != self.rows() * columns || units.len() != self.components.len() {
            return Err(MasterError::InvalidSettings(format!(
                "a system Jacobian of {} x {} for {} components got {} numbers and {} units",
                self.rows(),
                columns,
                self.components.len(),
                jacobian.len(),
                units.len()
            )));
        }
        for &c in &self.order {
            let component = &mut self.components[c];
            component
                .assembler
                .evaluate(&mut units[c], &mut component.local)
                .map_err(|e| {
                    MasterError::unit(
                        &self.names[c],
                        "fmi2GetDirectionalDerivative",
                        t,
                        UnitError::from_error(e),
                    )
                })?;
            let local_columns = component.assembler.layout().knowns.len();
            for (k, &r) in component.output_rows.iter().enumerate() {
                let i = component.states + k;
                self.scratch.fill(0.0);
                for j in 0..local_columns {
                    let weight = component.local[i * local_columns + j];
                    Self::accumulate(
                        component,
                        &self.totals,
                        columns,
                        j,
                        weight,
                        &mut self.scratch,
                    );
                }
                self.totals[r * columns..(r + 1) * columns].copy_from_slice(&self.scratch);
            }
        }
        for component in &self.components {
            let local_columns = component.assembler.layout().knowns.len();
            for i in 0..component.states {
                let row = &mut jacobian[(component.state_offset + i) * columns
                    ..(component.state_offset + i + 1) * columns];
                row.fill(0.0);
                for j in 0..local_columns {
                    let weight = component.local[i * local_columns + j];
                    Self::accumulate(component, &self.totals, columns, j, weight, row);
                }
            }
        }
        for (k, &r) in self.chosen_outputs.iter().enumerate() {
            let row = (self.states + k) * columns;
            jacobian[row..row + columns]
                .copy_from_slice(&self.totals[r * columns..(r + 1) * columns]);
        }
        Ok(())
    }
}
