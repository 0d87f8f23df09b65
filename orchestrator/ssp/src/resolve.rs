//! A [`SystemDescription`] checked against its FMUs' model descriptions and resolved once into
//! indices and value references, ready for a master.
//!
//! Checks and choices (SSP 1.0 with FMI 2.0 components):
//! - every declared component connector is a variable of the FMU, with a matching kind
//!   (input/output/parameter/... = causality) and base type (Enumeration is accessed as Integer);
//! - the direction of a connection follows the kinds, not start/end (SSP): the source is a
//!   component output (or local) or a system input; the sink is a component input or a system
//!   output. A connection with two sources or two sinks is an error; so is a sink connected twice;
//! - both ends have the same FMI base type (a Real output cannot feed an Integer input); system
//!   connectors without a type element take the type of what they connect to;
//! - an unconnected component input is a **warning**, not an error: FMI 2.0 gives every input a
//!   start value, which it keeps; an unconnected system input is a warning too (it is held at its
//!   start value unless the master feeds it from a signal). A system output that nothing feeds is
//!   an **error**: it would have no value at all;
//! - String and Binary connections are refused (the master exchanges Real, Integer and Boolean);
//! - parameter values (component bindings, then system bindings, which take precedence, later
//!   bindings over earlier ones) must match the variable's type (an Integer value may set a Real)
//!   and the variable must be settable before initialization (an input, a non-constant parameter,
//!   or a variable with `initial="exact"|"approx"`). Names that match no variable are ignored with
//!   a warning, as SSP prescribes. A system-level value named after a system input connector sets
//!   that input's start value;
//! - the Gauss-Seidel order and algebraic loops: see [`graph`](super::graph). An algebraic loop
//!   does not fail `resolve`: it is kept in [`ResolvedSystem::order_problem`] and reported (as
//!   an error naming the variables of the loop) by [`ResolvedSystem::gauss_seidel_order`], which
//!   the Gauss-Seidel master calls; Jacobi runs such a system.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use model_description::{BaseType, Causality, ModelDescription, Variability};

use super::error::{Location, SystemError, SystemErrorKind, SystemWarning};
use super::graph::{OrderError, gauss_seidel_order};
use super::parameters::{bind_value, convert};
use super::resolved::{
    InputPort, OrderProblem, OutputPort, ResolvedComponent, ResolvedConnection, ResolvedSystem,
    Source, SystemInput, SystemOutput,
};
use super::ssd::{
    Component, Connection, ConnectorKind, ConnectorType, Endpoint, ParameterBinding,
    SystemDescription,
};
use super::ssv::ParameterValue;
use super::value::{base_type_name, causality_name, variable_base_type, variable_start};

fn connector_base_type(connector_type: ConnectorType) -> Option<BaseType> {
    match connector_type {
        ConnectorType::Real => Some(BaseType::Real),
        ConnectorType::Integer | ConnectorType::Enumeration => Some(BaseType::Integer),
        ConnectorType::Boolean => Some(BaseType::Boolean),
        ConnectorType::String => Some(BaseType::String),
        ConnectorType::Binary => None,
    }
}

