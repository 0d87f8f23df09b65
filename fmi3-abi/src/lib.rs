//! FMI 3.0 C ABI types, written from the standard's headers `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h` (FMI 3.0.x).
//!
//! This crate holds types only, no logic. It is shared by the export layer (`fmi-export`, which
//! implements these functions) and by the orchestrator's importer (which calls them), like
//! `fmi2-abi` for FMI 2.0.
//!
//! Enumerations that cross the ABI (`fmi3Status`, `fmi3DependencyKind`, `fmi3IntervalQualifier`)
//! are `#[repr(transparent)]` newtypes over `c_int`, not Rust enums: the other side of the ABI may
//! pass any integer, and a Rust enum holding an out-of-range value is undefined behaviour. For
//! the same reason `fmi3Boolean` and `fmi3Clock` (C's `bool`, one byte on every platform FMI 3.0
//! names) are `u8`, not Rust's `bool`: a foreign `bool` holding 2 would be undefined behaviour
//! in Rust. Read them as "non-zero is true"; write [`fmi3True`] / [`fmi3False`].
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Version`.
pub const FMI3_VERSION: &std::ffi::CStr = c"3.0";

// fmi3PlatformTypes.h

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C's `bool` (see the crate documentation for why it is a `u8` here).
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
/// A NUL-terminated UTF-8 string.
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
/// Binary data; its length travels separately (`valueSizes`).
pub type fmi3Binary = *const fmi3Byte;
/// C's `bool`: [`fmi3ClockActive`] or [`fmi3ClockInactive`].
pub type fmi3Clock = u8;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;
pub const fmi3ClockActive: fmi3Clock = 1;
pub const fmi3ClockInactive: fmi3Clock = 0;

// fmi3FunctionTypes.h: enumerations

/// `fmi3Status`.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct fmi3Status(pub c_int);

impl fmi3Status {
    pub const OK: Self = Self(0);
    pub const Warning: Self = Self(1);
    pub const Discard: Self = Self(2);
    pub const Error: Self = Self(3);
    pub const Fatal: Self = Self(4);

    /// The name the standard gives this status (`fmi3OK`, ...), for logs and call traces.
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "fmi3OK",
            1 => "fmi3Warning",
            2 => "fmi3Discard",
            3 => "fmi3Error",
            4 => "fmi3Fatal",
            _ => "fmi3Status(invalid)",
        }
    }
}

/// `fmi3DependencyKind` (what `fmi3GetVariableDependencies` reports).
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct fmi3DependencyKind(pub c_int);

impl fmi3DependencyKind {
    pub const Independent: Self = Self(0);
    pub const Constant: Self = Self(1);
    pub const Fixed: Self = Self(2);
    pub const Tunable: Self = Self(3);
    pub const Discrete: Self = Self(4);
    pub const Dependent: Self = Self(5);
}

/// `fmi3IntervalQualifier` (clocks, Scheduled Execution and event mode).
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct fmi3IntervalQualifier(pub c_int);

impl fmi3IntervalQualifier {
    pub const IntervalNotYetKnown: Self = Self(0);
    pub const IntervalUnchanged: Self = Self(1);
    pub const IntervalChanged: Self = Self(2);
}

// Callbacks. Unlike FMI 2.0's logger, fmi3LogMessageCallback is not variadic: the message is
// already formatted.

/// `fmi3LogMessageCallback`.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;
/// `fmi3ClockUpdateCallback`.
pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;
/// `fmi3IntermediateUpdateCallback`.
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;
/// `fmi3LockPreemptionCallback`.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback`.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

// Function types of fmi3FunctionTypes.h (the `...TYPE` typedefs), as the importer resolves them.
// Every function is `unsafe extern "C"`: the callee trusts its pointers.

// Common functions: inquire version numbers, set debug logging, create and destroy instances.
pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi3SetDebugLoggingTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status;
pub type fmi3InstantiateModelExchangeTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance;
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance;
pub type fmi3InstantiateScheduledExecutionTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance;
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(instance: fmi3Instance);

// Enter and exit initialization mode, enter event mode, terminate and reset.
pub type fmi3EnterInitializationModeTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status;
pub type fmi3ExitInitializationModeTYPE =
    unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3EnterEventModeTYPE = unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3TerminateTYPE = unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3ResetTYPE = unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;

/// `fmi3GetFloat32TYPE` .. `fmi3GetBooleanTYPE` and `fmi3GetStringTYPE` share one shape: the
/// value references, then `nValues` values (the number of scalar elements: arrays count every
/// element).
macro_rules! getter_setter_types {
    ($($get:ident, $set:ident, $value:ty;)*) => {
        $(
            pub type $get = unsafe extern "C" fn(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut $value,
                nValues: usize,
            ) -> fmi3Status;
            pub type $set = unsafe extern "C" fn(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const $value,
                nValues: usize,
            ) -> fmi3Status;
        )*
    };
}

