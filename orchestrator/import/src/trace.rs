//! The optional FMI call trace (`--log-fmi-calls`): one line per FMI call, written after the call
//! returns (so that the values a getter returned are in it), in the format of one of the two
//! reference tools.
//!
//! - [`CallTraceStyle::Fmusim`] (the default), as the Reference FMUs' `fmusim --log-fmi-calls`
//!   prints (their `src/FMI2.c`): `fmi2DoStep(currentCommunicationPoint=0.001,
//!   communicationStepSize=0.001, noSetFMUStatePriorToCurrentPoint=1) -> OK`, arrays in braces
//!   `fmi2SetReal(vr={0, 1}, nvr=2, value={0.5, 0}) -> OK`, reals as C's `%.16g`, booleans as
//!   integers, strings in double quotes.
//! - [`CallTraceStyle::Fmpy`], as FMPy's `fmi_call_logger` receives it (`_log_fmi_args`): the
//!   component first (`c=0x...`), arrays in brackets, reals as Python's `repr`, strings as Python
//!   bytes (`b'text'`), statuses in capitals (`-> OK`, `-> DISCARD`), `fmi2Instantiate` ending with
//!   the instance pointer and `fmi2FreeInstance` with no result.
//!
//! Deviations from both, chosen for usefulness: pointers are the actual values passed (FMPy
//! prints the addresses of its Python objects, fmusim prints some pointer arguments twice
//! prefixed); `fmi2SetRealInputDerivatives`, `fmi2GetRealOutputDerivatives` and
//! `fmi2GetDirectionalDerivative` show their arrays (fmusim shows pointers); `fmi2GetFMUstate`,
//! `fmi2FreeFMUstate` and `fmi2DeSerializeFMUstate` show the state pointer itself. In the FMPy
//! style `startTime` is always a real (`0.0`; FMPy prints the Python value it was given). Each
//! line goes to the sink with the instance name beside it (fmusim and FMPy print one FMU and
//! leave it out).

use std::fmt::Write as _;
use std::sync::Arc;

use fmi2_abi::{fmi2Boolean, fmi2Status};

/// Which tool's call-trace format to reproduce.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CallTraceStyle {
    /// fmusim (Reference FMUs) `--log-fmi-calls`.
    #[default]
    Fmusim,
    /// FMPy's `fmi_call_logger`.
    Fmpy,
}

/// Where the lines of a call trace go: a function of (instance name, line).
pub type CallTraceSink = Arc<dyn Fn(&str, &str) + Send + Sync>;

/// An FMI call trace: a style and a sink. Cloning shares the sink.
#[derive(Clone)]
pub struct CallTrace {
    style: CallTraceStyle,
    sink: CallTraceSink,
}

impl std::fmt::Debug for CallTrace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CallTrace")
            .field("style", &self.style)
            .finish_non_exhaustive()
    }
}

impl CallTrace {
    /// A trace that calls `sink(instance_name, line)` for every FMI call.
    pub fn new(style: CallTraceStyle, sink: impl Fn(&str, &str) + Send + Sync + 'static) -> Self {
        CallTrace {
            style,
            sink: Arc::new(sink),
        }
    }

    /// A trace written to the `log` crate, target `fmi_calls`, level `info`, as
    /// `[instance] line`.
    pub fn to_log(style: CallTraceStyle) -> Self {
        Self::new(style, |instance, line| {
            log::info!(target: "fmi_calls", "[{instance}] {line}");
        })
    }

    /// The style of this trace.
    pub fn style(&self) -> CallTraceStyle {
        self.style
    }

    /// Starts the line of a call to `function`; `component` is the instance pointer (shown by the
    /// FMPy style only), `None` for functions without one.
    pub(crate) fn line(
        &self,
        function: &str,
        component: Option<*mut std::ffi::c_void>,
    ) -> TraceLine {
        let mut line = TraceLine {
            style: self.style,
            text: String::with_capacity(96),
            first: true,
        };
        line.text.push_str(function);
        line.text.push('(');
        if let (CallTraceStyle::Fmpy, Some(component)) = (self.style, component) {
            line.pointer("c", component.cast_const());
        }
        line
    }

    /// Sends a finished line to the sink.
    pub(crate) fn emit(&self, instance_name: &str, line: &str) {
        (self.sink)(instance_name, line);
    }
}

