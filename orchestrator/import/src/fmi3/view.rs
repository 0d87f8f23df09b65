//! [`ScalarView`]: an FMI 3.0 model description as the rest of the orchestrator sees a model:
//! one scalar variable per array element, in the FMI 2.0 shape ([`ModelDescription`]) that the
//! systems (SSP resolution, feedthrough order), the masters and the results are written for.
//!
//! - **Names.** A scalar keeps its name; an array's elements are `name[1]`, `name[2]`, ... (one
//!   dimension) or `name[1,1]`, `name[1,2]`, ... (row-major, 1-based), the result columns of
//!   FMI 3.0 arrays. Aliases are not repeated: a variable is reached by its own name.
//! - **Value references** of the view are the positions of its variables (0, 1, 2, ...): each
//!   element gets its own, which [`ScalarView::element`] maps back to the FMI 3.0 value
//!   reference and the element's offset in the array.
//! - **Types.** Float32/Float64 are Real; Int8 ... UInt64 and Enumeration are Integer (the
//!   master's 32-bit integers: a value outside their range is an error when it is read or set,
//!   never wrapped); Boolean is Boolean; String is String; Binary is String holding hexadecimal
//!   bytes. Clocks are left out (Scheduled Execution is not run).
//! - **Causality, variability, initial** as the FMI 3.0 description gives them, defaults made
//!   explicit; a structural parameter is a calculated parameter here (its value fixes the array
//!   sizes the view was built with, so it is read, never set); inputs have no `initial` (FMI
//!   2.0's rule).
//! - **Units**: each Real's own unit or its declared type's; the unit definitions without
//!   display units' `inverse`.
//! - **Model structure** by element: an output array is one `<Unknown>` per element, a
//!   dependency on an array depends on all its elements; each element of a
//!   `<ContinuousStateDerivative>` is a derivative whose `derivative` names the matching element
//!   of its state; `numberOfEventIndicators` counts the elements of the `<EventIndicator>`s.

use std::collections::HashMap;

use model_description::fmi3::{
    self, BaseType as Base3, Causality as Causality3, MAX_ARRAY_ELEMENTS, VariableKind as Kind3,
    element_names, hex,
};
use model_description::{
    BaseUnit, Causality, CoSimulation, DisplayUnit, EnumerationItem, ModelDescription,
    ModelExchange, ScalarVariable, SimpleType, SimpleTypeKind, Unit, Unknown, Variability,
    VariableKind,
};

/// The most scalar elements an FMU may have in all for the view (2^24): each is a variable of
/// the view, a column of the results, a slot of the master's buffers.
pub const MAX_ELEMENTS: usize = 1 << 24;

/// One FMI 3.0 variable of the view, with its place in the element list.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewVariable {
    /// The FMI 3.0 value reference.
    pub value_reference: u32,
    pub base_type: Base3,
    /// Its element count (1 for a scalar).
    pub len: usize,
    /// The view's value reference of its first element; the others follow.
    pub first_element: u32,
}

/// One scalar element of the view: the variable (index into [`ScalarView::variables`]) and
/// the element's offset in it (row-major).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Element {
    pub variable: usize,
    pub offset: usize,
}

/// The scalar view of an FMI 3.0 model description (see the module documentation).
#[derive(Clone, Debug)]
pub struct ScalarView {
    model_description: ModelDescription,
    elements: Vec<Element>,
    variables: Vec<ViewVariable>,
    /// FMI 3.0 value reference -> index into `variables`.
    by_value_reference: HashMap<u32, usize>,
    state_count: usize,
    event_indicator_count: usize,
}

/// No Float32 can be a row or column of a Jacobian (a continuous variable: a state or
/// derivative; an input or output): the view's directional derivatives
/// ([`super::ScalarInstance::get_directional_derivative`]) pass Float64 only,
/// so an FMU with such a Float32 gets its Jacobian by differences.
fn float64_jacobian(md: &fmi3::ModelDescription) -> bool {
    !md.model_variables.iter().any(|variable| {
        variable.base_type() == Base3::Float32
            && (matches!(variable.causality, Causality3::Input | Causality3::Output)
                || variable.effective_variability() == fmi3::Variability::Continuous)
    })
}