getter_setter_types! {
    fmi3GetFloat32TYPE, fmi3SetFloat32TYPE, fmi3Float32;
    fmi3GetFloat64TYPE, fmi3SetFloat64TYPE, fmi3Float64;
    fmi3GetInt8TYPE, fmi3SetInt8TYPE, fmi3Int8;
    fmi3GetUInt8TYPE, fmi3SetUInt8TYPE, fmi3UInt8;
    fmi3GetInt16TYPE, fmi3SetInt16TYPE, fmi3Int16;
    fmi3GetUInt16TYPE, fmi3SetUInt16TYPE, fmi3UInt16;
    fmi3GetInt32TYPE, fmi3SetInt32TYPE, fmi3Int32;
    fmi3GetUInt32TYPE, fmi3SetUInt32TYPE, fmi3UInt32;
    fmi3GetInt64TYPE, fmi3SetInt64TYPE, fmi3Int64;
    fmi3GetUInt64TYPE, fmi3SetUInt64TYPE, fmi3UInt64;
    fmi3GetBooleanTYPE, fmi3SetBooleanTYPE, fmi3Boolean;
    fmi3GetStringTYPE, fmi3SetStringTYPE, fmi3String;
}

pub type fmi3GetBinaryTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status;
pub type fmi3SetBinaryTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status;
pub type fmi3GetClockTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status;
pub type fmi3SetClockTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status;

// Variable dependencies.
pub type fmi3GetNumberOfVariableDependenciesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status;
pub type fmi3GetVariableDependenciesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status;

// FMU state.
pub type fmi3GetFMUStateTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
pub type fmi3SetFMUStateTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status;
pub type fmi3FreeFMUStateTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
pub type fmi3SerializedFMUStateSizeTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status;
pub type fmi3SerializeFMUStateTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status;
pub type fmi3DeserializeFMUStateTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status;

// Partial derivatives.
pub type fmi3GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status;
pub type fmi3GetAdjointDerivativeTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status;

// Configuration mode.
pub type fmi3EnterConfigurationModeTYPE =
    unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3ExitConfigurationModeTYPE = unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;

// Clocks.
pub type fmi3GetIntervalDecimalTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status;
pub type fmi3GetIntervalFractionTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status;
pub type fmi3GetShiftDecimalTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status;
pub type fmi3GetShiftFractionTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status;
pub type fmi3SetIntervalDecimalTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status;
pub type fmi3SetIntervalFractionTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status;
pub type fmi3SetShiftDecimalTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status;
pub type fmi3SetShiftFractionTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status;

// Discrete states (event mode).
pub type fmi3EvaluateDiscreteStatesTYPE =
    unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3UpdateDiscreteStatesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status;

// Model Exchange.
pub type fmi3EnterContinuousTimeModeTYPE =
    unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3CompletedIntegratorStepTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status;
