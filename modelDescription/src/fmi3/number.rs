//! The numeric types of FMI 3.0 attributes, read and written the same way for every width.

use std::fmt;

use super::variables::format_float32;
use crate::write::format_real;

/// A number an FMI 3.0 attribute holds: `xs:float`, `xs:double`, `xs:byte` ... `xs:unsignedLong`.
pub trait XmlNumber: Copy + PartialOrd + fmt::Display + fmt::Debug + Default {
    /// What a value must be, for messages: "a Float32", "an Int8 (-128 to 127)", ...
    const EXPECTED: &'static str;
    /// Parses one value (no surrounding whitespace).
    fn parse_xml(text: &str) -> Option<Self>;
    /// The value as the writer writes it; `None` for NaN and infinities, which it never writes.
    fn write_xml(self) -> Option<String>;
    /// False for NaN and infinities.
    fn is_finite_number(self) -> bool;
}

impl XmlNumber for f64 {
    const EXPECTED: &'static str = "a Float64";
    fn parse_xml(text: &str) -> Option<Self> {
        text.parse().ok()
    }
    fn write_xml(self) -> Option<String> {
        format_real(self)
    }
    fn is_finite_number(self) -> bool {
        self.is_finite()
    }
}

impl XmlNumber for f32 {
    const EXPECTED: &'static str = "a Float32";
    fn parse_xml(text: &str) -> Option<Self> {
        text.parse().ok()
    }
    fn write_xml(self) -> Option<String> {
        format_float32(self)
    }
    fn is_finite_number(self) -> bool {
        self.is_finite()
    }
}

macro_rules! integer_numbers {
    ($($type:ty => $expected:literal;)*) => {
        $(
            impl XmlNumber for $type {
                const EXPECTED: &'static str = $expected;
                fn parse_xml(text: &str) -> Option<Self> {
                    text.parse().ok()
                }
                fn write_xml(self) -> Option<String> {
                    Some(self.to_string())
                }
                fn is_finite_number(self) -> bool {
                    true
                }
            }
        )*
    };
}

integer_numbers! {
    i8 => "an Int8 (-128 to 127)";
    u8 => "a UInt8 (0 to 255)";
    i16 => "an Int16 (-32768 to 32767)";
    u16 => "a UInt16 (0 to 65535)";
    i32 => "an Int32";
    u32 => "a UInt32";
    i64 => "an Int64";
    u64 => "a UInt64";
}

/// Parses an `xs:list` of numbers; `None` if any item does not parse.
pub(crate) fn parse_list<T: XmlNumber>(text: &str) -> Option<Vec<T>> {
    text.split_ascii_whitespace().map(T::parse_xml).collect()
}

/// Writes a list of numbers separated by single spaces; `None` for an empty list or one with a
/// NaN or infinity (the whole list is left out rather than shifted).
pub(crate) fn write_list<T: XmlNumber>(values: &[T]) -> Option<String> {
    if values.is_empty() {
        return None;
    }
    let mut text = String::new();
    for (position, value) in values.iter().enumerate() {
        if position > 0 {
            text.push(' ');
        }
        text.push_str(&value.write_xml()?);
    }
    Some(text)
}

/// Parses `xs:hexBinary` (an even number of hexadecimal digits, either case; surrounding
/// whitespace ignored); `None` for anything else.
pub fn parse_hex(text: &str) -> Option<Vec<u8>> {
    fn digit(byte: u8) -> Option<u8> {
        match byte {
            b'0'..=b'9' => Some(byte - b'0'),
            b'a'..=b'f' => Some(byte - b'a' + 10),
            b'A'..=b'F' => Some(byte - b'A' + 10),
            _ => None,
        }
    }
    let bytes = text.trim().as_bytes();
    if !bytes.len().is_multiple_of(2) {
        return None;
    }
    bytes
        .chunks_exact(2)
        .map(|pair| match pair {
            [high, low] => Some(digit(*high)? << 4 | digit(*low)?),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_and_write_back() {
        assert_eq!(
            parse_list::<f64>(" 1 0.5\t-2e-3\n"),
            Some(vec![1.0, 0.5, -2e-3])
        );
        assert_eq!(parse_list::<f64>(""), Some(vec![]));
        assert_eq!(parse_list::<i8>("127 -128"), Some(vec![127, -128]));
        assert_eq!(parse_list::<i8>("128"), None);
        assert_eq!(
            parse_list::<u64>("18446744073709551615"),
            Some(vec![u64::MAX])
        );
        assert_eq!(parse_list::<u8>("-1"), None);
        assert_eq!(
            write_list(&[1.0f64, 0.001, 1e-7]).as_deref(),
            Some("1 0.001 1e-7")
        );
        assert_eq!(write_list::<f64>(&[]), None);
        assert_eq!(write_list(&[1.0f64, f64::NAN]), None);
        assert_eq!(write_list(&[0.1f32]).as_deref(), Some("0.1"));
    }

    #[test]
    fn hex_binary_reads_either_case_and_refuses_odd_lengths() {
        assert_eq!(parse_hex("666f6F"), Some(b"foo".to_vec()));
        assert_eq!(parse_hex(""), Some(vec![]));
        assert_eq!(parse_hex("abc"), None);
        assert_eq!(parse_hex("zz"), None);
    }
}
