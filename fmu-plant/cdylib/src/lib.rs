//! CE150 FMU shared library (in progress).