/// One line under construction.
pub(crate) struct TraceLine {
    style: CallTraceStyle,
    text: String,
    first: bool,
}

impl TraceLine {
    fn name(&mut self, name: &str) {
        if !self.first {
            self.text.push_str(", ");
        }
        self.first = false;
        self.text.push_str(name);
        self.text.push('=');
    }

    fn open(&mut self) {
        self.text.push(match self.style {
            CallTraceStyle::Fmusim => '{',
            CallTraceStyle::Fmpy => '[',
        });
    }

    fn close(&mut self) {
        self.text.push(match self.style {
            CallTraceStyle::Fmusim => '}',
            CallTraceStyle::Fmpy => ']',
        });
    }

    fn real_value(&mut self, value: f64) {
        match self.style {
            CallTraceStyle::Fmusim => push_c_g16(&mut self.text, value),
            CallTraceStyle::Fmpy => push_python_float(&mut self.text, value),
        }
    }

    fn string_value(&mut self, value: &str) {
        match self.style {
            CallTraceStyle::Fmusim => {
                self.text.push('"');
                self.text.push_str(value);
                self.text.push('"');
            }
            CallTraceStyle::Fmpy => push_python_bytes(&mut self.text, value.as_bytes()),
        }
    }

    fn list<T: Copy>(&mut self, name: &str, values: &[T], mut item: impl FnMut(&mut Self, T)) {
        self.name(name);
        self.open();
        for (i, value) in values.iter().enumerate() {
            if i > 0 {
                self.text.push_str(", ");
            }
            item(self, *value);
        }
        self.close();
    }

    /// A real argument.
    pub(crate) fn real(&mut self, name: &str, value: f64) -> &mut Self {
        self.name(name);
        self.real_value(value);
        self
    }

    /// An integer argument (including `fmi2Boolean`s and enumerations such as `fmi2StatusKind`).
    pub(crate) fn integer(&mut self, name: &str, value: impl std::fmt::Display) -> &mut Self {
        self.name(name);
        let _ = write!(self.text, "{value}");
        self
    }

    /// A flag that FMPy passes as a Python bool (`visible`, `loggingOn` of `fmi2Instantiate`).
    pub(crate) fn flag(&mut self, name: &str, value: bool) -> &mut Self {
        self.name(name);
        self.text.push_str(match (self.style, value) {
            (CallTraceStyle::Fmusim, true) => "1",
            (CallTraceStyle::Fmusim, false) => "0",
            (CallTraceStyle::Fmpy, true) => "True",
            (CallTraceStyle::Fmpy, false) => "False",
        });
        self
    }

    /// A string argument, always in double quotes (both tools quote scalar strings so).
    pub(crate) fn quoted(&mut self, name: &str, value: &str) -> &mut Self {
        self.name(name);
        self.text.push('"');
        self.text.push_str(value);
        self.text.push('"');
        self
    }

    /// A string value returned through a pointer (`fmi2GetStringStatus`): bare for fmusim, bytes
    /// for FMPy.
    pub(crate) fn returned_string(&mut self, name: &str, value: &str) -> &mut Self {
        self.name(name);
        match self.style {
            CallTraceStyle::Fmusim => self.text.push_str(value),
            CallTraceStyle::Fmpy => push_python_bytes(&mut self.text, value.as_bytes()),
        }
        self
    }

    /// A pointer argument, `0x` and hexadecimal (`0x0` for NULL).
    pub(crate) fn pointer(&mut self, name: &str, value: *const std::ffi::c_void) -> &mut Self {
        self.name(name);
        let _ = write!(self.text, "{:#x}", value as usize);
        self
    }

    /// A pointer returned through an out-argument: hexadecimal for fmusim, decimal for FMPy (it
    /// prints the value of a `byref` object).
    pub(crate) fn returned_pointer(
        &mut self,
        name: &str,
        value: *const std::ffi::c_void,
    ) -> &mut Self {
        match self.style {
            CallTraceStyle::Fmusim => self.pointer(name, value),
            CallTraceStyle::Fmpy => {
                self.name(name);
                if value.is_null() {
                    self.text.push_str("None");
                } else {
                    let _ = write!(self.text, "{}", value as usize);
                }
                self
            }
        }
    }

