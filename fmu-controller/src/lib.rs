//! FISC controller (in progress).
