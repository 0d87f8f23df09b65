//! An instance's logger: the log categories, which of them are enabled, and the host's callback
//! behind a [`LogSink`] that each front implements for its standard (FMI 2.0's variadic
//! `fmi2CallbackLogger`, FMI 3.0's `fmi3LogMessageCallback`).

use std::ffi::{CStr, CString};

use crate::call::Status;

/// The log categories this export layer declares in `<LogCategories>` (FMI 2.0.4, section 2.2.4;
/// FMI 3.0, section 2.4.5).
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

    /// The name as a C string, for the host's callback.
    pub fn c_name(self) -> &'static CStr {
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
    pub fn for_status(status: Status) -> Self {
        match status {
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Fatal => Category::StatusFatal,
            Status::Ok => Category::All,
            Status::Error => Category::StatusError,
        }
    }
}

/// Where an instance's messages go: the host's logging callback, called the way its standard
/// prescribes. Each front implements it (the only `unsafe` of logging is there).
pub trait LogSink {
    /// Passes one message to the host. `message` has no interior NUL.
    fn log(&self, instance_name: &CStr, status: Status, category: Category, message: &CStr);
}

/// An instance's logger: the host's callback (`None`: the host gave none), the instance name
/// and the enabled categories.
pub struct Logger {
    sink: Option<Box<dyn LogSink>>,
    instance_name: CString,
    enabled: [bool; CATEGORIES.len()],
}

impl Logger {
    /// Error and fatal messages are on from the start whatever `logging_on` says: a host must be
    /// able to learn why a call failed. `fmi2SetDebugLogging` can still switch them off.
    pub fn new(sink: Option<Box<dyn LogSink>>, instance_name: CString, logging_on: bool) -> Self {
        let mut enabled = [logging_on; CATEGORIES.len()];
        enabled[Category::StatusError.index()] = true;
        enabled[Category::StatusFatal.index()] = true;
        Self {
            sink,
            instance_name,
            enabled,
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    #[inline]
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
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(sink) = &self.sink else {
            return;
        };
        // An interior NUL would cut the message short; show it instead.
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        sink.log(&self.instance_name, status, category, &text);
    }
}