    /// The `fmi2CallbackFunctions` argument of `fmi2Instantiate`.
    pub(crate) fn callbacks(&mut self, callbacks: &fmi2_abi::fmi2CallbackFunctions) -> &mut Self {
        let logger = callbacks.logger.map_or(0, |f| f as usize);
        let allocate = callbacks.allocateMemory.map_or(0, |f| f as usize);
        let free = callbacks.freeMemory.map_or(0, |f| f as usize);
        let step_finished = callbacks.stepFinished.map_or(0, |f| f as usize);
        let environment = callbacks.componentEnvironment as usize;
        let (name, open, close) = match self.style {
            CallTraceStyle::Fmusim => ("functions", "{", "}"),
            CallTraceStyle::Fmpy => ("callbacks", "fmi2CallbackFunctions(", ")"),
        };
        self.name(name);
        let _ = write!(
            self.text,
            "{open}logger={logger:#x}, allocateMemory={allocate:#x}, freeMemory={free:#x}, \
             stepFinished={step_finished:#x}, componentEnvironment={environment:#x}{close}"
        );
        self
    }

    /// The `fmi2StatusKind` argument of the `fmi2Get*Status` functions (`s` in fmusim, `kind` in
    /// FMPy).
    pub(crate) fn status_kind(&mut self, kind: fmi2_abi::fmi2StatusKind) -> &mut Self {
        let name = match self.style {
            CallTraceStyle::Fmusim => "s",
            CallTraceStyle::Fmpy => "kind",
        };
        self.integer(name, kind.0)
    }

    /// The names of some arguments differ between the tools (fmusim uses the C header's, FMPy
    /// its Python wrapper's): picks the one for this style.
    pub(crate) fn named(&self, fmusim: &'static str, fmpy: &'static str) -> &'static str {
        match self.style {
            CallTraceStyle::Fmusim => fmusim,
            CallTraceStyle::Fmpy => fmpy,
        }
    }

    /// An array of value references.
    pub(crate) fn value_references(&mut self, name: &str, values: &[u32]) -> &mut Self {
        self.list(name, values, |line, value| {
            let _ = write!(line.text, "{value}");
        });
        self
    }

    /// An array of reals.
    pub(crate) fn reals(&mut self, name: &str, values: &[f64]) -> &mut Self {
        self.list(name, values, Self::real_value);
        self
    }

    /// An array of integers or `fmi2Boolean`s.
    pub(crate) fn integers(&mut self, name: &str, values: &[i32]) -> &mut Self {
        self.list(name, values, |line, value| {
            let _ = write!(line.text, "{value}");
        });
        self
    }

    /// An array of FMI 3.0 integers of any width, in decimal.
    pub(crate) fn displayed<T: Copy + std::fmt::Display>(
        &mut self,
        name: &str,
        values: &[T],
    ) -> &mut Self {
        self.list(name, values, |line, value| {
            let _ = write!(line.text, "{value}");
        });
        self
    }

    /// An array of FMI 3.0 Float32s, shown as the doubles they widen to.
    pub(crate) fn reals32(&mut self, name: &str, values: &[f32]) -> &mut Self {
        self.list(name, values, |line, value| {
            line.real_value(f64::from(value))
        });
        self
    }

    /// An array of Rust booleans, shown as the `fmi2Boolean` integers the FMU saw.
    pub(crate) fn booleans(&mut self, name: &str, values: &[bool]) -> &mut Self {
        self.list(name, values, |line, value| {
            line.text.push(if value { '1' } else { '0' });
        });
        self
    }

    /// An array of strings.
    pub(crate) fn strings<S: AsRef<str>>(&mut self, name: &str, values: &[S]) -> &mut Self {
        self.name(name);
        self.open();
        for (i, value) in values.iter().enumerate() {
            if i > 0 {
                self.text.push_str(", ");
            }
            self.string_value(value.as_ref());
        }
        self.close();
        self
    }

    /// Ends the line with the status the function returned.
    pub(crate) fn status(&mut self, status: fmi2Status) -> &str {
        self.text.push(')');
        let name = match (self.style, status) {
            (CallTraceStyle::Fmusim, fmi2Status::OK) => "OK",
            (CallTraceStyle::Fmusim, fmi2Status::Warning) => "Warning",
            (CallTraceStyle::Fmusim, fmi2Status::Discard) => "Discard",
            (CallTraceStyle::Fmusim, fmi2Status::Error) => "Error",
            (CallTraceStyle::Fmusim, fmi2Status::Fatal) => "Fatal",
            (CallTraceStyle::Fmusim, fmi2Status::Pending) => "Pending",
            (CallTraceStyle::Fmpy, fmi2Status::OK) => "OK",
            (CallTraceStyle::Fmpy, fmi2Status::Warning) => "WARNING",
            (CallTraceStyle::Fmpy, fmi2Status::Discard) => "DISCARD",
            (CallTraceStyle::Fmpy, fmi2Status::Error) => "ERROR",
            (CallTraceStyle::Fmpy, fmi2Status::Fatal) => "FATAL",
            (CallTraceStyle::Fmpy, fmi2Status::Pending) => "PENDING",
            (CallTraceStyle::Fmusim, other) => {
                let _ = write!(self.text, " -> Unknown status ({})", other.0);
                return &self.text;
            }
            (CallTraceStyle::Fmpy, other) => {
                let _ = write!(self.text, " -> {}", other.0);
                return &self.text;
            }
        };
        self.text.push_str(" -> ");
        self.text.push_str(name);
        &self.text
    }

    /// Ends the line of a function without a status result (`fmi2FreeInstance`: fmusim still
    /// prints `-> OK`, FMPy prints nothing).
    pub(crate) fn no_status(&mut self) -> &str {
        match self.style {
            CallTraceStyle::Fmusim => self.status(fmi2Status::OK),
            CallTraceStyle::Fmpy => {
                self.text.push(')');
                &self.text
            }
        }
    }

    /// Ends the line of `fmi2Instantiate`: fmusim prints OK or Error, FMPy the returned pointer.
    pub(crate) fn instantiated(&mut self, component: *const std::ffi::c_void) -> &str {
        match self.style {
            CallTraceStyle::Fmusim => self.status(if component.is_null() {
                fmi2Status::Error
            } else {
                fmi2Status::OK
            }),
            CallTraceStyle::Fmpy => {
                let _ = write!(self.text, ") -> {:#x}", component as usize);
                &self.text
            }
        }
    }
}

