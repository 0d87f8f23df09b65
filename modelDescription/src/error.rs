//! [`ReadError`]: why a modelDescription.xml could not be read, and where.

use std::fmt;

/// The file name used in messages: inside an FMU the model description is always called this.
const FILE_NAME: &str = "modelDescription.xml";

/// A modelDescription.xml that cannot be read.
///
/// The message says what is wrong and where, e.g.
/// `modelDescription.xml line 12: <ScalarVariable name="x">: attribute valueReference="abc" is not
/// an unsigned integer`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadError {
    line: Option<u32>,
    element: Option<String>,
    kind: ReadErrorKind,
}

/// What is wrong with the document.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ReadErrorKind {
    /// The text is not well-formed XML (the parser's message).
    NotXml(String),
    /// The root element is not `<fmiModelDescription>`.
    WrongRoot {
        /// The name of the root element found.
        found: String,
    },
    /// `fmiVersion` is not "2.0".
    UnsupportedFmiVersion {
        /// The value found.
        found: String,
    },
    /// `fmiVersion` is not one the reader called reads (the FMI 3.0 reader given "2.0", or a
    /// version neither reader knows).
    WrongFmiVersion {
        /// The value found.
        found: String,
        /// What the reader reads, e.g. "3.0 (or a later 3.x)".
        expected: &'static str,
    },
    /// A required attribute is absent.
    MissingAttribute {
        /// The attribute's XML name.
        attribute: &'static str,
    },
    /// An attribute's value cannot be read as its type.
    InvalidAttribute {
        /// The attribute's XML name.
        attribute: &'static str,
        /// The value found.
        value: String,
        /// What the value should be, e.g. "an unsigned integer".
        expected: &'static str,
    },
    /// A required element is absent.
    MissingElement {
        /// What was expected, e.g. "<ModelVariables>".
        expected: &'static str,
    },
    /// Elements are nested deeper than [`MAX_NESTING_DEPTH`](crate::MAX_NESTING_DEPTH) (the line
    /// is that of the first element too deep).
    TooDeep {
        /// The deepest nesting allowed.
        limit: usize,
    },
    /// The document is longer than [`MAX_DOCUMENT_BYTES`](crate::MAX_DOCUMENT_BYTES).
    TooLarge {
        /// The document's length in bytes.
        size: usize,
        /// The longest document read, in bytes.
        limit: usize,
    },
}

impl ReadError {
    pub(crate) fn new(line: Option<u32>, element: Option<String>, kind: ReadErrorKind) -> Self {
        ReadError {
            line,
            element,
            kind,
        }
    }

    /// Puts the parent element in front of the element, e.g. `<ScalarVariable name="x"><Real>`:
    /// a type element alone would not say which variable it belongs to.
    pub(crate) fn within(mut self, parent: &str) -> Self {
        self.element = Some(match self.element.take() {
            Some(element) => format!("{parent}{element}"),
            None => parent.to_owned(),
        });
        self
    }

    /// 1-based line of the document where the problem is, when known.
    pub fn line(&self) -> Option<u32> {
        self.line
    }

    /// The element the problem is in, as a short tag like `<ScalarVariable name="x">`.
    pub fn element(&self) -> Option<&str> {
        self.element.as_deref()
    }

    /// What is wrong.
    pub fn kind(&self) -> &ReadErrorKind {
        &self.kind
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(FILE_NAME)?;
        if let Some(line) = self.line {
            write!(f, " line {line}")?;
        }
        f.write_str(": ")?;
        if let Some(element) = &self.element {
            write!(f, "{element}: ")?;
        }
        match &self.kind {
            ReadErrorKind::NotXml(message) => write!(f, "not well-formed XML: {message}"),
            ReadErrorKind::WrongRoot { found } => write!(
                f,
                "the root element is <{found}>, expected <fmiModelDescription> (is this a modelDescription.xml?)"
            ),
            ReadErrorKind::UnsupportedFmiVersion { found } => write!(
                f,
                "fmiVersion=\"{found}\" is not supported: only FMI 2.0 model descriptions can be read"
            ),
            ReadErrorKind::WrongFmiVersion { found, expected } => write!(
                f,
                "fmiVersion=\"{found}\" is not supported here: expected {expected}"
            ),
            ReadErrorKind::MissingAttribute { attribute } => {
                write!(f, "the required attribute {attribute} is missing")
            }
            ReadErrorKind::InvalidAttribute {
                attribute,
                value,
                expected,
            } => {
                write!(f, "attribute {attribute}=\"{value}\" is not {expected}")
            }
            ReadErrorKind::MissingElement { expected } => {
                write!(f, "the required element {expected} is missing")
            }
            ReadErrorKind::TooDeep { limit } => write!(
                f,
                "elements nested deeper than {limit} levels (a model description needs fewer than 20)"
            ),
            ReadErrorKind::TooLarge { size, limit } => write!(
                f,
                "the document is {size} bytes long, more than the {limit} bytes a model description may have"
            ),
        }
    }
}

impl std::error::Error for ReadError {}
