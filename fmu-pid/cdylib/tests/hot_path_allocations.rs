//! `fmi2SetReal`, `fmi2DoStep` and `fmi2GetReal` allocate nothing (counted in process, through
//! the export layer's C-ABI functions: the code the shared library exports).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_conformance::allocations::{
    CountingAllocator, fmi3_hot_path_allocations, hot_path_allocations,
};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn the_hot_path_does_not_allocate() {
    let count = hot_path_allocations::<fmu_pid::PidFmu>("x[1]", "u1").unwrap();
    assert_eq!(
        count, 0,
        "{count} heap allocations in 1000 set/get/doStep rounds"
    );
}

#[test]
fn the_fmi3_hot_path_does_not_allocate() {
    let count = fmi3_hot_path_allocations::<fmu_pid::PidFmu>("x[1]", "u1").unwrap();
    assert_eq!(
        count, 0,
        "{count} heap allocations in 1000 fmi3SetFloat64/fmi3GetFloat64/fmi3DoStep rounds"
    );
}