/// `fmi2Boolean` of a Rust bool.
pub(crate) fn fmi2_boolean(value: bool) -> fmi2Boolean {
    if value {
        fmi2_abi::fmi2True
    } else {
        fmi2_abi::fmi2False
    }
}

/// Appends `value` formatted as C's `printf("%.16g", value)` (glibc).
pub(crate) fn push_c_g16(out: &mut String, value: f64) {
    const PRECISION: i32 = 16;
    if value.is_nan() {
        out.push_str(if value.is_sign_negative() {
            "-nan"
        } else {
            "nan"
        });
        return;
    }
    if value.is_infinite() {
        out.push_str(if value < 0.0 { "-inf" } else { "inf" });
        return;
    }
    // The decimal exponent after rounding to PRECISION significant digits decides the notation.
    let scientific = format!("{:.*e}", (PRECISION - 1) as usize, value);
    let (mantissa, exponent) = match scientific.split_once('e') {
        Some((mantissa, exponent)) => (mantissa, exponent.parse::<i32>().unwrap_or(0)),
        None => (scientific.as_str(), 0),
    };
    if (-4..PRECISION).contains(&exponent) {
        let decimals = (PRECISION - 1 - exponent) as usize;
        let fixed = format!("{value:.decimals$}");
        out.push_str(strip_fraction_zeros(&fixed));
    } else {
        out.push_str(strip_fraction_zeros(mantissa));
        out.push('e');
        out.push(if exponent < 0 { '-' } else { '+' });
        let _ = write!(out, "{:02}", exponent.unsigned_abs());
    }
}

