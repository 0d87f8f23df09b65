//! Named sets of start values for the FISC FMU (docs/model.md section 5).
//!
//! - `paper`: the values of the paper's Section 5, which are also the FMU's defaults (listed
//!   explicitly, so that applying `paper` after another preset restores them).
//! - `robust`: `W_h = W_v = 2` (above the sufficient condition `K >= |alpha1 (dF + d)|`, about
//!   1.3 for HS and 1.5-1.7 for VS near psi = 0.5) and `u2_min = -0.4455` (keeps the tail rotor
//!   above the turning point `-b2/(2 a2)` of its torque curve, where it would lose authority).
//!
//! - `tuned`: what `orchestrator tune tuning/fisc-tuned.toml` found from `robust` (the .ssv is
//!   its output, copied unchanged; docs/model.md section 5.10).
//!
//! The same sets ship as SSP 1.0 parameter-value files `resources/paper.ssv`,
//! `resources/robust.ssv` and `resources/tuned.ssv` in the FMU (a test keeps both forms equal).

/// A start value, typed as the FMI variable it is for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PresetValue {
    /// For a Real variable (`fmi2SetReal`).
    Real(f64),
    /// For an Integer or Enumeration variable (`fmi2SetInteger`).
    Integer(i32),
    /// For a Boolean variable (`fmi2SetBoolean`).
    Boolean(bool),
}

/// A named set of `(variable name, start value)` pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// The name a user selects it by (`--preset robust`), also the `.ssv` file's base name.
    pub name: &'static str,
    /// One sentence on what it sets and why.
    pub description: &'static str,
    /// `(FMU variable name, start value)`, in the `.ssv` file's order.
    pub values: &'static [(&'static str, PresetValue)],
}

/// Every preset, the default (`paper`) first.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper",
        description: "The paper's Section 5 values (the FMU defaults): W = 1, Phi = 0.09 on \
                      both axes, outputs limited to [-1, 1].",
        values: &[
            ("W_h", PresetValue::Real(1.0)),
            ("Phi_h", PresetValue::Real(0.09)),
            ("W_v", PresetValue::Real(1.0)),
            ("Phi_v", PresetValue::Real(0.09)),
            ("u1_min", PresetValue::Real(-1.0)),
            ("u1_max", PresetValue::Real(1.0)),
            ("u2_min", PresetValue::Real(-1.0)),
            ("u2_max", PresetValue::Real(1.0)),
        ],
    },
    Preset {
        name: "robust",
        description: "W = 2 on both axes (above the sufficient switching gain) and \
                      u2_min = -0.4455 (tail rotor kept on the rising branch of its torque \
                      curve); everything else as in the paper preset.",
        values: &[
            ("W_h", PresetValue::Real(2.0)),
            ("W_v", PresetValue::Real(2.0)),
            ("u2_min", PresetValue::Real(-0.4455)),
        ],
    },
    Preset {
        name: "tuned",
        description: "Found by `orchestrator tune tuning/fisc-tuned.toml` from the robust preset: \
                      the switching gains, boundary layers, u2_min and the integral weights on \
                      the angle errors for the least IAE over the five scenarios, every \
                      scenario kept, IAE at most and TV(u)/s at most twice the paper preset's \
                      where it does not diverge (docs/model.md section 5.10).",
        values: &[
            ("W_h", PresetValue::Real(2.68389770497962)),
            ("W_v", PresetValue::Real(1.5616034252965603)),
            ("u2_min", PresetValue::Real(-0.6131879410305776)),
            ("Phi_h", PresetValue::Real(0.11804635085112075)),
            ("Phi_v", PresetValue::Real(0.02)),
            ("alpha2_h[1]", PresetValue::Real(1.544509848431878)),
            ("alpha2_v[1]", PresetValue::Real(0.9450771204709125)),
        ],
    },
];

/// The start values of the preset called `name` (`"paper"`, `"robust"` or `"tuned"`).
pub fn preset(name: &str) -> Option<&'static [(&'static str, PresetValue)]> {
    PRESETS
        .iter()
        .find(|preset| preset.name == name)
        .map(|preset| preset.values)
}

/// The names of every preset.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|preset| preset.name)
}