impl ScalarView {
    /// Builds the view; an error (a message) when an array's sizes cannot be taken (see
    /// [`fmi3::ModelDescription::dimension_sizes`]) or the FMU has more than [`MAX_ELEMENTS`].
    pub fn new(md: &fmi3::ModelDescription) -> Result<ScalarView, String> {
        let by_value_reference_all: HashMap<u32, &fmi3::Variable> = md
            .model_variables
            .iter()
            .map(|variable| (variable.value_reference, variable))
            .collect();
        let types: HashMap<&str, &fmi3::TypeDefinition> = md
            .type_definitions
            .iter()
            .map(|definition| (definition.name.as_str(), definition))
            .collect();
        let directional = |declared: bool| declared && float64_jacobian(md);
        let mut view = ModelDescription {
            fmi_version: md.fmi_version.clone(),
            model_name: md.model_name.clone(),
            guid: md.instantiation_token.clone(),
            description: md.description.clone(),
            author: md.author.clone(),
            version: md.version.clone(),
            copyright: md.copyright.clone(),
            license: md.license.clone(),
            generation_tool: md.generation_tool.clone(),
            generation_date_and_time: md.generation_date_and_time.clone(),
            variable_naming_convention: md.variable_naming_convention.clone(),
            co_simulation: md.co_simulation.as_ref().map(|cs| CoSimulation {
                model_identifier: cs.interface.model_identifier.clone(),
                needs_execution_tool: cs.interface.needs_execution_tool,
                can_handle_variable_communication_step_size: cs
                    .can_handle_variable_communication_step_size,
                can_interpolate_inputs: false,
                max_output_derivative_order: cs.max_output_derivative_order,
                can_run_asynchronuously: false,
                can_be_instantiated_only_once_per_process: cs
                    .interface
                    .can_be_instantiated_only_once_per_process,
                can_not_use_memory_management_functions: false,
                can_get_and_set_fmu_state: cs.interface.can_get_and_set_fmu_state,
                can_serialize_fmu_state: cs.interface.can_serialize_fmu_state,
                provides_directional_derivative: directional(
                    cs.interface.provides_directional_derivatives,
                ),
                source_files: Vec::new(),
            }),
            has_model_exchange: md.model_exchange.is_some(),
            model_exchange: md.model_exchange.as_ref().map(|me| ModelExchange {
                model_identifier: me.interface.model_identifier.clone(),
                needs_execution_tool: me.interface.needs_execution_tool,
                completed_integrator_step_not_needed: !me.needs_completed_integrator_step,
                can_be_instantiated_only_once_per_process: me
                    .interface
                    .can_be_instantiated_only_once_per_process,
                can_not_use_memory_management_functions: false,
                can_get_and_set_fmu_state: me.interface.can_get_and_set_fmu_state,
                can_serialize_fmu_state: me.interface.can_serialize_fmu_state,
                provides_directional_derivative: directional(
                    me.interface.provides_directional_derivatives,
                ),
            }),
            unit_definitions: md
                .unit_definitions
                .iter()
                .map(|unit| Unit {
                    name: unit.name.clone(),
                    base_unit: unit.base_unit.clone().map(|base| BaseUnit { ..base }),
                    display_units: unit
                        .display_units
                        .iter()
                        .map(|display| DisplayUnit {
                            name: display.name.clone(),
                            factor: display.factor,
                            offset: display.offset,
                        })
                        .collect(),
                })
                .collect(),
            log_categories: md.log_categories.clone(),
            default_experiment: md.default_experiment.clone(),
            ..ModelDescription::default()
        };
        let mut elements = Vec::new();
        let mut variables = Vec::new();
        let mut by_value_reference = HashMap::new();
        let lookup = |vr: u32| by_value_reference_all.get(&vr).copied();
        for variable in &md.model_variables {
            if matches!(variable.kind, Kind3::Clock(_)) {
                continue;
            }
            let sizes = md
                .dimension_sizes(variable, lookup, MAX_ARRAY_ELEMENTS)
                .map_err(|error| format!("variable \"{}\": {error}", variable.name))?;
            let names = element_names(&variable.name, &sizes);
            if elements.len() + names.len() > MAX_ELEMENTS {
                return Err(format!(
                    "the FMU has more than {MAX_ELEMENTS} scalar variables and array elements"
                ));
            }
            let first_element = u32::try_from(elements.len())
                .map_err(|_| "too many scalar variables".to_owned())?;
            let index = variables.len();
            if by_value_reference
                .insert(variable.value_reference, index)
                .is_some()
            {
                return Err(format!(
                    "two variables have valueReference {}",
                    variable.value_reference
                ));
            }
            variables.push(ViewVariable {
                value_reference: variable.value_reference,
                base_type: variable.base_type(),
                len: names.len(),
                first_element,
            });
            let enumeration_type = enumeration_type(variable, &types, &mut view.type_definitions);
            for (offset, name) in names.into_iter().enumerate() {
                let value_reference = u32::try_from(elements.len())
                    .map_err(|_| "too many scalar variables".to_owned())?;
                elements.push(Element {
                    variable: index,
                    offset,
                });
                view.model_variables.push(scalar(
                    md,
                    variable,
                    &types,
                    name,
                    value_reference,
                    offset,
                    enumeration_type.as_deref(),
                ));
            }
        }
        let mut view = ScalarView {
            model_description: view,
            elements,
            variables,
            by_value_reference,
            state_count: 0,
            event_indicator_count: 0,
        };
        view.model_structure(md);
        Ok(view)
    }

