//! FISC FMU shared library (in progress).
