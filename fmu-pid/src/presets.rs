//! Named sets of start values for the PID FMU, like the FISC's:
//!
//! - `paper`: outputs limited to `[-1, 1]` on both axes (the FMU's defaults; listed explicitly,
//!   so that applying `paper` after another preset restores them);
//! - `robust`: `u2_min = -0.4455`, which keeps the tail rotor above the turning point
//!   `-b2/(2 a2)` of its torque curve, below which it loses authority.
//!
//! Neither sets the gains: they keep their Ziegler-Nichols defaults ([`crate::gains`], from the
//! plant FMU's linearization). Every PID parameter is a Real, so a preset
//! value is a plain `f64`.
//!
//! The same sets ship as SSP 1.0 parameter-value files `resources/paper.ssv` and
//! `resources/robust.ssv` in the FMU (a test keeps both forms equal).

/// A named set of `(variable name, start value)` pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// The name a user selects it by, also the `.ssv` file's base name.
    pub name: &'static str,
    /// One sentence on what it sets and why.
    pub description: &'static str,
    /// `(FMU variable name, start value)`, in the `.ssv` file's order.
    pub values: &'static [(&'static str, f64)],
}

/// Every preset, the default (`paper`) first.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper",
        description: "The FMU defaults: Ziegler-Nichols gains, outputs limited to [-1, 1].",
        values: &[
            ("u1_min", -1.0),
            ("u1_max", 1.0),
            ("u2_min", -1.0),
            ("u2_max", 1.0),
        ],
    },
    Preset {
        name: "robust",
        description: "u2_min = -0.4455 (tail rotor kept on the rising branch of its torque \
                      curve); everything else as in the paper preset.",
        values: &[("u2_min", -0.4455)],
    },
];

/// The start values of the preset called `name` (`"paper"` or `"robust"`).
pub fn preset(name: &str) -> Option<&'static [(&'static str, f64)]> {
    PRESETS
        .iter()
        .find(|preset| preset.name == name)
        .map(|preset| preset.values)
}

/// The names of every preset.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|preset| preset.name)
}