/// Removes trailing zeros of a fraction, and the point if nothing is left after it.
fn strip_fraction_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// Appends `value` as Python's `repr(float)`: the shortest text that reads back to the same
/// double, in fixed notation for decimal exponents -4..16 (always with a fraction, `1.0`), in
/// scientific notation otherwise (`1e-05`, `1.5e+16`).
pub(crate) fn push_python_float(out: &mut String, value: f64) {
    if value.is_nan() {
        out.push_str("nan");
        return;
    }
    if value.is_infinite() {
        out.push_str(if value < 0.0 { "-inf" } else { "inf" });
        return;
    }
    // Rust's `{:e}` gives the shortest round-trip digits: "-1.2345e-5", "5e0".
    let shortest = format!("{value:e}");
    let (mantissa, exponent) = match shortest.split_once('e') {
        Some((mantissa, exponent)) => (mantissa, exponent.parse::<i32>().unwrap_or(0)),
        None => (shortest.as_str(), 0),
    };
    let (negative, mantissa) = match mantissa.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, mantissa),
    };
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    if negative {
        out.push('-');
    }
    if (-4..16).contains(&exponent) {
        if exponent < 0 {
            out.push_str("0.");
            for _ in 0..(-exponent - 1) {
                out.push('0');
            }
            out.push_str(&digits);
        } else {
            let integer_digits = exponent as usize + 1;
            if digits.len() <= integer_digits {
                out.push_str(&digits);
                for _ in digits.len()..integer_digits {
                    out.push('0');
                }
                out.push_str(".0");
            } else {
                // `digits` is ASCII: any index is a char boundary.
                let (integer, fraction) = digits.split_at(integer_digits);
                out.push_str(integer);
                out.push('.');
                out.push_str(fraction);
            }
        }
    } else {
        let (first, rest) = digits.split_at(1.min(digits.len()));
        out.push_str(first);
        if !rest.is_empty() {
            out.push('.');
            out.push_str(rest);
        }
        out.push('e');
        out.push(if exponent < 0 { '-' } else { '+' });
        let _ = write!(out, "{:02}", exponent.unsigned_abs());
    }
}