/// Checks `description` against the model description of each component (`model_descriptions`
/// is parallel to `description.components`) and resolves it.
pub fn resolve(
    description: &SystemDescription,
    model_descriptions: &[&ModelDescription],
) -> Result<ResolvedSystem, SystemError> {
    if model_descriptions.len() != description.components.len() {
        return Err(SystemError::new(
            Location::file(&description.file),
            SystemErrorKind::ModelDescriptionCount {
                components: description.components.len(),
                given: model_descriptions.len(),
            },
        ));
    }
    let mut resolver = Resolver {
        description,
        file: &description.file,
        models: model_descriptions,
        lookups: model_descriptions
            .iter()
            .map(|md| {
                md.model_variables
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (v.name.as_str(), i))
                    .collect()
            })
            .collect(),
        components: Vec::new(),
        warnings: Vec::new(),
    };
    resolver.components()?;
    resolver.check_declared_connectors()?;
    let wiring = resolver.connections()?;
    let mut system_inputs = wiring.system_inputs;
    resolver.parameters(&mut system_inputs)?;
    resolver.warn_unconnected(&wiring.connections, &system_inputs);

    let (order, order_problem) = match gauss_seidel_order(&resolver.components, &wiring.connections)
    {
        Ok(order) => (order, None),
        Err(e) => {
            let problem = match e {
                OrderError::AlgebraicLoop { path, connection } => OrderProblem::AlgebraicLoop {
                    path,
                    location: wiring
                        .connections
                        .get(connection)
                        .map_or_else(|| Location::file(resolver.file), |c| c.location.clone()),
                },
                OrderError::ComponentCycle { components } => OrderProblem::ComponentCycle {
                    components: components
                        .iter()
                        .map(|&c| resolver.components[c].name.clone())
                        .collect(),
                    location: Location::file(resolver.file),
                },
            };
            ((0..resolver.components.len()).collect(), Some(problem))
        }
    };

    Ok(ResolvedSystem {
        name: if description.system_name.is_empty() {
            description.name.clone()
        } else {
            description.system_name.clone()
        },
        file: description.file.clone(),
        components: resolver.components,
        connections: wiring.connections,
        system_inputs,
        system_outputs: wiring.system_outputs,
        order,
        order_problem,
        experiment: description.default_experiment.clone().unwrap_or_default(),
        warnings: resolver.warnings,
    })
}

struct Resolver<'a> {
    description: &'a SystemDescription,
    file: &'a Path,
    models: &'a [&'a ModelDescription],
    /// Per component: variable name -> index in ModelVariables.
    lookups: Vec<HashMap<&'a str, usize>>,
    components: Vec<ResolvedComponent>,
    warnings: Vec<SystemWarning>,
}

/// The result of resolving the connections.
struct Wiring {
    connections: Vec<ResolvedConnection>,
    system_inputs: Vec<SystemInput>,
    system_outputs: Vec<SystemOutput>,
}

/// One end of a connection, resolved.
#[derive(Clone, Copy)]
enum End {
    /// A component variable (index in ModelVariables).
    Variable { component: usize, variable: usize },
    /// A system connector (index in the system's connectors).
    System(usize),
}

impl<'a> Resolver<'a> {
    fn component_location(&self, component: &Component) -> Location {
        Location::at(self.file, component.line, &component.element)
    }

    fn components(&mut self) -> Result<(), SystemError> {
        for (c, component) in self.description.components.iter().enumerate() {
            let md = self.models[c];
            let location = self.component_location(component);
            let mut inputs = Vec::new();
            for (index, variable) in md.model_variables.iter().enumerate() {
                if variable.causality == Causality::Input {
                    inputs.push(InputPort {
                        name: variable.name.clone(),
                        value_reference: variable.value_reference,
                        base_type: variable_base_type(variable),
                        start: variable_start(variable),
                        feedthrough: false,
                        variable_index: index,
                    });
                }
            }
            let mut outputs = Vec::new();
            let mut unlisted = Vec::new();
            for (index, variable) in md.model_variables.iter().enumerate() {
                if variable.causality != Causality::Output {
                    continue;
                }
                let depends_on = output_dependencies(md, index, &inputs).unwrap_or_else(|| {
                    unlisted.push(variable.name.clone());
                    (0..inputs.len()).collect()
                });
                outputs.push(OutputPort {
                    name: variable.name.clone(),
                    value_reference: variable.value_reference,
                    base_type: variable_base_type(variable),
                    depends_on,
                    variable_index: index,
                });
            }
            if !unlisted.is_empty() && !inputs.is_empty() {
                self.warnings.push(SystemWarning {
                    location: location.clone(),
                    message: format!(
                        "outputs of '{}' missing from ModelStructure/Outputs ({}): assumed to \
                         depend on all inputs",
                        component.name,
                        unlisted.join(", ")
                    ),
                    unconnected_input: None,
                });
            }
            for output in &outputs {
                for &p in &output.depends_on {
                    inputs[p].feedthrough = true;
                }
            }
            self.components.push(ResolvedComponent {
                name: component.name.clone(),
                source: component.source.clone(),
                inputs,
                outputs,
                parameters: Vec::new(),
                location,
            });
        }
        Ok(())
    }

