//! The Model Exchange calls of FMI 2.0 and FMI 3.0 have the same shapes: a time, a vector of
//! states in, a vector out (states, derivatives, event indicators, nominals). [`CallSite`] is
//! what an instance of either standard ([`Instance`](crate::Instance),
//! [`Instance3`](crate::fmi3::Instance3)) provides for one call (the checks before it, the
//! status after it, the call trace); the functions here are the one body of each shape, so a
//! wrapper is its function and the names its trace shows.

use std::ffi::c_void;

use fmi2_abi::fmi2Status;

use crate::error::FmiError;
use crate::trace::CallTrace;

/// One instance of either standard, as a Model Exchange call needs it.
pub(crate) trait CallSite {
    /// `fmi2Status` or `fmi3Status`.
    type Status: Copy;
    /// Before the call: refuses after a fatal status; returns the logger's mark.
    fn begin(&mut self, function: &'static str) -> Result<u64, FmiError>;
    /// After the call: the status as a `Result`, with what the FMU logged since `mark`.
    fn finish(
        &mut self,
        function: &'static str,
        status: Self::Status,
        mark: u64,
    ) -> Result<(), FmiError>;
    /// The `fmi2Component` / `fmi3Instance`.
    fn handle(&self) -> *mut c_void;
    /// The instance name and its call trace, if one is on.
    fn tracing(&self) -> (&str, Option<&CallTrace>);
    /// The status as the trace names it (both standards' statuses have the same values).
    fn traced(status: Self::Status) -> fmi2Status;
}

/// The names a vector call's trace shows: the function, its values, its count.
pub(crate) struct VectorCall {
    pub(crate) function: &'static str,
    pub(crate) values: &'static str,
    pub(crate) count: &'static str,
}

fn trace_vector<I: CallSite>(instance: &I, call: &VectorCall, values: &[f64], status: I::Status) {
    if let (name, Some(trace)) = instance.tracing() {
        let mut line = trace.line(call.function, Some(instance.handle()));
        line.reals(call.values, values)
            .integer(call.count, values.len());
        trace.emit(name, line.status(I::traced(status)));
    }
}

/// `pointer(instance, values, values.len())` filling `values`. No allocation.
///
/// # Safety
/// `pointer` is the function `call` names, of the library of `instance`'s live handle.
pub(crate) unsafe fn get_vector<I: CallSite>(
    instance: &mut I,
    call: &VectorCall,
    pointer: unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> I::Status,
    values: &mut [f64],
) -> Result<(), FmiError> {
    let mark = instance.begin(call.function)?;
    // SAFETY: `values` has `values.len()` writable elements for the call; the caller
    // guarantees the function and the handle.
    let status = unsafe { pointer(instance.handle(), values.as_mut_ptr(), values.len()) };
    trace_vector(instance, call, values, status);
    instance.finish(call.function, status, mark)
}

/// `pointer(instance, values, values.len())` reading `values`. No allocation.
///
/// # Safety
/// As [`get_vector`].
pub(crate) unsafe fn set_vector<I: CallSite>(
    instance: &mut I,
    call: &VectorCall,
    pointer: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> I::Status,
    values: &[f64],
) -> Result<(), FmiError> {
    let mark = instance.begin(call.function)?;
    // SAFETY: `values` is live with `values.len()` elements; the caller guarantees the
    // function and the handle.
    let status = unsafe { pointer(instance.handle(), values.as_ptr(), values.len()) };
    trace_vector(instance, call, values, status);
    instance.finish(call.function, status, mark)
}

/// `pointer(instance, time)` (`fmi2SetTime`, `fmi3SetTime`). No allocation.
///
/// # Safety
/// As [`get_vector`].
pub(crate) unsafe fn set_time<I: CallSite>(
    instance: &mut I,
    function: &'static str,
    pointer: unsafe extern "C" fn(*mut c_void, f64) -> I::Status,
    time: f64,
) -> Result<(), FmiError> {
    let mark = instance.begin(function)?;
    // SAFETY: a scalar argument; the caller guarantees the function and the handle.
    let status = unsafe { pointer(instance.handle(), time) };
    if let (name, Some(trace)) = instance.tracing() {
        let mut line = trace.line(function, Some(instance.handle()));
        line.real("time", time);
        trace.emit(name, line.status(I::traced(status)));
    }
    instance.finish(function, status, mark)
}
