//! Issue 15: FISC.so's first instantiation allocated two blocks (its declaration, built lazily
//! into a process-wide `OnceLock` and leaked: 4,130 and 18,531 bytes with their contents) that
//! nothing freed before `dlclose`; valgrind showed them "definitely lost". The declarations are
//! statics now. This binary has one test, so that it is the first to touch each model in the
//! process: the declaration allocates nothing, and the first instance of each FMU, through a
//! few calls and `fmi2FreeInstance`, leaves no byte allocated.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_conformance::allocations::{CountingAllocator, first_instance_leaves};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn the_first_instance_of_each_fmu_leaves_nothing_allocated() {
    let leaves = [
        (
            "CE150",
            first_instance_leaves::<fmu_plant::Ce150Fmu>("u1", "x[1]").unwrap(),
        ),
        (
            "FISC",
            first_instance_leaves::<fmu_controller::FiscFmu>("x[1]", "u1").unwrap(),
        ),
        (
            "PID",
            first_instance_leaves::<fmu_pid::PidFmu>("x[1]", "u1").unwrap(),
        ),
    ];
    for (name, [declaration, instance]) in leaves {
        assert_eq!(
            declaration, 0,
            "{name}: the declaration allocated {declaration} bytes"
        );
        assert_eq!(
            instance, 0,
            "{name}: the first instance left {instance} bytes allocated"
        );
    }
}
