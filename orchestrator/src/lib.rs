//! Orchestrator (in progress).