    fn model_structure(&mut self, md: &fmi3::ModelDescription) {
        let structure = &md.model_structure;
        let by_value_reference: HashMap<u32, &fmi3::Variable> = md
            .model_variables
            .iter()
            .map(|variable| (variable.value_reference, variable))
            .collect();
        let mut outputs = Vec::new();
        for unknown in &structure.outputs {
            outputs.extend(self.unknowns(unknown));
        }
        let mut derivatives = Vec::new();
        for unknown in &structure.continuous_state_derivatives {
            let state = by_value_reference
                .get(&unknown.value_reference)
                .and_then(|variable| variable.kind.derivative())
                .and_then(|state| self.variable(state).cloned());
            for element in self.unknowns(unknown) {
                // The derivative attribute names the matching element of the state (1-based
                // view index), as FMI 2.0 pairs them.
                let offset = element
                    .index
                    .checked_sub(1)
                    .and_then(|position| self.elements.get(position as usize))
                    .map(|element| element.offset);
                if let (Some(state), Some(offset)) = (&state, offset)
                    && offset < state.len
                    && let Some(variable) = self
                        .model_description
                        .model_variables
                        .get_mut((element.index - 1) as usize)
                    && let VariableKind::Real { derivative, .. } = &mut variable.kind
                {
                    *derivative = Some(state.first_element + offset as u32 + 1);
                }
                derivatives.push(element);
            }
        }
        let mut initial_unknowns = Vec::new();
        for unknown in &structure.initial_unknowns {
            initial_unknowns.extend(self.unknowns(unknown));
        }
        let mut indicators = 0usize;
        for unknown in &structure.event_indicators {
            indicators += self.variable(unknown.value_reference).map_or(0, |v| v.len);
        }
        self.state_count = derivatives.len();
        self.event_indicator_count = indicators;
        let view = &mut self.model_description;
        view.number_of_event_indicators = u32::try_from(indicators).ok();
        view.model_structure.outputs = outputs;
        view.model_structure.derivatives = derivatives;
        view.model_structure.initial_unknowns = initial_unknowns;
    }

