//! The one declaration of an FMU's interface: its variables (with their accessors into the model),
//! units, enumeration types, default experiment and documentation.
//!
//! Everything an FMU says about itself is derived from this table: the C ABI's value-reference
//! lookup, the settability rules, the modelDescription.xml (start values are read from a freshly
//! built model, so they cannot drift from the model's defaults), the GUID and the HTML
//! documentation.

pub use model_description::{Causality, Initial, Variability};

/// An FMU's whole interface. `M` is the model type the accessors read and write.
pub struct FmuDeclaration<M: 'static> {
    /// `modelName`.
    pub model_name: &'static str,
    /// `modelIdentifier`: the shared library's base name inside the `.fmu`.
    pub model_identifier: &'static str,
    /// One-line description (`description` attribute).
    pub description: &'static str,
    pub author: &'static str,
    /// Version of the model (not of FMI).
    pub version: &'static str,
    pub license: &'static str,
    /// `<ModelVariables>`, in this order in the XML. Value references are unique per base type.
    pub variables: &'static [Variable<M>],
    /// `<UnitDefinitions>`.
    pub units: &'static [UnitDeclaration],
    /// Enumeration `<SimpleType>`s of `<TypeDefinitions>`.
    pub enumerations: &'static [EnumerationDeclaration],
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperimentDeclaration,
    /// An HTML fragment (equations, notes) placed in `documentation/index.html` above the
    /// generated variable tables.
    pub documentation_html: &'static str,
    /// Model Exchange beside Co-Simulation, when the model has continuous states to offer;
    /// `None`: a Co-Simulation-only FMU.
    pub model_exchange: Option<ModelExchangeDeclaration>,
    /// The model implements [`Model::directional_derivative`](crate::Model::directional_derivative):
    /// `providesDirectionalDerivative="true"` for both interfaces, and the C functions answer.
    pub provides_directional_derivative: bool,
}

/// A model's continuous states, declared once. From this the layer derives the Model Exchange
/// interface: the state vector of `fmi2Get/SetContinuousStates` (through the state variables'
/// own getters and setters), one `der(NAME)` variable per state with its `derivative`
/// attribute and a value reference after every declared Real, `<ModelStructure><Derivatives>`
/// with dependencies, `numberOfEventIndicators` and the nominals. The derivatives themselves come
/// from [`Model::derivatives`](crate::Model::derivatives), the same function the model's
/// Co-Simulation step integrates, so the two interfaces cannot disagree on the physics.
pub struct ModelExchangeDeclaration {
    /// The state vector, in order.
    pub states: &'static [ContinuousState],
    /// The length of [`Model::event_indicators`](crate::Model::event_indicators)' output.
    pub number_of_event_indicators: u32,
    /// The outputs that depend on continuous states (under Model Exchange the states are knowns
    /// of `<ModelStructure><Outputs>`, beside the inputs of [`Variable::depends_on`]). An output
    /// listed nowhere here depends on no state.
    pub output_state_dependencies: &'static [OutputStateDependencies],
}

/// What one output depends on among the continuous states.
#[derive(Clone, Copy)]
pub struct OutputStateDependencies {
    /// The output variable.
    pub output: &'static str,
    /// The state variables it depends on.
    pub states: &'static [&'static str],
    /// How it depends on each of `states` (same length), or empty: no structure declared.
    pub kinds: &'static [DependencyKind],
}

/// How an unknown depends on a known: FMI's `dependenciesKind` (FMI 2.0.4, section 2.2.8). A
/// kind other than `Dependent` promises that the unknown is linear in the known with a
/// coefficient that is a constant, or changes only with fixed or tunable parameters, or in
/// event mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DependencyKind {
    /// No particular structure: `f(v)`.
    Dependent,
    /// `c * v`, `c` a constant.
    Constant,
    /// `c * v`, `c` changes only with fixed parameters.
    Fixed,
    /// `c * v`, `c` changes only with tunable parameters.
    Tunable,
    /// `c * v`, `c` changes only at events.
    Discrete,
}