    fn check_declared_connectors(&self) -> Result<(), SystemError> {
        for (c, component) in self.description.components.iter().enumerate() {
            for connector in &component.connectors {
                let location = Location::at(self.file, connector.line, &connector.element);
                let Some(&index) = self.lookups[c].get(connector.name.as_str()) else {
                    return Err(SystemError::new(
                        location,
                        SystemErrorKind::UnknownConnector {
                            component: component.name.clone(),
                            connector: connector.name.clone(),
                        },
                    ));
                };
                let variable = &self.models[c].model_variables[index];
                let kind_matches = match connector.kind {
                    ConnectorKind::Input => variable.causality == Causality::Input,
                    ConnectorKind::Output => variable.causality == Causality::Output,
                    ConnectorKind::Parameter | ConnectorKind::StructuralParameter => {
                        variable.causality == Causality::Parameter
                    }
                    ConnectorKind::CalculatedParameter => {
                        variable.causality == Causality::CalculatedParameter
                    }
                    ConnectorKind::Local => variable.causality == Causality::Local,
                    ConnectorKind::Constant => variable.variability == Variability::Constant,
                    ConnectorKind::Unspecified => true,
                    ConnectorKind::Inout => false,
                };
                if !kind_matches {
                    return Err(SystemError::new(
                        location,
                        SystemErrorKind::KindMismatch {
                            connector: format!("{}.{}", component.name, connector.name),
                            kind: connector.kind.as_str().to_string(),
                            causality: causality_name(variable.causality).to_string(),
                        },
                    ));
                }
                let md = self.models[c];
                if let (Some(declared), Some(actual)) = (&connector.unit, variable.unit(md))
                    && declared != actual
                {
                    return Err(SystemError::new(
                        location,
                        SystemErrorKind::UnitMismatch {
                            from: format!("connector {}.{}", component.name, connector.name),
                            from_unit: declared.clone(),
                            to: format!("FMU variable {}", variable.name),
                            to_unit: actual.to_string(),
                        },
                    ));
                }
                if let Some(declared) = connector.connector_type {
                    let actual = variable_base_type(variable);
                    if connector_base_type(declared) != Some(actual) {
                        return Err(SystemError::new(
                            location,
                            SystemErrorKind::TypeMismatch {
                                from: format!("connector {}.{}", component.name, connector.name),
                                from_type: declared.as_str().to_string(),
                                to: format!("FMU variable {}", variable.name),
                                to_type: base_type_name(actual).to_string(),
                            },
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn end(&self, endpoint: &Endpoint, location: &Location) -> Result<End, SystemError> {
        match &endpoint.element {
            None => self
                .description
                .connectors
                .iter()
                .position(|c| c.name == endpoint.connector)
                .map(End::System),
            Some(element) => self.description.component_index(element).and_then(|c| {
                self.lookups[c]
                    .get(endpoint.connector.as_str())
                    .map(|&variable| End::Variable {
                        component: c,
                        variable,
                    })
            }),
        }
        // The SSD reader checked that the connector is declared, and declared connectors were
        // checked against the FMU: this is only reached for an inconsistent hand-made description.
        .ok_or_else(|| {
            SystemError::new(
                location.clone(),
                SystemErrorKind::DanglingConnection {
                    endpoint: endpoint.to_string(),
                    declared: Vec::new(),
                },
            )
        })
    }

    fn connections(&mut self) -> Result<Wiring, SystemError> {
        let system_connectors = &self.description.connectors;
        // Types of system connectors: declared, else inferred from their first connection.
        let mut system_types: Vec<Option<BaseType>> = Vec::with_capacity(system_connectors.len());
        for connector in system_connectors {
            let location = Location::at(self.file, connector.line, &connector.element);
            let base_type = match connector.connector_type {
                None => None,
                Some(t) => Some(connector_base_type(t).ok_or_else(|| {
                    SystemError::new(
                        location.clone(),
                        SystemErrorKind::Unsupported("Binary connectors".to_string()),
                    )
                })?),
            };
            system_types.push(base_type);
        }

        struct Pending {
            source: End,
            sink: End,
            location: Location,
        }
        let mut pending: Vec<Pending> = Vec::new();
        let mut sinks: HashMap<(Option<usize>, usize), usize> = HashMap::new();
        for connection in &self.description.connections {
            let location = Location::at(self.file, connection.line, &connection.element);
            let start = self.end(&connection.start, &location)?;
            let end = self.end(&connection.end, &location)?;
            let (source, sink) = self.direction(connection, start, end, &location)?;

            let sink_key = match sink {
                End::Variable {
                    component,
                    variable,
                } => (Some(component), variable),
                End::System(index) => (None, index),
            };
            if let Some(&first_line) = sinks.get(&sink_key) {
                let input = self.end_name(sink);
                return Err(SystemError::new(
                    location,
                    SystemErrorKind::InputConnectedTwice {
                        input,
                        first_line: Some(first_line),
                    },
                ));
            }
            sinks.insert(sink_key, connection.line);

            // Types: both ends must agree; an untyped system connector takes the other's type.
            let source_type = self.end_type(source, &system_types);
            let sink_type = self.end_type(sink, &system_types);
            match (source_type, sink_type) {
                (Some(a), Some(b)) if a != b => {
                    return Err(SystemError::new(
                        location,
                        SystemErrorKind::TypeMismatch {
                            from: self.end_name(source),
                            from_type: base_type_name(a).to_string(),
                            to: self.end_name(sink),
                            to_type: base_type_name(b).to_string(),
                        },
                    ));
                }
                (Some(t), None) | (None, Some(t)) => {
                    for end in [source, sink] {
                        if let End::System(index) = end {
                            system_types[index] = Some(t);
                        }
                    }
                }
                _ => {}
            }
            self.check_units(source, sink, &location)?;
            if let Some(t @ BaseType::String) = source_type.or(sink_type) {
                return Err(SystemError::new(
                    location,
                    SystemErrorKind::Unsupported(format!(
                        "{} connections ('{}' -> '{}'): the master exchanges Real, Integer and \
                         Boolean values",
                        base_type_name(t),
                        self.end_name(source),
                        self.end_name(sink)
                    )),
                ));
            }
            pending.push(Pending {
                source,
                sink,
                location,
            });
        }

        // System inputs and outputs, in declaration order.
        let mut system_inputs = Vec::new();
        let mut input_index = vec![usize::MAX; system_connectors.len()];
        let mut outputs_declared = Vec::new();
        for (i, connector) in system_connectors.iter().enumerate() {
            let location = Location::at(self.file, connector.line, &connector.element);
            match connector.kind {
                ConnectorKind::Input => {
                    input_index[i] = system_inputs.len();
                    system_inputs.push(SystemInput {
                        name: connector.name.clone(),
                        base_type: system_types[i].unwrap_or(BaseType::Real),
                        start: None,
                        location,
                    });
                }
                ConnectorKind::Output => outputs_declared.push((i, location)),
                _ => {}
            }
        }

        let mut connections = Vec::new();
        let mut output_sources: HashMap<usize, Source> = HashMap::new();
        for p in &pending {
            let source = match p.source {
                End::Variable {
                    component,
                    variable,
                } => Source::Output {
                    component,
                    port: self.output_port(component, variable),
                },
                End::System(index) => Source::SystemInput(input_index[index]),
            };
            match p.sink {
                End::Variable {
                    component,
                    variable,
                } => {
                    let input = self.components[component]
                        .inputs
                        .iter()
                        .position(|port| port.variable_index == variable)
                        .unwrap_or(0);
                    let base_type = self.components[component].inputs[input].base_type;
                    // A system input's start: the start of the first input it feeds.
                    if let Source::SystemInput(si) = source
                        && system_inputs[si].start.is_none()
                    {
                        system_inputs[si].start =
                            self.components[component].inputs[input].start.clone();
                    }
                    connections.push(ResolvedConnection {
                        source,
                        component,
                        input,
                        base_type,
                        location: p.location.clone(),
                    });
                }
                End::System(index) => {
                    output_sources.insert(index, source);
                }
            }
        }

        let mut system_outputs = Vec::new();
        for (i, location) in outputs_declared {
            let connector = &system_connectors[i];
            let Some(&source) = output_sources.get(&i) else {
                return Err(SystemError::new(
                    location,
                    SystemErrorKind::UnconnectedSystemOutput {
                        name: connector.name.clone(),
                    },
                ));
            };
            system_outputs.push(SystemOutput {
                name: connector.name.clone(),
                base_type: system_types[i].unwrap_or(BaseType::Real),
                source,
                location,
            });
        }
        Ok(Wiring {
            connections,
            system_inputs,
            system_outputs,
        })
    }

    /// (source, sink) of a connection, from the kinds of its ends.
    fn direction(
        &self,
        connection: &Connection,
        start: End,
        end: End,
        location: &Location,
    ) -> Result<(End, End), SystemError> {
        #[derive(PartialEq)]
        enum Role {
            Source,
            Sink,
        }
        let role = |e: End| -> Result<Role, SystemError> {
            match e {
                End::Variable {
                    component,
                    variable,
                } => {
                    let v = &self.models[component].model_variables[variable];
                    match v.causality {
                        Causality::Output | Causality::Local => Ok(Role::Source),
                        Causality::Input => Ok(Role::Sink),
                        other => Err(SystemError::new(
                            location.clone(),
                            SystemErrorKind::Unsupported(format!(
                                "connecting '{}.{}' of causality \"{}\" (parameter connections)",
                                self.components[component].name,
                                v.name,
                                causality_name(other)
                            )),
                        )),
                    }
                }
                End::System(index) => {
                    let connector = &self.description.connectors[index];
                    match connector.kind {
                        ConnectorKind::Input => Ok(Role::Source),
                        ConnectorKind::Output => Ok(Role::Sink),
                        other => Err(SystemError::new(
                            location.clone(),
                            SystemErrorKind::Unsupported(format!(
                                "connecting system connector '{}' of kind \"{}\"",
                                connector.name,
                                other.as_str()
                            )),
                        )),
                    }
                }
            }
        };
        let (a, b) = (role(start)?, role(end)?);
        let problem = match (a, b) {
            (Role::Source, Role::Sink) => return Ok((start, end)),
            (Role::Sink, Role::Source) => return Ok((end, start)),
            (Role::Source, Role::Source) => "joins two sources (outputs or system inputs)",
            (Role::Sink, Role::Sink) => "joins two sinks (inputs or system outputs)",
        };
        Err(SystemError::new(
            location.clone(),
            SystemErrorKind::ConnectionDirection {
                start: connection.start.to_string(),
                end: connection.end.to_string(),
                problem,
            },
        ))
    }

    /// The declared unit of an end: the FMU variable's (its own or its declaredType's), or the
    /// system connector's `unit` attribute.
    fn end_unit(&self, end: End) -> Option<&'a str> {
        match end {
            End::Variable {
                component,
                variable,
            } => {
                let md = self.models[component];
                md.model_variables[variable].unit(md)
            }
            End::System(index) => self.description.connectors[index].unit.as_deref(),
        }
    }

    /// Refuses a connection whose ends declare different units; warns about a unit that is
    /// defined neither in the FMU's UnitDefinitions nor in the SSD's Units.
    fn check_units(
        &mut self,
        source: End,
        sink: End,
        location: &Location,
    ) -> Result<(), SystemError> {
        let (from_unit, to_unit) = (self.end_unit(source), self.end_unit(sink));
        if let (Some(from_unit), Some(to_unit)) = (from_unit, to_unit)
            && from_unit != to_unit
        {
            return Err(SystemError::new(
                location.clone(),
                SystemErrorKind::UnitMismatch {
                    from: self.end_name(source),
                    from_unit: from_unit.to_string(),
                    to: self.end_name(sink),
                    to_unit: to_unit.to_string(),
                },
            ));
        }
        for (end, unit) in [(source, from_unit), (sink, to_unit)] {
            let Some(unit) = unit else { continue };
            let defined_in_ssd = self.description.units.iter().any(|u| u == unit);
            let defined_in_fmu = match end {
                End::Variable { component, .. } => self.models[component].unit(unit).is_some(),
                End::System(_) => false,
            };
            if !defined_in_ssd && !defined_in_fmu {
                let message = format!(
                    "unit \"{unit}\" of '{}' is defined neither in {} nor in the SSD's \
                     <ssd:Units>: it is compared by name only",
                    self.end_name(end),
                    match end {
                        End::Variable { .. } => "the model description's <UnitDefinitions>",
                        End::System(_) => "a model description",
                    }
                );
                if !self.warnings.iter().any(|w| w.message == message) {
                    self.warnings.push(SystemWarning {
                        location: location.clone(),
                        message,
                        unconnected_input: None,
                    });
                }
            }
        }
        Ok(())
    }

    fn end_type(&self, end: End, system_types: &[Option<BaseType>]) -> Option<BaseType> {
        match end {
            End::Variable {
                component,
                variable,
            } => Some(variable_base_type(
                &self.models[component].model_variables[variable],
            )),
            End::System(index) => system_types[index],
        }
    }

    fn end_name(&self, end: End) -> String {
        match end {
            End::Variable {
                component,
                variable,
            } => format!(
                "{}.{}",
                self.components[component].name,
                self.models[component].model_variables[variable].name
            ),
            End::System(index) => self.description.connectors[index].name.clone(),
        }
    }

    /// The output port of a source variable; a connected local becomes an extra output that is
    /// assumed to depend on all inputs (ModelStructure says nothing about locals).
    fn output_port(&mut self, component: usize, variable: usize) -> usize {
        let c = &mut self.components[component];
        if let Some(port) = c.outputs.iter().position(|p| p.variable_index == variable) {
            return port;
        }
        let v = &self.models[component].model_variables[variable];
        let all_inputs: Vec<usize> = (0..c.inputs.len()).collect();
        for input in &mut c.inputs {
            input.feedthrough = true;
        }
        c.outputs.push(OutputPort {
            name: v.name.clone(),
            value_reference: v.value_reference,
            base_type: variable_base_type(v),
            depends_on: all_inputs,
            variable_index: variable,
        });
        c.outputs.len() - 1
    }

    fn parameters(&mut self, system_inputs: &mut [SystemInput]) -> Result<(), SystemError> {
        let description = self.description;
        for (c, component) in description.components.iter().enumerate() {
            for binding in &component.parameter_bindings {
                for parameter in &binding.values.parameters {
                    let name = format!("{}{}", binding.prefix, parameter.name);
                    self.bind(c, &name, &parameter.value, &parameter.location)?;
                }
            }
        }
        for binding in &description.parameter_bindings {
            self.system_binding(binding, system_inputs)?;
        }
        Ok(())
    }

    fn system_binding(
        &mut self,
        binding: &ParameterBinding,
        system_inputs: &mut [SystemInput],
    ) -> Result<(), SystemError> {
        for parameter in &binding.values.parameters {
            let name = format!("{}{}", binding.prefix, parameter.name);
            if let Some(input) = system_inputs.iter_mut().find(|i| i.name == name) {
                let value =
                    convert(&parameter.value, input.base_type, None, &[]).map_err(|kind| {
                        SystemError::new(parameter.location.clone(), kind.named(&name))
                    })?;
                input.start = Some(value);
                continue;
            }
            // `component.variable`: the longest component name that prefixes it.
            let target = self
                .description
                .components
                .iter()
                .enumerate()
                .filter_map(|(i, c)| {
                    let variable = name.strip_prefix(c.name.as_str())?.strip_prefix('.')?;
                    (!variable.is_empty()).then_some((i, c.name.len(), variable))
                })
                .max_by_key(|&(_, length, _)| length)
                .map(|(i, _, variable)| (i, variable.to_string()));
            match target {
                Some((c, variable)) => {
                    self.bind(c, &variable, &parameter.value, &parameter.location)?;
                }
                None => self.warnings.push(SystemWarning {
                    location: parameter.location.clone(),
                    message: format!(
                        "parameter '{name}' names no system input nor component variable: ignored"
                    ),
                    unconnected_input: None,
                }),
            }
        }
        Ok(())
    }

    fn bind(
        &mut self,
        component: usize,
        name: &str,
        value: &ParameterValue,
        location: &Location,
    ) -> Result<(), SystemError> {
        let md = self.models[component];
        let Some(&index) = self.lookups[component].get(name) else {
            self.warnings.push(SystemWarning {
                location: location.clone(),
                message: format!(
                    "parameter '{name}' matches no variable of '{}': ignored",
                    self.components[component].name
                ),
                unconnected_input: None,
            });
            return Ok(());
        };
        let bound = bind_value(md, index, value, location)?;
        let parameters = &mut self.components[component].parameters;
        match parameters
            .iter_mut()
            .find(|p| p.value_reference == bound.value_reference && p.name == bound.name)
        {
            Some(existing) => *existing = bound,
            None => parameters.push(bound),
        }
        Ok(())
    }

    fn warn_unconnected(&mut self, connections: &[ResolvedConnection], inputs: &[SystemInput]) {
        for (c, component) in self.components.iter().enumerate() {
            for (p, input) in component.inputs.iter().enumerate() {
                if connections.iter().any(|k| k.component == c && k.input == p) {
                    continue;
                }
                let start = input
                    .start
                    .as_ref()
                    .map_or_else(|| "(none)".to_string(), |v| v.to_string());
                self.warnings.push(SystemWarning {
                    location: component.location.clone(),
                    message: format!(
                        "input '{}.{}' is not connected: it keeps its start value {start}",
                        component.name, input.name
                    ),
                    unconnected_input: Some(format!("{}.{}", component.name, input.name)),
                });
            }
        }
        for (i, input) in inputs.iter().enumerate() {
            let used = connections
                .iter()
                .any(|k| k.source == Source::SystemInput(i));
            if !used {
                self.warnings.push(SystemWarning {
                    location: input.location.clone(),
                    message: format!("system input '{}' is not connected to anything", input.name),
                    unconnected_input: None,
                });
            }
        }
    }
}

/// The inputs (indices into `inputs`) that output `index` depends on; `None` when ModelStructure
/// does not list the output.
fn output_dependencies(
    md: &ModelDescription,
    index: usize,
    inputs: &[InputPort],
) -> Option<Vec<usize>> {
    let one_based = u32::try_from(index + 1).ok()?;
    let unknown = md
        .model_structure
        .outputs
        .iter()
        .find(|u| u.index == one_based)?;
    Some(match &unknown.dependencies {
        // No `dependencies` attribute: depends on all knowns, so on every input.
        None => (0..inputs.len()).collect(),
        Some(list) => inputs
            .iter()
            .enumerate()
            .filter(|(_, input)| {
                u32::try_from(input.variable_index + 1).is_ok_and(|i| list.contains(&i))
            })
            .map(|(p, _)| p)
            .collect(),
    })
}

impl ResolvedSystem {
    /// A system of one FMU and nothing else (what `simulate FMU` runs): every input unconnected.
    pub fn single_component(
        name: &str,
        model_description: &ModelDescription,
    ) -> Result<ResolvedSystem, SystemError> {
        let file = PathBuf::from(format!("{name}.fmu"));
        let description = SystemDescription {
            file: file.clone(),
            base_dir: PathBuf::from("."),
            name: name.to_string(),
            system_name: name.to_string(),
            connectors: Vec::new(),
            components: vec![Component {
                name: name.to_string(),
                source: None,
                connectors: Vec::new(),
                parameter_bindings: Vec::new(),
                line: 0,
                element: "Component".to_string(),
            }],
            connections: Vec::new(),
            parameter_bindings: Vec::new(),
            default_experiment: None,
            units: Vec::new(),
            annotations: Vec::new(),
        };
        let mut system = resolve(&description, &[model_description])?;
        // No SSD: the unconnected-input warnings say nothing the user did not ask for.
        system.warnings.clear();
        system.components[0].location = Location::file(&file);
        Ok(system)
    }
}
