//! Model descriptions built in code, for the system and master tests (no FMU needed).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

use model_description::{
    Causality, EnumerationItem, Initial, ModelDescription, ModelStructure, ScalarVariable,
    SimpleType, SimpleTypeKind, Unknown, Variability, VariableKind,
};

/// A variable builder: `var("u1", 1).input().real(0.0)`.
pub fn var(name: &str, value_reference: u32) -> ScalarVariable {
    ScalarVariable {
        name: name.to_string(),
        value_reference,
        description: None,
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            quantity: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            nominal: None,
            start: None,
            derivative: None,
        },
    }
}

pub trait VarExt {
    fn input(self) -> Self;
    fn output(self) -> Self;
    fn parameter(self) -> Self;
    fn exact(self) -> Self;
    fn real(self, start: f64) -> Self;
    fn integer(self, start: i32) -> Self;
    fn boolean(self, start: bool) -> Self;
    fn string(self, start: &str) -> Self;
    fn enumeration(self, declared_type: &str, start: i32) -> Self;
    fn no_start(self) -> Self;
}

impl VarExt for ScalarVariable {
    fn input(mut self) -> Self {
        self.causality = Causality::Input;
        self
    }
    fn output(mut self) -> Self {
        self.causality = Causality::Output;
        self
    }
    fn parameter(mut self) -> Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Exact);
        self
    }
    fn exact(mut self) -> Self {
        self.initial = Some(Initial::Exact);
        self
    }
    fn real(mut self, start: f64) -> Self {
        if let VariableKind::Real { start: s, .. } = &mut self.kind {
            *s = Some(start);
        } else {
            self.kind = var("", 0).real(start).kind;
        }
        self
    }
    fn integer(mut self, start: i32) -> Self {
        self.variability = Variability::Discrete;
        self.kind = VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: None,
            max: None,
            start: Some(start),
        };
        self
    }
    fn boolean(mut self, start: bool) -> Self {
        self.variability = Variability::Discrete;
        self.kind = VariableKind::Boolean {
            declared_type: None,
            start: Some(start),
        };
        self
    }
    fn string(mut self, start: &str) -> Self {
        self.variability = Variability::Discrete;
        self.kind = VariableKind::String {
            declared_type: None,
            start: Some(start.to_string()),
        };
        self
    }
    fn enumeration(mut self, declared_type: &str, start: i32) -> Self {
        self.variability = Variability::Discrete;
        self.kind = VariableKind::Enumeration {
            declared_type: declared_type.to_string(),
            quantity: None,
            min: None,
            max: None,
            start: Some(start),
        };
        self
    }
    fn no_start(mut self) -> Self {
        match &mut self.kind {
            VariableKind::Real { start, .. } => *start = None,
            VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
                *start = None
            }
            VariableKind::Boolean { start, .. } => *start = None,
            VariableKind::String { start, .. } => *start = None,
        }
        self
    }
}

/// A model description from variables; `dependencies[i]` = (output name, inputs it depends on,
/// `None` for "all knowns"). Outputs not listed get `dependencies=""`.
pub fn model(
    name: &str,
    variables: Vec<ScalarVariable>,
    dependencies: &[(&str, Option<&[&str]>)],
) -> ModelDescription {
    let index_of = |n: &str| {
        variables
            .iter()
            .position(|v| v.name == n)
            .map(|i| i as u32 + 1)
            .unwrap_or_else(|| panic!("no variable {n}"))
    };
    let mut outputs = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        if v.causality != Causality::Output {
            continue;
        }
        let listed = dependencies.iter().find(|(n, _)| *n == v.name);
        let deps = match listed {
            Some((_, None)) => None,
            Some((_, Some(list))) => Some(list.iter().map(|n| index_of(n)).collect()),
            None => Some(Vec::new()),
        };
        outputs.push(Unknown {
            index: i as u32 + 1,
            dependencies: deps,
            dependencies_kind: None,
        });
    }
    ModelDescription {
        fmi_version: "2.0".to_string(),
        model_name: name.to_string(),
        guid: format!("{{{name}}}"),
        model_variables: variables,
        model_structure: ModelStructure {
            outputs,
            ..ModelStructure::default()
        },
        ..ModelDescription::default()
    }
}

/// The CE150 plant's interface (docs/model.md section 7): inputs u1, u2, d_psi, d_phi; outputs
/// x[1]..x[9] (initial exact), psi, phi, all without feedthrough; a few parameters.
pub fn ce150() -> ModelDescription {
    let mut vars = vec![
        var("u1", 1).input().real(0.0),
        var("u2", 2).input().real(0.0),
        var("d_psi", 3).input().real(0.0),
        var("d_phi", 4).input().real(0.0),
    ];
    for i in 1..=9 {
        vars.push(var(&format!("x[{i}]"), 10 + i).output().exact().real(0.0));
    }
    vars.push(var("psi", 20).output().real(0.0));
    vars.push(var("phi", 21).output().real(0.0));
    vars.push(var("tau_g", 30).parameter().real(0.0383));
    vars.push(var("T1", 31).parameter().real(0.1));
    vars.push(var("max_step", 32).parameter().real(0.001));
    model("CE150", vars, &[])
}

/// The FISC controller's interface: inputs x[1]..x[9] and the references; outputs u1, u2 (direct
/// feedthrough from all inputs), sigma_h; parameters W_h, switching (enumeration), adapt.
pub fn fisc() -> ModelDescription {
    let mut vars = Vec::new();
    for i in 1..=9 {
        vars.push(var(&format!("x[{i}]"), i).input().real(0.0));
    }
    for (k, name) in [
        "psi_ref",
        "dpsi_ref",
        "ddpsi_ref",
        "phi_ref",
        "dphi_ref",
        "ddphi_ref",
    ]
    .iter()
    .enumerate()
    {
        vars.push(var(name, 20 + k as u32).input().real(0.0));
    }
    vars.push(var("u1", 40).output().real(0.0));
    vars.push(var("u2", 41).output().real(0.0));
    vars.push(var("sigma_h", 42).output().real(0.0));
    vars.push(var("W_h", 50).parameter().real(1.0));
    vars.push(var("switching", 51).parameter().enumeration("Switching", 1));
    vars.push(var("adapt", 52).parameter().boolean(true));
    vars.push(var("label", 53).parameter().string("paper"));
    let mut md = model(
        "FISC",
        vars,
        &[("u1", None), ("u2", None), ("sigma_h", None)],
    );
    md.type_definitions.push(SimpleType {
        name: "Switching".to_string(),
        description: None,
        kind: SimpleTypeKind::Enumeration {
            quantity: None,
            items: ["takagi_sugeno", "mamdani", "sign"]
                .iter()
                .enumerate()
                .map(|(i, n)| EnumerationItem {
                    name: n.to_string(),
                    value: i as i32 + 1,
                    description: None,
                })
                .collect(),
        },
    });
    md
}

/// The line (1-based) of the first occurrence of `needle` in `text`.
pub fn line_of(text: &str, needle: &str) -> usize {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("'{needle}' not in the text"));
    text[..offset].matches('\n').count() + 1
}

/// A fresh temporary directory.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}