impl DependencyKind {
    /// The attribute's word.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Dependent => "dependent",
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
        }
    }
}

/// One continuous state.
#[derive(Clone, Copy)]
pub struct ContinuousState {
    /// The declared Real variable that holds the state (with a getter and a setter).
    pub variable: &'static str,
    /// The variables (states and inputs) its derivative depends on.
    pub derivative_depends_on: &'static [&'static str],
    /// How the derivative depends on each of `derivative_depends_on` (same length), or empty:
    /// no structure declared (`dependenciesKind` is left out).
    pub derivative_dependencies_kind: &'static [DependencyKind],
    /// Its nominal magnitude (FMI's `nominal`; the importer scales its absolute tolerance by it).
    pub nominal: f64,
}

impl<M> FmuDeclaration<M> {
    /// The value reference of `der(states[i])`: after the largest declared Real value reference.
    pub fn derivative_value_reference(&self, i: usize) -> u32 {
        let largest = self
            .variables
            .iter()
            .filter(|v| matches!(v.value, Value::Real { .. }))
            .map(|v| v.value_reference)
            .max()
            .map_or(0, |vr| vr + 1);
        largest + i as u32
    }

    /// The number of continuous states (0 without Model Exchange).
    pub fn state_count(&self) -> usize {
        self.model_exchange.as_ref().map_or(0, |me| me.states.len())
    }

    /// The number of event indicators (0 without Model Exchange).
    pub fn event_indicator_count(&self) -> usize {
        self.model_exchange
            .as_ref()
            .map_or(0, |me| me.number_of_event_indicators as usize)
    }
}

/// One `<ScalarVariable>`.
pub struct Variable<M: 'static> {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the standard's default for this causality/variability.
    pub initial: Option<Initial>,
    /// Type, unit, bounds and the accessors.
    pub value: Value<M>,
    /// For outputs: names of the inputs this output depends on within the same communication
    /// point (direct feedthrough), written to `<ModelStructure><Outputs>` as `dependencies`.
    /// Empty: depends on no input.
    pub depends_on: &'static [&'static str],
}

// A declaration is plain data (names, numbers, function pointers): copyable for any model type,
// so that a declaration can be assembled from parts in a `const` (the FISC's internal states).
impl<M> Clone for Variable<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Variable<M> {}
impl<M> Clone for Value<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Value<M> {}

/// Type, attributes and accessors of a variable. `set` is `None` for variables nobody may set
/// (outputs with `initial="calculated"`); the export layer decides *when* a setter may be called.
pub enum Value<M: 'static> {
    Real {
        unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        min: Option<i32>,
        max: Option<i32>,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
    /// An FMI Enumeration variable: accessed through `fmi2Get/SetInteger`; `type_name` names one of
    /// the declaration's `enumerations`, and only its item values may be set.
    Enumeration {
        type_name: &'static str,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
}

impl<M> Value<M> {
    /// The FMI base type through which the C API reaches this variable.
    pub fn base_type(&self) -> model_description::BaseType {
        use model_description::BaseType;
        match self {
            Value::Real { .. } => BaseType::Real,
            Value::Integer { .. } | Value::Enumeration { .. } => BaseType::Integer,
            Value::Boolean { .. } => BaseType::Boolean,
        }
    }
}

/// A `<Unit>` with its SI base-unit exponents.
pub struct UnitDeclaration {
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad (all zero for a dimensionless unit such as MU).
    pub base: [i32; 8],
    pub factor: f64,
}

/// An Enumeration `<SimpleType>`.
pub struct EnumerationDeclaration {
    pub name: &'static str,
    pub description: &'static str,
    /// `(name, value, description)` of each item.
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// `<DefaultExperiment>`.
pub struct DefaultExperimentDeclaration {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: Option<f64>,
}
