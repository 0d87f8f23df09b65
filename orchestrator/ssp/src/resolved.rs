//! The resolved system: what a master runs, every name turned into indices and value
//! references (built by [`resolve`](super::resolve())).

use std::path::PathBuf;

use model_description::BaseType;

use super::error::{Location, SystemError, SystemErrorKind, SystemWarning};
use super::ssd::Experiment;
use super::value::Value;

/// An input of a component (a variable with causality="input").
#[derive(Clone, Debug, PartialEq)]
pub struct InputPort {
    pub name: String,
    pub value_reference: u32,
    pub base_type: BaseType,
    pub start: Option<Value>,
    /// Some output of the component depends on it directly (ModelStructure).
    pub feedthrough: bool,
    /// 0-based index in the model description's ModelVariables.
    pub variable_index: usize,
}

/// An output of a component (causality="output"; also a connected local).
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPort {
    pub name: String,
    pub value_reference: u32,
    pub base_type: BaseType,
    /// Indices (into the component's `inputs`) of the inputs it depends on directly.
    pub depends_on: Vec<usize>,
    pub variable_index: usize,
}

/// A value to set on a component before initialization.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundParameter {
    pub name: String,
    pub value_reference: u32,
    pub value: Value,
    /// Where the value comes from.
    pub location: Location,
}

/// A component with its FMU's ports.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedComponent {
    pub name: String,
    /// `source` in the SSD (find the file with [`FmuLocator`](super::FmuLocator)).
    pub source: Option<String>,
    pub inputs: Vec<InputPort>,
    pub outputs: Vec<OutputPort>,
    /// Parameter values to set before initialization, in binding order (one per variable).
    pub parameters: Vec<BoundParameter>,
    pub location: Location,
}

impl ResolvedComponent {
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|p| p.name == name)
    }

    /// Whether any output depends directly on any input.
    pub fn has_feedthrough(&self) -> bool {
        self.inputs.iter().any(|p| p.feedthrough)
    }
}

/// Where a connected value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Source {
    /// `outputs[port]` of `components[component]`.
    Output { component: usize, port: usize },
    /// `system_inputs[index]`.
    SystemInput(usize),
}

/// A connection into a component input.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedConnection {
    pub source: Source,
    /// The sink: `components[component].inputs[input]`.
    pub component: usize,
    pub input: usize,
    pub base_type: BaseType,
    pub location: Location,
}

/// A system-level input connector.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemInput {
    pub name: String,
    pub base_type: BaseType,
    /// Its value when no signal feeds it: a system-level parameter value, else the start value of
    /// the first component input it feeds.
    pub start: Option<Value>,
    pub location: Location,
}

/// A system-level output connector and what feeds it.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemOutput {
    pub name: String,
    pub base_type: BaseType,
    pub source: Source,
    pub location: Location,
}

/// A system ready to be run: names resolved to indices and value references.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedSystem {
    pub name: String,
    /// The `.ssd` file (for messages).
    pub file: PathBuf,
    pub components: Vec<ResolvedComponent>,
    pub connections: Vec<ResolvedConnection>,
    pub system_inputs: Vec<SystemInput>,
    pub system_outputs: Vec<SystemOutput>,
    /// Gauss-Seidel evaluation order (component indices); document order when there is none
    /// (see `order_problem`).
    pub order: Vec<usize>,
    /// Why no Gauss-Seidel order exists (an algebraic loop), if so. Such a system can still run
    /// under Jacobi, which breaks every loop by a one-step delay.
    pub order_problem: Option<OrderProblem>,
    pub experiment: Experiment,
    pub warnings: Vec<SystemWarning>,
}

/// Why the components cannot be put in a Gauss-Seidel order.
#[derive(Clone, Debug, PartialEq)]
pub enum OrderProblem {
    /// The variables around the loop, first repeated at the end; located at a connection of it.
    AlgebraicLoop {
        path: Vec<String>,
        location: Location,
    },
    /// See [`SystemErrorKind::ComponentCycle`].
    ComponentCycle {
        components: Vec<String>,
        location: Location,
    },
}

impl OrderProblem {
    /// The problem as an error.
    pub fn to_error(&self) -> SystemError {
        match self {
            Self::AlgebraicLoop { path, location } => SystemError::new(
                location.clone(),
                SystemErrorKind::AlgebraicLoop { path: path.clone() },
            ),
            Self::ComponentCycle {
                components,
                location,
            } => SystemError::new(
                location.clone(),
                SystemErrorKind::ComponentCycle {
                    components: components.clone(),
                },
            ),
        }
    }
}

impl ResolvedSystem {
    /// The Gauss-Seidel order, or the algebraic loop that prevents one.
    pub fn gauss_seidel_order(&self) -> Result<&[usize], SystemError> {
        match &self.order_problem {
            None => Ok(&self.order),
            Some(problem) => Err(problem.to_error()),
        }
    }

    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }

    /// `component.variable` or the system input's name.
    pub fn source_name(&self, source: Source) -> String {
        match source {
            Source::Output { component, port } => {
                let c = &self.components[component];
                format!("{}.{}", c.name, c.outputs[port].name)
            }
            Source::SystemInput(index) => self.system_inputs[index].name.clone(),
        }
    }

    /// The connection feeding `components[component].inputs[input]`, if any.
    pub fn connection_into(&self, component: usize, input: usize) -> Option<&ResolvedConnection> {
        self.connections
            .iter()
            .find(|c| c.component == component && c.input == input)
    }
}