    /// The view's `<Unknown>`s of one FMI 3.0 unknown: one per element, with the dependencies
    /// on every element of each variable depended on (unknown value references are dropped:
    /// the check reports them).
    fn unknowns(&self, unknown: &fmi3::Unknown) -> Vec<Unknown> {
        let Some(variable) = self.variable(unknown.value_reference) else {
            return Vec::new();
        };
        let dependencies = unknown.dependencies.as_ref().map(|dependencies| {
            let mut indices = Vec::new();
            let mut kinds = Vec::new();
            for (position, dependency) in dependencies.iter().enumerate() {
                if let Some(known) = self.variable(*dependency) {
                    for offset in 0..known.len {
                        indices.push(known.first_element + offset as u32 + 1);
                        if let Some(kind) = unknown
                            .dependencies_kind
                            .as_ref()
                            .and_then(|kinds| kinds.get(position))
                        {
                            kinds.push(kind.clone());
                        }
                    }
                }
            }
            (indices, kinds)
        });
        let has_kinds = unknown.dependencies_kind.is_some();
        (0..variable.len)
            .map(|offset| Unknown {
                index: variable.first_element + offset as u32 + 1,
                dependencies: dependencies.as_ref().map(|(indices, _)| indices.clone()),
                dependencies_kind: dependencies
                    .as_ref()
                    .filter(|(indices, kinds)| has_kinds && kinds.len() == indices.len())
                    .map(|(_, kinds)| kinds.clone()),
            })
            .collect()
    }

    /// The FMI 2.0-shaped description of the elements.
    pub fn model_description(&self) -> &ModelDescription {
        &self.model_description
    }

    /// The element behind a view value reference.
    pub fn element(&self, view_value_reference: u32) -> Option<Element> {
        self.elements.get(view_value_reference as usize).copied()
    }

    /// Every FMI 3.0 variable of the view (Clocks left out), in document order.
    pub fn variables(&self) -> &[ViewVariable] {
        &self.variables
    }

    /// The view variable with this FMI 3.0 value reference.
    pub fn variable(&self, value_reference: u32) -> Option<&ViewVariable> {
        self.by_value_reference
            .get(&value_reference)
            .and_then(|&index| self.variables.get(index))
    }

    /// The number of continuous states (elements of the `<ContinuousStateDerivative>`s).
    pub fn state_count(&self) -> usize {
        self.state_count
    }

    /// The number of event indicators (elements of the `<EventIndicator>`s).
    pub fn event_indicator_count(&self) -> usize {
        self.event_indicator_count
    }
}

/// For an Enumeration variable whose items fit 32 bits: the name of an FMI 2.0 enumeration
/// type in the view with the same items (so that values can be given by item name), added once.
fn enumeration_type(
    variable: &fmi3::Variable,
    types: &HashMap<&str, &fmi3::TypeDefinition>,
    view_types: &mut Vec<SimpleType>,
) -> Option<String> {
    if !matches!(variable.kind, Kind3::Enumeration(_)) {
        return None;
    }
    let name = variable.declared_type.as_deref()?;
    let fmi3::TypeDefinitionKind::Enumeration { items, .. } = &types.get(name)?.kind else {
        return None;
    };
    if view_types
        .iter()
        .any(|simple_type| simple_type.name == name)
    {
        return Some(name.to_owned());
    }
    let items = items
        .iter()
        .map(|item| {
            Some(EnumerationItem {
                name: item.name.clone(),
                value: i32::try_from(item.value).ok()?,
                description: item.description.clone(),
            })
        })
        .collect::<Option<Vec<_>>>()?;
    view_types.push(SimpleType {
        name: name.to_owned(),
        description: None,
        kind: SimpleTypeKind::Enumeration {
            quantity: None,
            items,
        },
    });
    Some(name.to_owned())
}

/// The `offset`-th start value of a list (one value for all elements, or one per element).
fn start_at<T: Copy>(start: &[T], offset: usize) -> Option<T> {
    match start {
        [] => None,
        [single] => Some(*single),
        many => many.get(offset).copied(),
    }
}

fn integer_start<T: Copy + TryInto<i32>>(start: &[T], offset: usize) -> Option<i32> {
    start_at(start, offset).and_then(|value| value.try_into().ok())
}

