//! `fmi2SetReal`, `fmi2DoStep` and `fmi2GetReal` allocate nothing, and a size argument of 2^40 is
//! refused without a large allocation (counted in process, through the export layer's C-ABI
//! functions: the code the shared library exports).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_conformance::allocations::{
    CountingAllocator, fmi3_hot_path_allocations, hot_path_allocations,
    model_exchange_hot_path_allocations, oversized_argument_allocation,
};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn the_hot_path_does_not_allocate() {
    let count = hot_path_allocations::<fmu_controller::FiscFmu>("x[1]", "u1").unwrap();
    assert_eq!(
        count, 0,
        "{count} heap allocations in 1000 set/get/doStep rounds"
    );
}

/// The refusals log a message (a few hundred bytes); nothing near the announced size is
/// allocated.
#[test]
fn size_arguments_of_2_pow_40_are_refused_before_allocating() {
    let largest = oversized_argument_allocation::<fmu_controller::FiscFmu>("u1").unwrap();
    assert!(
        largest < 64 * 1024,
        "the largest allocation while refusing was {largest} bytes"
    );
}

#[test]
fn the_model_exchange_hot_path_does_not_allocate() {
    let count =
        model_exchange_hot_path_allocations::<fmu_controller::FiscFmu>("x[1]", "u1").unwrap();
    assert_eq!(
        count, 0,
        "{count} heap allocations in 1000 right-hand-side evaluations"
    );
}

#[test]
fn the_fmi3_hot_path_does_not_allocate() {
    let count = fmi3_hot_path_allocations::<fmu_controller::FiscFmu>("x[1]", "u1").unwrap();
    assert_eq!(
        count, 0,
        "{count} heap allocations in 1000 fmi3SetFloat64/fmi3GetFloat64/fmi3DoStep rounds"
    );
}
