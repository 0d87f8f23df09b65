//! The FMI 3.0 logger: unlike FMI 2.0's it is not variadic (the FMU formats the message), so it
//! is a Rust function, routed to the same [`LoggerContext`] as FMI 2.0's messages.

use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::NonNull;

use fmi2_abi::fmi2Status;
use fmi3_abi::{fmi3InstanceEnvironment, fmi3Status, fmi3String};

use crate::callbacks::LoggerContext;

/// What an FMI 3.0 instance's `instanceEnvironment` points at.
pub(crate) struct Environment3 {
    pub(crate) logger: LoggerContext,
}

impl Environment3 {
    /// A new environment, leaked: freed by [`Environment3::free`] after `fmi3FreeInstance`.
    pub(crate) fn allocate(instance_name: &str) -> NonNull<Environment3> {
        NonNull::from(Box::leak(Box::new(Environment3 {
            logger: LoggerContext::new(instance_name),
        })))
    }

    /// # Safety
    /// `environment` came from [`Environment3::allocate`], is freed once, and no FMU instance
    /// that could still log into it exists.
    pub(crate) unsafe fn free(environment: NonNull<Environment3>) {
        // SAFETY: the caller guarantees the pointer is from `allocate` and freed once.
        drop(unsafe { Box::from_raw(environment.as_ptr()) });
    }
}

/// Text of a C string the FMU passed, or "" for NULL.
///
/// # Safety
/// A non-NULL `text` must be NUL-terminated and valid for the call.
unsafe fn c_text<'a>(text: *const c_char) -> std::borrow::Cow<'a, str> {
    if text.is_null() {
        std::borrow::Cow::Borrowed("")
    } else {
        // SAFETY: the caller guarantees a NUL-terminated string valid for the call.
        unsafe { std::ffi::CStr::from_ptr(text) }.to_string_lossy()
    }
}

/// `fmi3LogMessageCallback`: never unwinds into the FMU; a NULL or foreign environment is
/// survived (the message goes to the `fmu` log target only if the environment is ours).
///
/// # Safety
/// `instance_environment` is NULL or the [`Environment3`] given at instantiation; the strings
/// are NULL or NUL-terminated.
pub(crate) unsafe extern "C" fn log_message(
    instance_environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let route = AssertUnwindSafe(|| {
        let environment = instance_environment.cast::<Environment3>().cast_const();
        // SAFETY: the environment is ours (given at instantiation) and lives until after
        // fmi3FreeInstance; NULL is handled by `as_ref`.
        let Some(environment) = (unsafe { environment.as_ref() }) else {
            return;
        };
        // SAFETY: the FMU passes NUL-terminated strings (or NULL).
        let (category, message) = unsafe { (c_text(category), c_text(message)) };
        // FMI 3.0's statuses have the values of FMI 2.0's (OK 0 ... Fatal 4).
        environment
            .logger
            .log_message(fmi2Status(status.0), &category, &message);
    });
    let _ = catch_unwind(route);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_recorded_and_null_pointers_survived() {
        let environment = Environment3::allocate("logger-test");
        // SAFETY: the environment is live; the strings are static and NUL-terminated.
        unsafe {
            log_message(
                environment.as_ptr().cast(),
                fmi3Status::Warning,
                c"logEvents".as_ptr(),
                c"step too large".as_ptr(),
            );
            log_message(
                std::ptr::null_mut(),
                fmi3Status::OK,
                std::ptr::null(),
                std::ptr::null(),
            );
            log_message(
                environment.as_ptr().cast(),
                fmi3Status::OK,
                std::ptr::null(),
                std::ptr::null(),
            );
        }
        // SAFETY: live until freed below.
        let logger = unsafe { &(*environment.as_ptr()).logger };
        assert_eq!(logger.problems(), (1, Some("step too large".to_owned())));
        assert_eq!(logger.last_message().as_deref(), Some(""));
        // SAFETY: allocated above, freed once, no instance uses it.
        unsafe { Environment3::free(environment) };
    }
}
