//! The callbacks an instance is given at `fmi2Instantiate`: the logger (a C shim formats the
//! variadic message, then [`orchestrator_log_message`] routes it here), `calloc`/`free`, no
//! `stepFinished`.
//!
//! Each instance owns one [`InstanceEnvironment`] on the heap: the callback struct the FMU may keep
//! a pointer to, and the [`LoggerContext`] that `componentEnvironment` points at. It stays at the
//! same address from `fmi2Instantiate` until after `fmi2FreeInstance` returns.

use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use fmi2_abi::{fmi2CallbackFunctions, fmi2ComponentEnvironment, fmi2Status, fmi2String};

unsafe extern "C" {
    /// `csrc/fmi2_logger.c`: formats `message` with its printf arguments and calls
    /// [`orchestrator_log_message`].
    pub(crate) fn orchestrator_fmi2_logger(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    /// `calloc`.
    fn orchestrator_fmi2_allocate_memory(nobj: usize, size: usize) -> *mut c_void;
    /// `free`.
    fn orchestrator_fmi2_free_memory(obj: *mut c_void);
}

/// The `log` target of messages an FMU logs without a usable component environment.
const FALLBACK_TARGET: &str = "fmu";

/// What an instance's logger remembers, and where its messages go.
///
/// Messages may arrive on any thread the FMU chooses (some FMUs log from worker threads), hence
/// the mutex; the hot path (one FMI call) only reads the atomic counter.
pub(crate) struct LoggerContext {
    instance_name: String,
    /// `fmu::<instance name>`: lets a `log` filter select one instance.
    log_target: String,
    /// Number of messages logged so far (the sequence number of the latest).
    messages_logged: AtomicU64,
    last: Mutex<LastMessages>,
}

#[derive(Default)]
struct LastMessages {
    /// The latest message of any status, with its sequence number.
    any: Option<(u64, String)>,
    /// The latest message with status Warning or worse, with its sequence number.
    problem: Option<(u64, String)>,
    /// How many messages had status Warning or worse, and the first of them.
    problems: u64,
    first_problem: Option<String>,
}

impl LoggerContext {
    pub(crate) fn new(instance_name: &str) -> LoggerContext {
        LoggerContext {
            instance_name: instance_name.to_owned(),
            log_target: format!("fmu::{instance_name}"),
            messages_logged: AtomicU64::new(0),
            last: Mutex::new(LastMessages::default()),
        }
    }

    /// A mark to pass to [`message_since`](Self::message_since) after a call.
    pub(crate) fn mark(&self) -> u64 {
        self.messages_logged.load(Ordering::Acquire)
    }

    /// The message that explains a failed call: the latest warning-or-worse message logged after
    /// `mark`, else the latest message of any status logged after `mark`.
    pub(crate) fn message_since(&self, mark: u64) -> Option<String> {
        let last = self
            .last
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        match (&last.problem, &last.any) {
            (Some((seq, message)), _) if *seq > mark => Some(message.clone()),
            (_, Some((seq, message))) if *seq > mark => Some(message.clone()),
            _ => None,
        }
    }

    /// The latest message of any status, if the FMU logged one.
    pub(crate) fn last_message(&self) -> Option<String> {
        let last = self
            .last
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        last.any.as_ref().map(|(_, message)| message.clone())
    }

    /// How many messages the FMU logged with status Warning or worse, and the first of them.
    pub(crate) fn problems(&self) -> (u64, Option<String>) {
        let last = self
            .last
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        (last.problems, last.first_problem.clone())
    }

    /// Routes a message of this instance to the `log` crate (target `fmu::<instance name>`) and
    /// records it, as the FMI 2.0 logger does; for the FMI 3.0 logger, whose messages come
    /// formatted (its statuses have FMI 2.0's values).
    pub(crate) fn log_message(&self, status: fmi2Status, category: &str, message: &str) {
        let level = match status {
            fmi2Status::OK | fmi2Status::Pending => log::Level::Info,
            fmi2Status::Warning => log::Level::Warn,
            _ => log::Level::Error,
        };
        log::log!(
            target: &self.log_target,
            level,
            "[{}] {category}: {message}",
            self.instance_name
        );
        self.record(status, message);
    }

    pub(crate) fn record(&self, status: fmi2Status, message: &str) {
        let mut last = self
            .last
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let seq = self.messages_logged.load(Ordering::Relaxed) + 1;
        last.any = Some((seq, message.to_owned()));
        if status >= fmi2Status::Warning {
            last.problem = Some((seq, message.to_owned()));
            last.problems += 1;
            if last.first_problem.is_none() {
                last.first_problem = Some(message.to_owned());
            }
        }
        // Published after the messages, under the lock: a reader that sees `seq` finds them.
        self.messages_logged.store(seq, Ordering::Release);
    }
}

/// The heap block an instance owns for its callbacks. Never moved while the instance exists.
pub(crate) struct InstanceEnvironment {
    pub(crate) callbacks: fmi2CallbackFunctions,
    pub(crate) logger: LoggerContext,
}

impl InstanceEnvironment {
    /// Allocates the environment and points `callbacks.componentEnvironment` at its logger
    /// context. The caller owns the returned pointer and frees it with
    /// [`free`](Self::free) (after `fmi2FreeInstance`), or leaks it.
    pub(crate) fn allocate(instance_name: &str) -> std::ptr::NonNull<InstanceEnvironment> {
        let environment = Box::new(InstanceEnvironment {
            callbacks: fmi2CallbackFunctions {
                logger: Some(orchestrator_fmi2_logger),
                allocateMemory: Some(orchestrator_fmi2_allocate_memory),
                freeMemory: Some(orchestrator_fmi2_free_memory),
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            },
            logger: LoggerContext::new(instance_name),
        });
        // A raw pointer from the start, so that moving the owner never retags the allocation
        // the FMU points into.
        let raw = std::ptr::NonNull::from(Box::leak(environment));
        // SAFETY: `raw` comes from a live Box just leaked; nobody else has a reference yet.
        unsafe {
            let logger = std::ptr::addr_of!((*raw.as_ptr()).logger);
            (*raw.as_ptr()).callbacks.componentEnvironment = logger.cast_mut().cast::<c_void>();
        }
        raw
    }

    /// Frees an environment from [`allocate`](Self::allocate).
    ///
    /// # Safety
    /// `environment` comes from `allocate`, is freed once, and no FMU will use it any more (its
    /// instance was freed, or never created).
    pub(crate) unsafe fn free(environment: std::ptr::NonNull<InstanceEnvironment>) {
        // SAFETY: per the contract, this is the Box leaked in `allocate`, no longer shared.
        drop(unsafe { Box::from_raw(environment.as_ptr()) });
    }
}

/// Reads a C string the FMU passed, leniently (NULL: empty; invalid UTF-8: replaced).
///
/// # Safety
/// `text` is NULL or a NUL-terminated string valid for the duration of the call.
unsafe fn c_text<'a>(text: *const c_char) -> std::borrow::Cow<'a, str> {
    if text.is_null() {
        std::borrow::Cow::Borrowed("")
    } else {
        // SAFETY: per the contract.
        unsafe { CStr::from_ptr(text) }.to_string_lossy()
    }
}

/// Receives every message an FMU logs, formatted by the C shim.
///
/// Routes it to the `log` crate (target `fmu::<instance name>`; `info` for fmi2OK and
/// fmi2Pending, `warn` for fmi2Warning, `error` for Discard, Error, Fatal and unknown statuses),
/// formatted `[instance] category: message`, and remembers it in the instance's
/// [`LoggerContext`] so that a failed call can quote it. Never unwinds into C.
///
/// # Safety
/// `component_environment` is NULL or the `componentEnvironment` given to the FMU at
/// `fmi2Instantiate` (a live [`LoggerContext`]); the strings are NULL or NUL-terminated and valid
/// for the duration of the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn orchestrator_log_message(
    component_environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let route = AssertUnwindSafe(|| {
        let context = component_environment.cast::<LoggerContext>().cast_const();
        // SAFETY: per the contract, NULL or a live LoggerContext, only ever shared (interior
        // mutability through Mutex and atomics).
        let context: Option<&LoggerContext> = unsafe { context.as_ref() };
        // SAFETY: per the contract, the strings are NULL or valid NUL-terminated strings.
        let (name, category, message) =
            unsafe { (c_text(instance_name), c_text(category), c_text(message)) };
        let name: &str = match (&*name, context) {
            ("", Some(context)) => &context.instance_name,
            (name, _) => name,
        };
        let level = match status {
            fmi2Status::OK | fmi2Status::Pending => log::Level::Info,
            fmi2Status::Warning => log::Level::Warn,
            _ => log::Level::Error,
        };
        let target = context.map_or(FALLBACK_TARGET, |context| &context.log_target);
        log::log!(target: target, level, "[{name}] {category}: {message}");
        if let Some(context) = context {
            context.record(status, &message);
        }
    });
    // A panic (e.g. in the application's logger) must not unwind through the FMU's C frames; the
    // message is lost, which is the lesser harm.
    let _ = catch_unwind(route);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::c_int;

    /// Calls the C shim the way an FMU does, with printf arguments.
    fn context_with_message(
        format: &CStr,
        call: impl FnOnce(*mut c_void, *const c_char),
    ) -> String {
        let environment = InstanceEnvironment::allocate("shim-test");
        // SAFETY: `environment` is live until freed below.
        let env_ptr = unsafe { (*environment.as_ptr()).callbacks.componentEnvironment };
        call(env_ptr, format.as_ptr());
        // SAFETY: as above.
        let message = unsafe { (*environment.as_ptr()).logger.last_message() };
        // SAFETY: allocated above, freed once, no FMU holds it.
        unsafe { InstanceEnvironment::free(environment) };
        message.unwrap_or_default()
    }

    #[test]
    fn the_shim_formats_strings_integers_and_floats() {
        let message = context_with_message(c"%s has %d states, h=%g, pi~%.3f, %%", |env, fmt| {
            // SAFETY: a valid environment, valid NUL-terminated strings, and printf arguments that
            // match the format.
            unsafe {
                orchestrator_fmi2_logger(
                    env,
                    c"inst".as_ptr(),
                    fmi2Status::OK,
                    c"logAll".as_ptr(),
                    fmt,
                    c"plant".as_ptr(),
                    4 as c_int,
                    0.001f64,
                    std::f64::consts::PI,
                )
            }
        });
        assert_eq!(message, "plant has 4 states, h=0.001, pi~3.142, %");
    }

    #[test]
    fn the_shim_grows_its_buffer_for_long_messages_without_truncating() {
        let long: String = (0..5000)
            .map(|i| char::from(b'a' + (i % 26) as u8))
            .collect();
        let long_c = std::ffi::CString::new(long.clone()).unwrap();
        let message = context_with_message(c"<%s|%d>", |env, fmt| {
            // SAFETY: as in the test above.
            unsafe {
                orchestrator_fmi2_logger(
                    env,
                    c"inst".as_ptr(),
                    fmi2Status::Error,
                    c"logStatusError".as_ptr(),
                    fmt,
                    long_c.as_ptr(),
                    -17 as c_int,
                )
            }
        });
        assert_eq!(message.len(), 5000 + 6);
        assert_eq!(message, format!("<{long}|-17>"));
    }

    #[test]
    fn a_message_of_exactly_the_stack_buffer_size_is_complete() {
        // 1023 characters fit the 1024-byte stack buffer with its NUL; 1024 need the heap.
        for length in [1023usize, 1024, 1025] {
            let text = "x".repeat(length);
            let text_c = std::ffi::CString::new(text.clone()).unwrap();
            let message = context_with_message(c"%s", |env, fmt| {
                // SAFETY: as in the tests above.
                unsafe {
                    orchestrator_fmi2_logger(
                        env,
                        std::ptr::null(),
                        fmi2Status::Warning,
                        std::ptr::null(),
                        fmt,
                        text_c.as_ptr(),
                    )
                }
            });
            assert_eq!(message, text, "length {length}");
        }
    }

    #[test]
    fn a_null_message_and_a_null_environment_are_survived() {
        let message = context_with_message(c"unused", |env, _| {
            // SAFETY: NULL strings are allowed by the shim and by orchestrator_log_message.
            unsafe {
                orchestrator_fmi2_logger(
                    env,
                    std::ptr::null(),
                    fmi2Status::OK,
                    std::ptr::null(),
                    std::ptr::null(),
                )
            }
        });
        assert_eq!(message, "(the FMU logged a NULL message)");
        // No context at all: routed to the fallback target only, nothing to remember, no crash.
        // SAFETY: NULL environment and valid strings.
        unsafe {
            orchestrator_fmi2_logger(
                std::ptr::null_mut(),
                c"orphan".as_ptr(),
                fmi2Status::Fatal,
                c"cat".as_ptr(),
                c"%s".as_ptr(),
                c"no environment".as_ptr(),
            )
        };
    }

    #[test]
    fn the_failure_message_prefers_the_latest_problem_logged_during_the_call() {
        let context = LoggerContext::new("probe");
        context.record(fmi2Status::Error, "old error");
        let mark = context.mark();
        assert_eq!(context.message_since(mark), None);
        context.record(fmi2Status::OK, "info before");
        assert_eq!(context.message_since(mark).as_deref(), Some("info before"));
        context.record(fmi2Status::Warning, "the warning");
        context.record(fmi2Status::OK, "info after");
        assert_eq!(context.message_since(mark).as_deref(), Some("the warning"));
        assert_eq!(context.last_message().as_deref(), Some("info after"));
    }
}
