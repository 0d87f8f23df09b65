//! The batches the study's master passes to each of our FMUs per communication step: every
//! input it sets in one `fmi2SetReal` (with values that keep the model in its working range)
//! and every output it records in one `fmi2GetReal`. Shared by the per-call benches
//! (`benches/fmi_calls.rs`) and the instruction counter (`examples/call_costs.rs`).

/// The CE150's inputs (the controller's `u1`, `u2` and the two disturbances).
pub const CE150_INPUTS: &[(&str, f64)] =
    &[("u1", 0.45), ("u2", -0.17), ("d_psi", 0.0), ("d_phi", 0.0)];

/// The CE150's outputs.
pub const CE150_OUTPUTS: &[&str] = &[
    "x[1]", "x[2]", "x[3]", "x[4]", "x[5]", "x[6]", "x[7]", "x[8]", "x[9]", "psi", "phi",
];

/// A controller's inputs (FISC and PID): the measured state and the six references.
pub const CONTROLLER_INPUTS: &[(&str, f64)] = &[
    ("x[1]", 0.1),
    ("x[2]", 0.0),
    ("x[3]", 0.2),
    ("x[4]", 0.2),
    ("x[5]", 0.1),
    ("x[6]", 0.0),
    ("x[7]", -0.1),
    ("x[8]", -0.1),
    ("x[9]", 0.0),
    ("psi_ref", 0.5),
    ("dpsi_ref", 0.0),
    ("ddpsi_ref", 0.0),
    ("phi_ref", 0.5),
    ("dphi_ref", 0.0),
    ("ddphi_ref", 0.0),
];

/// The FISC's outputs.
pub const FISC_OUTPUTS: &[&str] = &[
    "u1", "u2", "sigma_h", "sigma_v", "ufs_h", "ufs_v", "a_h21", "a_h22", "a_h23", "a_v22",
    "a_v23", "a_v25", "a_v55",
];

/// The PID's outputs.
pub const PID_OUTPUTS: &[&str] = &[
    "u1",
    "u2",
    "e_psi",
    "e_phi",
    "u1_raw",
    "u2_raw",
    "int_e_psi",
    "int_e_phi",
];
