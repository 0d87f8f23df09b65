//! Logging through the host's `fmi2CallbackLogger`, with the standard log categories.
//!
//! Messages are always passed as the argument of a `"%s"` format: the message itself may contain
//! `%`, and a host's printf must never interpret it.

use std::ffi::{CStr, CString};

use fmi2_abi::{fmi2CallbackFunctions, fmi2Status};

/// The log categories this export layer declares in `<LogCategories>` (FMI 2.0.4, section 2.2.4).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Category {
    /// Events: initialization, steps with a changed parameter, resets.
    Events,
    /// Every call that returns `fmi2Warning`.
    StatusWarning,
    /// Every call that returns `fmi2Discard`.
    StatusDiscard,
    /// Every call that returns `fmi2Error`.
    StatusError,
    /// Every call that returns `fmi2Fatal`.
    StatusFatal,
    /// Every FMI call, with its arguments (a call trace).
    All,
}

/// All categories, in declaration order.
pub const CATEGORIES: [Category; 6] = [
    Category::Events,
    Category::StatusWarning,
    Category::StatusDiscard,
    Category::StatusError,
    Category::StatusFatal,
    Category::All,
];

impl Category {
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::All => "logAll",
        }
    }

    fn c_name(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::StatusWarning => c"logStatusWarning",
            Category::StatusDiscard => c"logStatusDiscard",
            Category::StatusError => c"logStatusError",
            Category::StatusFatal => c"logStatusFatal",
            Category::All => c"logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Initialization, resets and changes of tunable parameters",
            Category::StatusWarning => "Calls that return fmi2Warning",
            Category::StatusDiscard => "Calls that return fmi2Discard, with the reason",
            Category::StatusError => "Calls that return fmi2Error, with the reason",
            Category::StatusFatal => "Calls that return fmi2Fatal, with the reason",
            Category::All => "Every FMI call with its arguments",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        CATEGORIES.iter().copied().find(|c| c.name() == name)
    }

    fn index(self) -> usize {
        self as usize
    }

    /// The category a call's status is reported under.
    pub fn for_status(status: fmi2Status) -> Self {
        match status {
            fmi2Status::Warning => Category::StatusWarning,
            fmi2Status::Discard => Category::StatusDiscard,
            fmi2Status::Fatal => Category::StatusFatal,
            fmi2Status::OK => Category::All,
            _ => Category::StatusError,
        }
    }
}

/// An instance's logger: the host's callbacks (copied at instantiation: the pointer the host
/// passed is only valid during `fmi2Instantiate`), the instance name and the enabled categories.
pub struct Logger {
    callbacks: fmi2CallbackFunctions,
    instance_name: CString,
    enabled: [bool; CATEGORIES.len()],
}

impl Logger {
    /// Error and fatal messages are on from the start whatever `logging_on` says: a host must be
    /// able to learn why a call failed. `fmi2SetDebugLogging` can still switch them off.
    pub fn new(callbacks: fmi2CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
        let mut enabled = [logging_on; CATEGORIES.len()];
        enabled[Category::StatusError.index()] = true;
        enabled[Category::StatusFatal.index()] = true;
        Self {
            callbacks,
            instance_name,
            enabled,
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled[category.index()]
    }

    /// `fmi2SetDebugLogging`: with no categories, switches all of them; else the named ones.
    pub fn set_categories(&mut self, on: bool, categories: &[Category]) {
        if categories.is_empty() {
            self.enabled = [on; CATEGORIES.len()];
        } else {
            for c in categories {
                self.enabled[c.index()] = on;
            }
        }
    }

    /// Sends `message` to the host if `category` is enabled and the host gave a logger.
    pub fn log(&self, status: fmi2Status, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        // An interior NUL would cut the message short; show it instead.
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        // SAFETY: `logger` is the host's fmi2CallbackLogger, copied at instantiation; every
        // pointer passed is a valid NUL-terminated string that outlives the call, and the
        // message travels as the argument of a "%s" format, so the host's printf reads exactly
        // one `char*` argument.
        unsafe {
            logger(
                self.callbacks.componentEnvironment,
                self.instance_name.as_ptr(),
                status,
                category.c_name().as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}
