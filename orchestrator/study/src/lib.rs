//! The paper's experiments on the bundled CE150 + FISC system: the scenarios (design note
//! section 8), the metrics (section 9) and the figure.
pub mod metrics;
pub mod plot;
pub mod scenarios;