/// Appends `bytes` as Python's `repr(bytes)`: `b'...'` (or `b"..."` when the text has a single
/// quote and no double quote), with `\\`, `\t`, `\n`, `\r`, the quote, and bytes outside
/// printable ASCII escaped.
pub(crate) fn push_python_bytes(out: &mut String, bytes: &[u8]) {
    let quote = if bytes.contains(&b'\'') && !bytes.contains(&b'"') {
        b'"'
    } else {
        b'\''
    };
    out.push('b');
    out.push(char::from(quote));
    for &byte in bytes {
        match byte {
            b'\\' => out.push_str("\\\\"),
            b'\t' => out.push_str("\\t"),
            b'\n' => out.push_str("\\n"),
            b'\r' => out.push_str("\\r"),
            _ if byte == quote => {
                out.push('\\');
                out.push(char::from(byte));
            }
            0x20..=0x7e => out.push(char::from(byte)),
            _ => {
                let _ = write!(out, "\\x{byte:02x}");
            }
        }
    }
    out.push(char::from(quote));
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::{c_char, c_int};

    unsafe extern "C" {
        fn snprintf(buffer: *mut c_char, size: usize, format: *const c_char, ...) -> c_int;
    }

    fn c_g16(value: f64) -> String {
        let mut buffer = [0 as c_char; 64];
        // SAFETY: the buffer is 64 bytes (longer than any %.16g output), the format is a valid
        // NUL-terminated string consuming one double.
        let n = unsafe { snprintf(buffer.as_mut_ptr(), buffer.len(), c"%.16g".as_ptr(), value) };
        assert!(n > 0 && (n as usize) < buffer.len());
        let bytes: Vec<u8> = buffer[..n as usize].iter().map(|&c| c as u8).collect();
        String::from_utf8(bytes).unwrap()
    }

    fn rust_g16(value: f64) -> String {
        let mut out = String::new();
        push_c_g16(&mut out, value);
        out
    }

    fn python_repr(value: f64) -> String {
        let mut out = String::new();
        push_python_float(&mut out, value);
        out
    }

    #[test]
    fn g16_matches_the_c_library_on_awkward_values() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.2,
            0.3,
            1e-4,
            1e-5,
            9.999_999_999_999_999e-5,
            0.001,
            123456789012345.6,
            1234567890123456.0,
            9999999999999999.0,
            1e16,
            1e17,
            1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            2.0f64.sqrt(),
            std::f64::consts::PI * 1e10,
            0.5,
            1.0 / 3.0,
            1.0e15,
            1.0e15 + 0.5,
            99.99999999999999,
            0.000123456789,
            0.6000000000000001,
        ];
        // A deterministic spread of magnitudes and mantissas.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let value = f64::from_bits(x);
            if value.is_finite() {
                values.push(value);
            }
            values.push((x % 1_000_000) as f64 / 1000.0);
        }
        for value in values {
            assert_eq!(
                rust_g16(value),
                c_g16(value),
                "value bits {:#x}",
                value.to_bits()
            );
        }
        assert_eq!(rust_g16(f64::INFINITY), "inf");
        assert_eq!(rust_g16(f64::NEG_INFINITY), "-inf");
        assert_eq!(rust_g16(f64::NAN), "nan");
    }

    #[test]
    fn python_repr_of_floats() {
        let cases = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (0.2, "0.2"),
            (0.6000000000000001, "0.6000000000000001"),
            (1e-4, "0.0001"),
            (1e-5, "1e-05"),
            (1.5e-7, "1.5e-07"),
            (123.25, "123.25"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.2345e22, "1.2345e+22"),
            (1e100, "1e+100"),
            (-2.5, "-2.5"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e+308"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "nan"),
        ];
        for (value, expected) in cases {
            assert_eq!(python_repr(value), expected, "{value:e}");
        }
    }

    #[test]
    fn python_bytes_repr() {
        let repr = |s: &[u8]| {
            let mut out = String::new();
            push_python_bytes(&mut out, s);
            out
        };
        assert_eq!(repr(b"probe:5"), "b'probe:5'");
        assert_eq!(repr(b"it's"), "b\"it's\"");
        assert_eq!(repr(b"a'b\"c"), "b'a\\'b\"c'");
        assert_eq!(repr(b"tab\tnl\n\\"), "b'tab\\tnl\\n\\\\'");
        assert_eq!(repr("é".as_bytes()), "b'\\xc3\\xa9'");
    }

    #[test]
    fn lines_in_both_styles() {
        let fmusim = CallTrace::new(CallTraceStyle::Fmusim, |_, _| {});
        let mut line = fmusim.line("fmi2SetReal", Some(0x1234 as *mut _));
        line.value_references("vr", &[0, 1])
            .integer("nvr", 2)
            .reals("value", &[0.5, 0.0]);
        assert_eq!(
            line.status(fmi2Status::OK),
            "fmi2SetReal(vr={0, 1}, nvr=2, value={0.5, 0}) -> OK"
        );

        let fmpy = CallTrace::new(CallTraceStyle::Fmpy, |_, _| {});
        let mut line = fmpy.line("fmi2SetReal", Some(0x1234 as *mut _));
        line.value_references("vr", &[0, 1])
            .integer("nvr", 2)
            .reals("value", &[0.5, 0.0]);
        assert_eq!(
            line.status(fmi2Status::Discard),
            "fmi2SetReal(c=0x1234, vr=[0, 1], nvr=2, value=[0.5, 0.0]) -> DISCARD"
        );

        let mut line = fmusim.line("fmi2DoStep", Some(0x1234 as *mut _));
        line.real("currentCommunicationPoint", 0.001)
            .real("communicationStepSize", 0.001)
            .integer("noSetFMUStatePriorToCurrentPoint", 1);
        assert_eq!(
            line.status(fmi2Status::Warning),
            "fmi2DoStep(currentCommunicationPoint=0.001, communicationStepSize=0.001, \
             noSetFMUStatePriorToCurrentPoint=1) -> Warning"
        );

        let mut line = fmusim.line("fmi2Terminate", Some(std::ptr::dangling_mut()));
        assert_eq!(
            line.status(fmi2Status(9)),
            "fmi2Terminate() -> Unknown status (9)"
        );
        let mut line = fmpy.line("fmi2FreeInstance", Some(0xabc as *mut _));
        assert_eq!(line.no_status(), "fmi2FreeInstance(c=0xabc)");
        let mut line = fmpy.line("fmi2GetString", Some(0xabc as *mut _));
        line.strings("value", &["probe:5", "x"]);
        assert_eq!(
            line.status(fmi2Status::OK),
            "fmi2GetString(c=0xabc, value=[b'probe:5', b'x']) -> OK"
        );
        let mut line = fmusim.line("fmi2GetString", None);
        line.strings("value", &["probe:5"])
            .booleans("b", &[true, false]);
        assert_eq!(
            line.status(fmi2Status::OK),
            "fmi2GetString(value={\"probe:5\"}, b={1, 0}) -> OK"
        );
    }
}
