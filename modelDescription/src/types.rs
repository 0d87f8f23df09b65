//! The FMI 2.0 model description as plain Rust data (FMI 2.0.4, chapter 2.2 and 4.3).
//!
//! This is the contract between the writer (our FMUs' XML is generated from these types), the
//! reader (any tool's XML is read into them) and the semantic checks. Only what a co-simulation
//! master and a Model Exchange importer need is kept; the reader ignores everything else (vendor
//! annotations, unknown attributes, source files of `<ModelExchange>`).

/// `<fmiModelDescription>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ModelDescription {
    /// `fmiVersion`, "2.0" for every file this crate writes.
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    /// `variableNamingConvention`: "flat" (default) or "structured".
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<u32>,
    /// `<CoSimulation>`; `None` for a Model-Exchange-only FMU.
    pub co_simulation: Option<CoSimulation>,
    /// True when the file has a `<ModelExchange>` element.
    pub has_model_exchange: bool,
    /// `<ModelExchange>` with its capability flags, when the file has one. The writer writes it
    /// when `Some`; the reader sets it together with `has_model_exchange`.
    pub model_exchange: Option<ModelExchange>,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<SimpleType>,
    /// `<LogCategories>`.
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>`, in document order. The 1-based index of a variable in this list is the
    /// index that ModelStructure refers to.
    pub model_variables: Vec<ScalarVariable>,
    pub model_structure: ModelStructure,
}

/// `<CoSimulation>` capability flags (all default to false in the standard).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// `<SourceFiles><File name=.../>`, names only.
    pub source_files: Vec<String>,
}

/// `<ModelExchange>` capability flags (all default to false in the standard).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ModelExchange {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub completed_integrator_step_not_needed: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `<Unit>` of `<UnitDefinitions>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Unit {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units, with factor and offset.
///
/// FMI 2.0 section 2.2.2: `value_in_SI_base_units = factor * value_in_this_unit + offset`.
/// `Default` is the dimensionless unit with factor 1 and offset 0 (the standard's defaults, not
/// Rust's zero).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    /// Default 1.
    pub factor: f64,
    /// Default 0.
    pub offset: f64,
}

/// `<DisplayUnit>`: `display_value = factor * value + offset` (FMI 2.0 section 2.2.2).
///
/// `Default` has factor 1 and offset 0 (the standard's defaults, not Rust's zero).
#[derive(Clone, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    /// Default 1.
    pub factor: f64,
    /// Default 0.
    pub offset: f64,
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit {
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            k: 0,
            mol: 0,
            cd: 0,
            rad: 0,
            factor: 1.0,
            offset: 0.0,
        }
    }
}

impl Default for DisplayUnit {
    fn default() -> Self {
        DisplayUnit {
            name: String::new(),
            factor: 1.0,
            offset: 0.0,
        }
    }
}

/// `<SimpleType>` of `<TypeDefinitions>`.
#[derive(Clone, Debug, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: SimpleTypeKind,
}

/// The one child of a `<SimpleType>`.
#[derive(Clone, Debug, PartialEq)]
pub enum SimpleTypeKind {
    Real {
        quantity: Option<String>,
        unit: Option<String>,
        display_unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
    },
    Integer {
        quantity: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean,
    String,
    Enumeration {
        quantity: Option<String>,
        items: Vec<EnumerationItem>,
    },
}

/// `<Item>` of an `<Enumeration>` type.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: Option<String>,
}

/// `<Category>` of `<LogCategories>`.
#[derive(Clone, Debug, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// `causality` of a `<ScalarVariable>` (default `local`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

/// `variability` of a `<ScalarVariable>` (default `continuous`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

/// `initial` of a `<ScalarVariable>`; absent means the default of the causality/variability table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The type element (`<Real>`, `<Integer>`, ...) with its attributes.
    pub kind: VariableKind,
}

/// The type element of a `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
pub enum VariableKind {
    Real {
        declared_type: Option<String>,
        quantity: Option<String>,
        unit: Option<String>,
        display_unit: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
        start: Option<f64>,
        /// `derivative`: 1-based index of the state this is the derivative of (ME).
        derivative: Option<u32>,
    },
    Integer {
        declared_type: Option<String>,
        quantity: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
    Boolean {
        declared_type: Option<String>,
        start: Option<bool>,
    },
    String {
        declared_type: Option<String>,
        start: Option<String>,
    },
    Enumeration {
        declared_type: String,
        quantity: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
}

/// The four base types of the FMI 2.0 C API (Enumeration is accessed as Integer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

/// `<ModelStructure>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// `<Unknown>` of ModelStructure.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Unknown {
    /// 1-based index into `model_variables`.
    pub index: u32,
    /// `dependencies`: `None` when the attribute is absent (depends on all knowns), `Some(vec![])`
    /// for `dependencies=""` (depends on nothing), else the 1-based indices.
    pub dependencies: Option<Vec<u32>>,
    /// `dependenciesKind`, parallel to `dependencies` when present.
    pub dependencies_kind: Option<Vec<String>>,
}
