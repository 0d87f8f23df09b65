//! CE150 plant (in progress).