pub type fmi3SetTimeTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
pub type fmi3SetContinuousStatesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status;
pub type fmi3GetContinuousStateDerivativesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status;
pub type fmi3GetEventIndicatorsTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status;
pub type fmi3GetContinuousStatesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status;
pub type fmi3GetNominalsOfContinuousStatesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status;
pub type fmi3GetNumberOfEventIndicatorsTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status;
pub type fmi3GetNumberOfContinuousStatesTYPE =
    unsafe extern "C" fn(instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status;

// Co-Simulation.
pub type fmi3EnterStepModeTYPE = unsafe extern "C" fn(instance: fmi3Instance) -> fmi3Status;
pub type fmi3GetOutputDerivativesTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status;
pub type fmi3DoStepTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status;

// Scheduled Execution.
pub type fmi3ActivateModelPartitionTYPE = unsafe extern "C" fn(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status;

/// The functions every FMI 3.0 FMU exports whatever its interfaces, in the order of
/// `fmi3Functions.h` (the three `fmi3Instantiate...` functions belong to their interface's
/// list).
pub const COMMON_FUNCTION_NAMES: [&str; 58] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
];

/// The functions a Model Exchange FMU exports beyond [`COMMON_FUNCTION_NAMES`], in the order of
/// `fmi3Functions.h`.
pub const MODEL_EXCHANGE_FUNCTION_NAMES: [&str; 11] = [
    "fmi3InstantiateModelExchange",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
];

/// The functions a Co-Simulation FMU exports beyond [`COMMON_FUNCTION_NAMES`], in the order of
/// `fmi3Functions.h`.
pub const CO_SIMULATION_FUNCTION_NAMES: [&str; 4] = [
    "fmi3InstantiateCoSimulation",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

/// The functions a Scheduled Execution FMU exports beyond [`COMMON_FUNCTION_NAMES`], in the
/// order of `fmi3Functions.h`.
pub const SCHEDULED_EXECUTION_FUNCTION_NAMES: [&str; 2] = [
    "fmi3InstantiateScheduledExecution",
    "fmi3ActivateModelPartition",
];

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{align_of, size_of};

    #[test]
    fn scalar_types_match_c() {
        assert_eq!(size_of::<fmi3ValueReference>(), 4);
        assert_eq!(size_of::<fmi3Float32>(), 4);
        assert_eq!(size_of::<fmi3Float64>(), 8);
        assert_eq!(size_of::<fmi3Int8>(), 1);
        assert_eq!(size_of::<fmi3UInt16>(), 2);
        assert_eq!(size_of::<fmi3Int64>(), 8);
        // C's bool is one byte wherever FMI 3.0 runs (x86_64, aarch64, i686 Linux/Windows/macOS);
        // Rust's bool has the C ABI of _Bool, so the sizes must agree.
        assert_eq!(size_of::<fmi3Boolean>(), size_of::<bool>());
        assert_eq!(align_of::<fmi3Boolean>(), align_of::<bool>());
        assert_eq!(size_of::<fmi3Clock>(), size_of::<bool>());
        assert_eq!(size_of::<fmi3Byte>(), 1);
        assert_eq!(size_of::<fmi3String>(), size_of::<*const c_void>());
        assert_eq!(size_of::<fmi3Binary>(), size_of::<*const c_void>());
    }

    #[test]
    fn enumerations_are_c_ints() {
        assert_eq!(size_of::<fmi3Status>(), size_of::<c_int>());
        assert_eq!(align_of::<fmi3Status>(), align_of::<c_int>());
        assert_eq!(size_of::<fmi3DependencyKind>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi3IntervalQualifier>(), size_of::<c_int>());
    }

    #[test]
    fn callbacks_are_nullable_function_pointers() {
        let pointer = size_of::<*const c_void>();
        assert_eq!(size_of::<fmi3LogMessageCallback>(), pointer);
        assert_eq!(size_of::<fmi3ClockUpdateCallback>(), pointer);
        assert_eq!(size_of::<fmi3IntermediateUpdateCallback>(), pointer);
        assert_eq!(size_of::<fmi3LockPreemptionCallback>(), pointer);
        assert_eq!(size_of::<fmi3UnlockPreemptionCallback>(), pointer);
        assert_eq!(size_of::<fmi3DoStepTYPE>(), pointer);
    }

    #[test]
    fn enum_values_match_the_header() {
        assert_eq!(fmi3Status::OK.0, 0);
        assert_eq!(fmi3Status::Warning.0, 1);
        assert_eq!(fmi3Status::Discard.0, 2);
        assert_eq!(fmi3Status::Error.0, 3);
        assert_eq!(fmi3Status::Fatal.0, 4);
        assert_eq!(fmi3Status(5).name(), "fmi3Status(invalid)");
        assert_eq!(fmi3Status::Discard.name(), "fmi3Discard");
        assert_eq!(fmi3DependencyKind::Independent.0, 0);
        assert_eq!(fmi3DependencyKind::Constant.0, 1);
        assert_eq!(fmi3DependencyKind::Fixed.0, 2);
        assert_eq!(fmi3DependencyKind::Tunable.0, 3);
        assert_eq!(fmi3DependencyKind::Discrete.0, 4);
        assert_eq!(fmi3DependencyKind::Dependent.0, 5);
        assert_eq!(fmi3IntervalQualifier::IntervalNotYetKnown.0, 0);
        assert_eq!(fmi3IntervalQualifier::IntervalUnchanged.0, 1);
        assert_eq!(fmi3IntervalQualifier::IntervalChanged.0, 2);
        assert_eq!((fmi3True, fmi3False), (1, 0));
        assert_eq!((fmi3ClockActive, fmi3ClockInactive), (1, 0));
        assert_eq!(FMI3_VERSION.to_bytes(), b"3.0");
    }

    #[test]
    fn function_names_are_unique_prefixed_and_complete() {
        let mut all: Vec<&str> = COMMON_FUNCTION_NAMES.to_vec();
        all.extend(MODEL_EXCHANGE_FUNCTION_NAMES);
        all.extend(CO_SIMULATION_FUNCTION_NAMES);
        all.extend(SCHEDULED_EXECUTION_FUNCTION_NAMES);
        assert!(all.iter().all(|name| name.starts_with("fmi3")));
        let count = all.len();
        all.sort_unstable();
        all.dedup();
        // fmi3Functions.h declares 75 functions.
        assert_eq!((count, all.len()), (75, 75));
        // The getters and setters come in pairs over the same 14 types.
        let getters: Vec<&str> = COMMON_FUNCTION_NAMES
            .iter()
            .filter_map(|name| name.strip_prefix("fmi3Get"))
            .filter(|rest| {
                !rest.contains("FMU") && !rest.contains("Derivative") && *rest != "Version"
            })
            .filter(|rest| !rest.starts_with("Number") && !rest.starts_with("Variable"))
            .filter(|rest| !rest.starts_with("Interval") && !rest.starts_with("Shift"))
            .collect();
        let setters: Vec<&str> = COMMON_FUNCTION_NAMES
            .iter()
            .filter_map(|name| name.strip_prefix("fmi3Set"))
            .filter(|rest| !rest.contains("FMU") && *rest != "DebugLogging")
            .filter(|rest| !rest.starts_with("Interval") && !rest.starts_with("Shift"))
            .collect();
        assert_eq!(getters.len(), 14);
        assert_eq!(getters, setters);
    }
}