/// One element of `variable` as a scalar variable of the view.
fn scalar(
    md: &fmi3::ModelDescription,
    variable: &fmi3::Variable,
    types: &HashMap<&str, &fmi3::TypeDefinition>,
    name: String,
    value_reference: u32,
    offset: usize,
    enumeration_type: Option<&str>,
) -> ScalarVariable {
    let (causality, initial) = match variable.causality {
        Causality3::Parameter => (Causality::Parameter, variable.effective_initial()),
        Causality3::CalculatedParameter => {
            (Causality::CalculatedParameter, variable.effective_initial())
        }
        Causality3::StructuralParameter => (
            Causality::CalculatedParameter,
            Some(model_description::Initial::Calculated),
        ),
        Causality3::Input => (Causality::Input, None),
        Causality3::Output => (Causality::Output, variable.effective_initial()),
        Causality3::Local => (Causality::Local, variable.effective_initial()),
        Causality3::Independent => (Causality::Independent, None),
    };
    let declared = variable
        .declared_type
        .as_deref()
        .and_then(|name| types.get(name));
    let kind = match &variable.kind {
        Kind3::Float32(float) => {
            let type_attributes = declared.and_then(|definition| match &definition.kind {
                fmi3::TypeDefinitionKind::Float32(attributes) => Some(attributes),
                _ => None,
            });
            VariableKind::Real {
                declared_type: None,
                quantity: float.attributes.quantity.clone(),
                unit: variable.unit(md).map(str::to_owned),
                display_unit: None,
                min: float
                    .attributes
                    .min
                    .or(type_attributes.and_then(|a| a.min))
                    .map(f64::from),
                max: float
                    .attributes
                    .max
                    .or(type_attributes.and_then(|a| a.max))
                    .map(f64::from),
                nominal: float
                    .attributes
                    .nominal
                    .or(type_attributes.and_then(|a| a.nominal))
                    .map(f64::from),
                start: start_at(&float.start, offset).map(f64::from),
                derivative: None,
            }
        }
        Kind3::Float64(float) => {
            let type_attributes = declared.and_then(|definition| match &definition.kind {
                fmi3::TypeDefinitionKind::Float64(attributes) => Some(attributes),
                _ => None,
            });
            VariableKind::Real {
                declared_type: None,
                quantity: float.attributes.quantity.clone(),
                unit: variable.unit(md).map(str::to_owned),
                display_unit: None,
                min: float.attributes.min.or(type_attributes.and_then(|a| a.min)),
                max: float.attributes.max.or(type_attributes.and_then(|a| a.max)),
                nominal: float
                    .attributes
                    .nominal
                    .or(type_attributes.and_then(|a| a.nominal)),
                start: start_at(&float.start, offset),
                derivative: None,
            }
        }
        Kind3::Int8(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::UInt8(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::Int16(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::UInt16(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::Int32(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::UInt32(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::Int64(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::UInt64(integer) => integer_kind(integer_start(&integer.start, offset)),
        Kind3::Enumeration(integer) => match enumeration_type {
            Some(declared_type) => VariableKind::Enumeration {
                declared_type: declared_type.to_owned(),
                quantity: None,
                min: None,
                max: None,
                start: integer_start(&integer.start, offset),
            },
            None => integer_kind(integer_start(&integer.start, offset)),
        },
        Kind3::Boolean { start } => VariableKind::Boolean {
            declared_type: None,
            start: start_at(start, offset),
        },
        Kind3::String { start } => VariableKind::String {
            declared_type: None,
            start: match start.as_slice() {
                [] => None,
                [single] => Some(single.clone()),
                many => many.get(offset).cloned(),
            },
        },
        Kind3::Binary { start, .. } => VariableKind::String {
            declared_type: None,
            start: match start.as_slice() {
                [] => None,
                [single] => Some(hex(single)),
                many => many.get(offset).map(|bytes| hex(bytes)),
            },
        },
        // Clocks are not in the view (filtered by the caller).
        Kind3::Clock(_) => integer_kind(None),
    };
    ScalarVariable {
        name,
        value_reference,
        description: variable.description.clone(),
        causality,
        variability: match variable.effective_variability() {
            fmi3::Variability::Constant => Variability::Constant,
            fmi3::Variability::Fixed => Variability::Fixed,
            fmi3::Variability::Tunable => Variability::Tunable,
            fmi3::Variability::Discrete => Variability::Discrete,
            fmi3::Variability::Continuous => Variability::Continuous,
        },
        initial,
        can_handle_multiple_set_per_time_instant: variable.can_handle_multiple_set_per_time_instant,
        kind,
    }
}

fn integer_kind(start: Option<i32>) -> VariableKind {
    VariableKind::Integer {
        declared_type: None,
        quantity: None,
        min: None,
        max: None,
        start,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const STATE_SPACE: &str = r#"<fmiModelDescription fmiVersion="3.0" modelName="StateSpace" instantiationToken="t">
  <ModelExchange modelIdentifier="StateSpace"/>
  <CoSimulation modelIdentifier="StateSpace" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <UInt64 name="n" valueReference="2" causality="structuralParameter" variability="tunable" start="2"/>
    <Float64 name="A" valueReference="4" causality="parameter" variability="tunable" start="1 2 3 4"><Dimension valueReference="2"/><Dimension valueReference="2"/></Float64>
    <Float64 name="u" valueReference="9" causality="input" start="7"><Dimension start="2"/></Float64>
    <Float64 name="y" valueReference="10" causality="output"><Dimension valueReference="2"/></Float64>
    <Float64 name="x" valueReference="11" causality="local"><Dimension valueReference="2"/></Float64>
    <Float64 name="der(x)" valueReference="12" causality="local" derivative="11"><Dimension valueReference="2"/></Float64>
    <Int64 name="big" valueReference="13" causality="output" start="10000000000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="9 11"/>
    <Output valueReference="13"/>
    <ContinuousStateDerivative valueReference="12"/>
    <InitialUnknown valueReference="10"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn arrays_become_one_scalar_per_element_in_row_major_order() {
        let md = fmi3::ModelDescription::from_xml(STATE_SPACE).unwrap();
        let view = ScalarView::new(&md).unwrap();
        let names: Vec<&str> = view
            .model_description()
            .model_variables
            .iter()
            .map(|v| v.name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                "time",
                "n",
                "A[1,1]",
                "A[1,2]",
                "A[2,1]",
                "A[2,2]",
                "u[1]",
                "u[2]",
                "y[1]",
                "y[2]",
                "x[1]",
                "x[2]",
                "der(x)[1]",
                "der(x)[2]",
                "big"
            ]
        );
        let vd = view.model_description();
        // Value references of the view are positions; each maps back to its element.
        assert!(
            vd.model_variables
                .iter()
                .enumerate()
                .all(|(i, v)| v.value_reference as usize == i)
        );
        assert_eq!(
            view.element(5),
            Some(Element {
                variable: 2,
                offset: 3
            })
        );
        assert_eq!(view.variable(4).unwrap().len, 4);
        // Start values: one per element, or one for all.
        let start = |name: &str| vd.variable_by_name(name).unwrap().start_as_string();
        assert_eq!(start("A[2,1]").as_deref(), Some("3"));
        assert_eq!(start("u[2]").as_deref(), Some("7"));
        // A structural parameter is read-only in the view; an Int64 beyond 32 bits has no
        // start there (it cannot be an Integer value).
        assert_eq!(
            vd.variable_by_name("n").unwrap().causality,
            Causality::CalculatedParameter
        );
        assert_eq!(start("big"), None);
        // Outputs by element, depending on every element of the input and the state.
        let y1 = vd.variable_index_by_name("y[1]").unwrap();
        let unknown = vd
            .model_structure
            .outputs
            .iter()
            .find(|u| u.index == y1)
            .unwrap();
        assert_eq!(unknown.dependencies.as_deref(), Some(&[7, 8, 11, 12][..]));
        // Each derivative element names its state's element.
        assert_eq!(view.state_count(), 2);
        let derivative = |name: &str| match vd.variable_by_name(name).unwrap().kind {
            VariableKind::Real { derivative, .. } => derivative,
            _ => None,
        };
        assert_eq!(derivative("der(x)[2]"), vd.variable_index_by_name("x[2]"));
        assert_eq!(vd.model_structure.derivatives.len(), 2);
        assert_eq!(vd.model_structure.initial_unknowns.len(), 2);
    }

    #[test]
    fn sizes_that_cannot_be_allocated_are_refused() {
        let xml = STATE_SPACE.replace("start=\"2\"/>", "start=\"18446744073709551615\"/>");
        let md = fmi3::ModelDescription::from_xml(&xml).unwrap();
        let error = ScalarView::new(&md).unwrap_err();
        assert!(error.contains("more than"), "{error}");
    }
}
