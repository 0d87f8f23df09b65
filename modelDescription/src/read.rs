//! Lenient reading of a modelDescription.xml into [`ModelDescription`].
//!
//! The document is first parsed (with quick-xml's event reader) into a small element tree that
//! keeps the line of every element and attribute; the tree is then converted into the public
//! types. Everything the types do not model is ignored: vendor annotations, `<Annotations>` of
//! variables, unknown elements and attributes, comments, processing instructions, text.
//!
//! Strict where leniency would hide a broken file: the document must be well-formed XML with the
//! root `<fmiModelDescription fmiVersion="2.0">`, required attributes must be present, and every
//! attribute this crate reads must have a value of its type (a `valueReference="abc"` is an error,
//! not a zero).
//!
//! Safe against hostile documents:
//!
//! - **Time** is linear in the document's length: one pass of quick-xml's reader, duplicate
//!   attributes found by hashing, line numbers counted forward once, every lookup in the tree
//!   bounded by the few attributes and children that are kept.
//! - **Stack**: nothing recurses. The parser keeps explicit stacks; the tree it builds is at most
//!   five levels deep; elements nested deeper than [`MAX_NESTING_DEPTH`] are refused.
//! - **Memory**: the tree keeps only the elements and attributes the conversion reads, and
//!   borrows their names and values from the document. It costs a few times the length of the
//!   kept part of the document (a `<ScalarVariable>` with a `<Real>` and its entries in
//!   `<ModelStructure>` take under a kilobyte of tree), and the document may be at most
//!   [`MAX_DOCUMENT_BYTES`] long.

use std::borrow::Cow;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

use quick_xml::events::attributes::{AttrError, Attributes};
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

use crate::error::{ReadError, ReadErrorKind};
use crate::types::*;

/// How deeply elements may nest. Real model descriptions nest fewer than 20 levels (the root,
/// `<ModelVariables>`, `<ScalarVariable>`, `<Real>`, and a few more in vendor annotations); 256
/// leaves room for any annotation and still refuses a hostile document (a million nested
/// elements) with a clear error instead of letting it cost unbounded bookkeeping.
pub const MAX_NESTING_DEPTH: usize = 256;

/// The longest document [`ModelDescription::from_xml`] reads, in bytes: 512 MiB. A model
/// description with a million variables is about 150 to 250 MB. The reader allocates a few times
/// the length of the parts of the document it reads (its element tree keeps only the elements
/// and attributes it converts, and borrows their text), so the limit bounds its memory too.
pub const MAX_DOCUMENT_BYTES: usize = 512 << 20;

impl ModelDescription {
    /// Reads a modelDescription.xml (FMI 2.0), leniently: unknown elements and attributes are
    /// ignored, absent optional attributes take the standard's defaults (causality `local`,
    /// variability `continuous`, flags `false`, unit factor 1, offset 0, ...). Booleans may be
    /// written `true`/`false` or `1`/`0`.
    ///
    /// Errors (with line number and element): not well-formed XML, a root other than
    /// `<fmiModelDescription>`, an fmiVersion other than "2.0", a missing required attribute
    /// (fmiVersion, modelName, guid, a variable's name or valueReference, ...), a value that is not
    /// of the attribute's type, a missing `<ModelVariables>`, a variable without a type element.
    ///
    /// Hostile input is refused, not obeyed: a document longer than [`MAX_DOCUMENT_BYTES`] or
    /// nesting elements deeper than [`MAX_NESTING_DEPTH`] is an error. Reading takes time linear
    /// in the length of the document (no recursion, duplicate attributes are found by hashing).
    ///
    /// The text must already be decoded (the caller turns the file's bytes into a `&str`; the
    /// encoding named in the XML declaration is not looked at).
    pub fn from_xml(xml: &str) -> Result<ModelDescription, ReadError> {
        if xml.len() > MAX_DOCUMENT_BYTES {
            return Err(ReadError::new(
                None,
                None,
                ReadErrorKind::TooLarge {
                    size: xml.len(),
                    limit: MAX_DOCUMENT_BYTES,
                },
            ));
        }
        let root = parse_tree(xml)?;
        read_model_description(&root)
    }
}

/// One attribute that the conversion reads, with the line it starts on. Its value borrows the
/// document unless it had to be unescaped.
struct Attr<'a> {
    name: &'static str,
    value: Cow<'a, str>,
    line: u32,
}

/// One element of the tree (text, comments and the like are dropped). Only the elements and
/// attributes that the conversion reads are kept (see [`is_read_element`] and
/// [`READ_ATTRIBUTES`]), so the tree is at most five levels deep and vendor annotations cost no
/// memory however large they are.
struct Node<'a> {
    name: &'a str,
    line: u32,
    attrs: Vec<Attr<'a>>,
    children: Vec<Node<'a>>,
}

/// Turns byte offsets into 1-based line numbers, counting forward from the last query (the parser
/// asks for increasing offsets, so the whole document is scanned once).
struct LineCounter<'a> {
    text: &'a [u8],
    offset: usize,
    line: u32,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        LineCounter {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    fn line_at(&mut self, offset: u64) -> u32 {
        let offset = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(self.text.len());
        if offset < self.offset {
            self.offset = 0;
            self.line = 1;
        }
        let newlines = self.text.get(self.offset..offset).map_or(0, |bytes| {
            bytes.iter().filter(|&&byte| byte == b'\n').count()
        });
        self.line = self
            .line
            .saturating_add(u32::try_from(newlines).unwrap_or(u32::MAX));
        self.offset = offset;
        self.line
    }
}

fn not_xml(line: u32, message: impl Into<String>) -> ReadError {
    ReadError::new(Some(line), None, ReadErrorKind::NotXml(message.into()))
}

/// Parses the document into an element tree, checking well-formedness. A loop over quick-xml's
/// events with explicit stacks: nothing recurses, whatever the nesting.
fn parse_tree(xml: &str) -> Result<Node<'_>, ReadError> {
    let mut reader = Reader::from_str(xml);
    let mut tree = TreeBuilder {
        xml,
        lines: LineCounter::new(xml),
        open_names: Vec::new(),
        open: Vec::new(),
        root: None,
        seen: SeenNames::default(),
    };
    loop {
        let event_start = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(error) => {
                return Err(not_xml(
                    tree.lines.line_at(reader.error_position()),
                    error.to_string(),
                ));
            }
        };
        match event {
            Event::Start(tag) => tree.element(&tag, event_start, false)?,
            Event::Empty(tag) => tree.element(&tag, event_start, true)?,
            Event::End(_) => tree.end(),
            Event::Text(text) => {
                if tree.open_names.is_empty() && !text.iter().all(u8::is_ascii_whitespace) {
                    return Err(not_xml(
                        tree.lines.line_at(event_start),
                        "text outside the root element",
                    ));
                }
            }
            Event::CData(_) => {
                if tree.open_names.is_empty() {
                    return Err(not_xml(
                        tree.lines.line_at(event_start),
                        "CDATA outside the root element",
                    ));
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(&(name, line)) = tree.open_names.last() {
        return Err(not_xml(
            tree.lines
                .line_at(u64::try_from(xml.len()).unwrap_or(u64::MAX)),
            format!("the document ends before <{name}> (opened on line {line}) is closed"),
        ));
    }
    tree.root
        .ok_or_else(|| not_xml(tree.lines.line_at(0), "the document has no root element"))
}

/// The state of [`parse_tree`].
struct TreeBuilder<'a> {
    xml: &'a str,
    lines: LineCounter<'a>,
    /// Every open element, kept or skipped, with the line it starts on (for the message when
    /// the document ends early). Never longer than [`MAX_NESTING_DEPTH`].
    open_names: Vec<(&'a str, u32)>,
    /// The open elements that are kept: the outermost `open.len()` of `open_names` (the
    /// children of a skipped element are skipped).
    open: Vec<Node<'a>>,
    root: Option<Node<'a>>,
    /// Reused for every element, so that an element with few attributes allocates nothing.
    seen: SeenNames<'a>,
}

impl<'a> TreeBuilder<'a> {
    /// A start tag (`empty` false) or an empty-element tag (`empty` true) at `tag_start`.
    fn element(
        &mut self,
        tag: &BytesStart<'_>,
        tag_start: u64,
        empty: bool,
    ) -> Result<(), ReadError> {
        let line = self.lines.line_at(tag_start);
        let content = tag_content(self.xml, tag, tag_start).ok_or_else(|| {
            not_xml(
                line,
                "the parser reported a tag that is not where it says (please report this)",
            )
        })?;
        let name = content.get(..tag.name().as_ref().len()).unwrap_or(content);
        let depth = self.open_names.len() + 1;
        if depth > MAX_NESTING_DEPTH {
            return Err(ReadError::new(
                Some(line),
                None,
                ReadErrorKind::TooDeep {
                    limit: MAX_NESTING_DEPTH,
                },
            ));
        }
        let keep = depth == 1
            || (self.open.len() == depth - 1
                && self
                    .open
                    .last()
                    .is_some_and(|parent| is_read_element(parent.name, name)));
        let attrs = self.attributes(content, name, tag_start, line, keep)?;
        if depth == 1 && self.root.is_some() {
            return Err(not_xml(line, format!("a second root element <{name}>")));
        }
        if keep {
            let node = Node {
                name,
                line,
                attrs,
                children: Vec::new(),
            };
            if empty {
                self.attach(node);
            } else {
                self.open.push(node);
            }
        }
        if !empty {
            self.open_names.push((name, line));
        }
        Ok(())
    }

    fn end(&mut self) {
        // quick-xml has checked that the end tag matches the innermost open element.
        let depth = self.open_names.len();
        self.open_names.pop();
        if self.open.len() == depth
            && let Some(node) = self.open.pop()
        {
            self.attach(node);
        }
    }

    /// Hangs a complete element under its parent, or makes it the root (a second root has been
    /// refused when its tag was read).
    fn attach(&mut self, node: Node<'a>) {
        match self.open.last_mut() {
            Some(parent) => parent.children.push(node),
            None => self.root = Some(node),
        }
    }

    /// Checks every attribute of a tag (syntax, no duplicate name, entities) and returns those
    /// the conversion reads when the element is kept.
    fn attributes(
        &mut self,
        content: &'a str,
        element: &str,
        tag_start: u64,
        line: u32,
        keep: bool,
    ) -> Result<Vec<Attr<'a>>, ReadError> {
        let malformed =
            |error: &dyn std::fmt::Display| not_xml(line, format!("<{element}>: {error}"));
        let mut attrs = Vec::new();
        self.seen.clear();
        // quick-xml's own duplicate check compares each attribute with every one before it
        // (200k attributes took 28 s); `seen` does it in linear time, with the same message.
        let mut attributes = Attributes::new(content, element.len());
        attributes.with_checks(false);
        for attribute in attributes {
            let attribute = attribute.map_err(|error| malformed(&error))?;
            let key = attribute.key.into_inner();
            let offset = offset_in(content.as_bytes(), key).unwrap_or(0);
            if let Some(previous) = self.seen.insert(key, offset) {
                return Err(malformed(&AttrError::Duplicated(offset, previous)));
            }
            let value = attribute
                .unescape_value()
                .map_err(|error| malformed(&error))?;
            if keep && let Some(name) = read_attribute_name(key) {
                // +1 for the '<' that the tag's content does not include.
                let offset = u64::try_from(offset).unwrap_or(u64::MAX);
                let line = self.lines.line_at(tag_start.saturating_add(1 + offset));
                attrs.push(Attr { name, value, line });
            }
        }
        Ok(attrs)
    }
}

/// The tag's text in the document: after `<`, before `>` or `/>`, the part quick-xml hands over
/// as `tag`. Taking it from the document (and checking it is the same) gives names and values
/// that live as long as the document, so the tree borrows them instead of copying.
fn tag_content<'a>(xml: &'a str, tag: &BytesStart<'_>, tag_start: u64) -> Option<&'a str> {
    let start = usize::try_from(tag_start).ok()?.checked_add(1)?;
    let content = xml.get(start..start.checked_add(tag.len())?)?;
    (content.as_bytes() == &**tag).then_some(content)
}

/// Where `part` starts inside `whole`, when it is a part of it (attribute names are: quick-xml
/// slices them out of the tag's content).
fn offset_in(whole: &[u8], part: &[u8]) -> Option<usize> {
    let offset = part.as_ptr().addr().checked_sub(whole.as_ptr().addr())?;
    (offset.checked_add(part.len())? <= whole.len()).then_some(offset)
}

/// The attribute names of one element seen so far, with where each starts: a short list while
/// there are few (most elements have a handful), a hash map beyond, so that checking an
/// element's n attributes for duplicates takes O(n) time, never O(n²).
#[derive(Default)]
struct SeenNames<'a> {
    few: Vec<(&'a [u8], usize)>,
    many: HashMap<&'a [u8], usize>,
}

/// How many names [`SeenNames`] compares one by one before it switches to hashing.
const FEW_ATTRIBUTES: usize = 16;

impl<'a> SeenNames<'a> {
    fn clear(&mut self) {
        self.few.clear();
        // A new map rather than `clear()`, which takes time in proportion to the capacity: one
        // huge element must not slow down every element after it.
        if self.many.capacity() > 0 {
            self.many = HashMap::new();
        }
    }

    /// Records the name `key` at `offset`; returns the offset of the earlier attribute of the
    /// same name, if any.
    fn insert(&mut self, key: &'a [u8], offset: usize) -> Option<usize> {
        if self.many.is_empty() {
            if let Some(&(_, previous)) = self.few.iter().find(|(seen, _)| *seen == key) {
                return Some(previous);
            }
            if self.few.len() < FEW_ATTRIBUTES {
                self.few.push((key, offset));
                return None;
            }
            self.many.extend(self.few.drain(..));
        }
        match self.many.entry(key) {
            Entry::Occupied(earlier) => Some(*earlier.get()),
            Entry::Vacant(slot) => {
                slot.insert(offset);
                None
            }
        }
    }
}

/// Whether the conversion reads a `child` element of a `parent` element. Only these (and the
/// root) are kept in the tree. Lists every parent/child pair that [`read_model_description`] and
/// its helpers look at; the pairs form no cycle, so kept elements nest at most five deep.
fn is_read_element(parent: &str, child: &str) -> bool {
    match parent {
        "fmiModelDescription" => matches!(
            child,
            "CoSimulation"
                | "ModelExchange"
                | "UnitDefinitions"
                | "TypeDefinitions"
                | "LogCategories"
                | "DefaultExperiment"
                | "ModelVariables"
                | "ModelStructure"
        ),
        "CoSimulation" => child == "SourceFiles",
        "SourceFiles" => child == "File",
        "UnitDefinitions" => child == "Unit",
        "Unit" => matches!(child, "BaseUnit" | "DisplayUnit"),
        "TypeDefinitions" => child == "SimpleType",
        "SimpleType" | "ScalarVariable" => TYPE_ELEMENTS.contains(&child),
        "Enumeration" => child == "Item",
        "LogCategories" => child == "Category",
        "ModelVariables" => child == "ScalarVariable",
        "ModelStructure" => matches!(child, "Outputs" | "Derivatives" | "InitialUnknowns"),
        "Outputs" | "Derivatives" | "InitialUnknowns" => child == "Unknown",
        _ => false,
    }
}

/// Every attribute name the conversion reads (of any element): only these are kept in the tree.
/// A unit test checks that every name the conversion asks for is listed.
const READ_ATTRIBUTES: [&str; 57] = [
    "A",
    "K",
    "author",
    "canBeInstantiatedOnlyOncePerProcess",
    "canGetAndSetFMUstate",
    "canHandleMultipleSetPerTimeInstant",
    "canHandleVariableCommunicationStepSize",
    "canInterpolateInputs",
    "canNotUseMemoryManagementFunctions",
    "canRunAsynchronuously",
    "canSerializeFMUstate",
    "causality",
    "cd",
    "completedIntegratorStepNotNeeded",
    "copyright",
    "declaredType",
    "dependencies",
    "dependenciesKind",
    "derivative",
    "description",
    "displayUnit",
    "factor",
    "fmiVersion",
    "generationDateAndTime",
    "generationTool",
    "guid",
    "index",
    "initial",
    "kg",
    "license",
    "m",
    "max",
    "maxOutputDerivativeOrder",
    "min",
    "modelIdentifier",
    "modelName",
    "mol",
    "name",
    "needsExecutionTool",
    "nominal",
    "numberOfEventIndicators",
    "offset",
    "providesDirectionalDerivative",
    "quantity",
    "rad",
    "s",
    "start",
    "startTime",
    "stepSize",
    "stopTime",
    "tolerance",
    "unit",
    "value",
    "valueReference",
    "variability",
    "variableNamingConvention",
    "version",
];

fn read_attribute_name(key: &[u8]) -> Option<&'static str> {
    READ_ATTRIBUTES
        .into_iter()
        .find(|name| name.as_bytes() == key)
}

impl Node<'_> {
    fn attr(&self, name: &str) -> Option<&Attr<'_>> {
        self.attrs.iter().find(|attr| attr.name == name)
    }

    fn child(&self, name: &str) -> Option<&Node<'_>> {
        self.children.iter().find(|child| child.name == name)
    }

    fn children_named<'n>(&'n self, name: &'n str) -> impl Iterator<Item = &'n Node<'n>> + 'n {
        self.children.iter().filter(move |child| child.name == name)
    }

    /// The element as a short tag for messages: `<ScalarVariable name="x">`, `<Unknown index="3">`.
    fn describe(&self) -> String {
        let key = ["name", "index"].into_iter().find_map(|key| self.attr(key));
        match key {
            Some(attr) => format!("<{} {}=\"{}\">", self.name, attr.name, attr.value),
            None => format!("<{}>", self.name),
        }
    }

    fn error(&self, line: u32, kind: ReadErrorKind) -> ReadError {
        ReadError::new(Some(line), Some(self.describe()), kind)
    }

    fn string(&self, name: &str) -> Option<String> {
        self.attr(name).map(|attr| attr.value.as_ref().to_owned())
    }

    fn required_string(&self, name: &'static str) -> Result<String, ReadError> {
        self.string(name).ok_or_else(|| {
            self.error(
                self.line,
                ReadErrorKind::MissingAttribute { attribute: name },
            )
        })
    }

    /// An optional attribute parsed by `parse`; a value that does not parse is an error.
    fn parsed<T>(
        &self,
        name: &'static str,
        parse: fn(&str) -> Option<T>,
        expected: &'static str,
    ) -> Result<Option<T>, ReadError> {
        let Some(attr) = self.attr(name) else {
            return Ok(None);
        };
        match parse(attr.value.trim()) {
            Some(value) => Ok(Some(value)),
            None => Err(self.error(
                attr.line,
                ReadErrorKind::InvalidAttribute {
                    attribute: name,
                    value: attr.value.as_ref().to_owned(),
                    expected,
                },
            )),
        }
    }

    fn required_parsed<T>(
        &self,
        name: &'static str,
        parse: fn(&str) -> Option<T>,
        expected: &'static str,
    ) -> Result<T, ReadError> {
        self.parsed(name, parse, expected)?.ok_or_else(|| {
            self.error(
                self.line,
                ReadErrorKind::MissingAttribute { attribute: name },
            )
        })
    }

    fn u32(&self, name: &'static str) -> Result<Option<u32>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "an unsigned integer")
    }

    fn i32(&self, name: &'static str) -> Result<Option<i32>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "a 32-bit integer")
    }

    fn f64(&self, name: &'static str) -> Result<Option<f64>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "a number")
    }

    fn bool(&self, name: &'static str) -> Result<Option<bool>, ReadError> {
        self.parsed(name, parse_bool, "a boolean (true, false, 1 or 0)")
    }

    fn flag(&self, name: &'static str) -> Result<bool, ReadError> {
        Ok(self.bool(name)?.unwrap_or(false))
    }
}

/// xs:boolean: "true", "false", "1", "0".
fn parse_bool(text: &str) -> Option<bool> {
    match text {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

fn parse_index_list(text: &str) -> Option<Vec<u32>> {
    text.split_ascii_whitespace()
        .map(|item| item.parse().ok())
        .collect()
}

const TYPE_ELEMENTS: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

fn read_model_description(root: &Node) -> Result<ModelDescription, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(ReadError::new(
            Some(root.line),
            None,
            ReadErrorKind::WrongRoot {
                found: root.name.to_owned(),
            },
        ));
    }
    let fmi_version = root.required_string("fmiVersion")?.trim().to_owned();
    if fmi_version != "2.0" {
        let line = root.attr("fmiVersion").map_or(root.line, |attr| attr.line);
        return Err(root.error(
            line,
            ReadErrorKind::UnsupportedFmiVersion { found: fmi_version },
        ));
    }
    let model_variables = root.child("ModelVariables").ok_or_else(|| {
        root.error(
            root.line,
            ReadErrorKind::MissingElement {
                expected: "<ModelVariables>",
            },
        )
    })?;

    Ok(ModelDescription {
        fmi_version,
        model_name: root.required_string("modelName")?,
        guid: root.required_string("guid")?,
        description: root.string("description"),
        author: root.string("author"),
        version: root.string("version"),
        copyright: root.string("copyright"),
        license: root.string("license"),
        generation_tool: root.string("generationTool"),
        generation_date_and_time: root.string("generationDateAndTime"),
        variable_naming_convention: root.string("variableNamingConvention"),
        number_of_event_indicators: root.u32("numberOfEventIndicators")?,
        co_simulation: root
            .child("CoSimulation")
            .map(read_co_simulation)
            .transpose()?,
        has_model_exchange: root.child("ModelExchange").is_some(),
        model_exchange: root
            .child("ModelExchange")
            .map(read_model_exchange)
            .transpose()?,
        unit_definitions: match root.child("UnitDefinitions") {
            Some(units) => units
                .children_named("Unit")
                .map(read_unit)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        type_definitions: match root.child("TypeDefinitions") {
            Some(types) => types
                .children_named("SimpleType")
                .map(read_simple_type)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        log_categories: match root.child("LogCategories") {
            Some(categories) => categories
                .children_named("Category")
                .map(|category| {
                    Ok(LogCategory {
                        name: category.required_string("name")?,
                        description: category.string("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()?,
            None => Vec::new(),
        },
        default_experiment: root
            .child("DefaultExperiment")
            .map(read_default_experiment)
            .transpose()?,
        model_variables: model_variables
            .children_named("ScalarVariable")
            .map(read_scalar_variable)
            .collect::<Result<_, _>>()?,
        model_structure: match root.child("ModelStructure") {
            Some(structure) => read_model_structure(structure)?,
            None => ModelStructure::default(),
        },
    })
}

fn read_co_simulation(node: &Node) -> Result<CoSimulation, ReadError> {
    Ok(CoSimulation {
        model_identifier: node.required_string("modelIdentifier")?,
        needs_execution_tool: node.flag("needsExecutionTool")?,
        can_handle_variable_communication_step_size: node
            .flag("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: node.flag("canInterpolateInputs")?,
        max_output_derivative_order: node.u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        can_run_asynchronuously: node.flag("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: node
            .flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: node.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: node.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: node.flag("canSerializeFMUstate")?,
        provides_directional_derivative: node.flag("providesDirectionalDerivative")?,
        source_files: match node.child("SourceFiles") {
            Some(files) => files
                .children_named("File")
                .map(|file| file.required_string("name"))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
    })
}

fn read_model_exchange(node: &Node) -> Result<ModelExchange, ReadError> {
    Ok(ModelExchange {
        model_identifier: node.required_string("modelIdentifier")?,
        needs_execution_tool: node.flag("needsExecutionTool")?,
        completed_integrator_step_not_needed: node.flag("completedIntegratorStepNotNeeded")?,
        can_be_instantiated_only_once_per_process: node
            .flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: node.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: node.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: node.flag("canSerializeFMUstate")?,
        provides_directional_derivative: node.flag("providesDirectionalDerivative")?,
    })
}

fn read_unit(node: &Node) -> Result<Unit, ReadError> {
    let name = node.required_string("name")?;
    let in_unit = |error: ReadError| error.within(&node.describe());
    let base_unit = match node.child("BaseUnit") {
        Some(base) => Some(read_base_unit(base).map_err(in_unit)?),
        None => None,
    };
    let display_units = node
        .children_named("DisplayUnit")
        .map(|display| {
            Ok(DisplayUnit {
                name: display.required_string("name")?,
                factor: display.f64("factor")?.unwrap_or(1.0),
                offset: display.f64("offset")?.unwrap_or(0.0),
            })
        })
        .collect::<Result<_, ReadError>>()
        .map_err(in_unit)?;
    Ok(Unit {
        name,
        base_unit,
        display_units,
    })
}

fn read_base_unit(base: &Node) -> Result<BaseUnit, ReadError> {
    Ok(BaseUnit {
        kg: base.i32("kg")?.unwrap_or(0),
        m: base.i32("m")?.unwrap_or(0),
        s: base.i32("s")?.unwrap_or(0),
        a: base.i32("A")?.unwrap_or(0),
        k: base.i32("K")?.unwrap_or(0),
        mol: base.i32("mol")?.unwrap_or(0),
        cd: base.i32("cd")?.unwrap_or(0),
        rad: base.i32("rad")?.unwrap_or(0),
        factor: base.f64("factor")?.unwrap_or(1.0),
        offset: base.f64("offset")?.unwrap_or(0.0),
    })
}

/// The first child that is a type element (`<Real>`, ...), skipping annotations and the like.
fn type_element<'n>(node: &'n Node<'n>) -> Result<&'n Node<'n>, ReadError> {
    node.children
        .iter()
        .find(|child| TYPE_ELEMENTS.contains(&child.name))
        .ok_or_else(|| {
            node.error(
                node.line,
                ReadErrorKind::MissingElement {
                    expected: "type element (<Real>, <Integer>, <Boolean>, <String> or <Enumeration>)",
                },
            )
        })
}

fn read_simple_type(node: &Node) -> Result<SimpleType, ReadError> {
    let name = node.required_string("name")?;
    let element = type_element(node)?;
    let kind = read_simple_type_kind(element).map_err(|error| error.within(&node.describe()))?;
    Ok(SimpleType {
        name,
        description: node.string("description"),
        kind,
    })
}

fn read_simple_type_kind(element: &Node) -> Result<SimpleTypeKind, ReadError> {
    Ok(match element.name {
        "Real" => SimpleTypeKind::Real {
            quantity: element.string("quantity"),
            unit: element.string("unit"),
            display_unit: element.string("displayUnit"),
            min: element.f64("min")?,
            max: element.f64("max")?,
            nominal: element.f64("nominal")?,
        },
        "Integer" => SimpleTypeKind::Integer {
            quantity: element.string("quantity"),
            min: element.i32("min")?,
            max: element.i32("max")?,
        },
        "Boolean" => SimpleTypeKind::Boolean,
        "String" => SimpleTypeKind::String,
        _ => SimpleTypeKind::Enumeration {
            quantity: element.string("quantity"),
            items: element
                .children_named("Item")
                .map(|item| {
                    let value =
                        item.required_parsed("value", |text| text.parse().ok(), "a 32-bit integer");
                    Ok(EnumerationItem {
                        name: item.required_string("name")?,
                        value: value?,
                        description: item.string("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()
                .map_err(|error| error.within(&element.describe()))?,
        },
    })
}

fn read_default_experiment(node: &Node) -> Result<DefaultExperiment, ReadError> {
    Ok(DefaultExperiment {
        start_time: node.f64("startTime")?,
        stop_time: node.f64("stopTime")?,
        tolerance: node.f64("tolerance")?,
        step_size: node.f64("stepSize")?,
    })
}

fn read_scalar_variable(node: &Node) -> Result<ScalarVariable, ReadError> {
    let name = node.required_string("name")?;
    let value_reference = node.required_parsed(
        "valueReference",
        |text| text.parse().ok(),
        "an unsigned integer",
    )?;
    let causality = node
        .parsed(
            "causality",
            Causality::from_xml_value,
            "a causality (parameter, calculatedParameter, input, output, local or independent)",
        )?
        .unwrap_or_default();
    let variability = node
        .parsed(
            "variability",
            Variability::from_xml_value,
            "a variability (constant, fixed, tunable, discrete or continuous)",
        )?
        .unwrap_or_default();
    let initial = node.parsed(
        "initial",
        Initial::from_xml_value,
        "an initial (exact, approx or calculated)",
    )?;
    let can_handle_multiple_set_per_time_instant =
        node.bool("canHandleMultipleSetPerTimeInstant")?;
    let element = type_element(node)?;
    let kind = read_variable_kind(element).map_err(|error| error.within(&node.describe()))?;
    Ok(ScalarVariable {
        name,
        value_reference,
        description: node.string("description"),
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant,
        kind,
    })
}

fn read_variable_kind(element: &Node) -> Result<VariableKind, ReadError> {
    Ok(match element.name {
        "Real" => VariableKind::Real {
            declared_type: element.string("declaredType"),
            quantity: element.string("quantity"),
            unit: element.string("unit"),
            display_unit: element.string("displayUnit"),
            min: element.f64("min")?,
            max: element.f64("max")?,
            nominal: element.f64("nominal")?,
            start: element.f64("start")?,
            derivative: element.u32("derivative")?,
        },
        "Integer" => VariableKind::Integer {
            declared_type: element.string("declaredType"),
            quantity: element.string("quantity"),
            min: element.i32("min")?,
            max: element.i32("max")?,
            start: element.i32("start")?,
        },
        "Boolean" => VariableKind::Boolean {
            declared_type: element.string("declaredType"),
            start: element.bool("start")?,
        },
        "String" => VariableKind::String {
            declared_type: element.string("declaredType"),
            start: element.string("start"),
        },
        _ => VariableKind::Enumeration {
            declared_type: element.required_string("declaredType")?,
            quantity: element.string("quantity"),
            min: element.i32("min")?,
            max: element.i32("max")?,
            start: element.i32("start")?,
        },
    })
}

fn read_model_structure(node: &Node) -> Result<ModelStructure, ReadError> {
    let unknowns = |list_name: &str| -> Result<Vec<Unknown>, ReadError> {
        let Some(list) = node.child(list_name) else {
            return Ok(Vec::new());
        };
        list.children_named("Unknown")
            .map(|unknown| read_unknown(unknown).map_err(|error| error.within(&list.describe())))
            .collect()
    };
    Ok(ModelStructure {
        outputs: unknowns("Outputs")?,
        derivatives: unknowns("Derivatives")?,
        initial_unknowns: unknowns("InitialUnknowns")?,
    })
}

fn read_unknown(node: &Node) -> Result<Unknown, ReadError> {
    Ok(Unknown {
        index: node.required_parsed("index", |text| text.parse().ok(), "an unsigned integer")?,
        dependencies: node.parsed(
            "dependencies",
            parse_index_list,
            "a space-separated list of unsigned integers",
        )?,
        dependencies_kind: node
            .string("dependenciesKind")
            .map(|kinds| kinds.split_ascii_whitespace().map(str::to_owned).collect()),
    })
}

#[cfg(test)]
// The tests read this file's own source by byte offsets of ASCII markers.
#[allow(clippy::unwrap_used, clippy::string_slice)]
mod tests {
    use super::*;

    #[test]
    fn attribute_lines_and_positions_come_from_the_document_even_with_tricky_values() {
        let xml = "<fmiModelDescription fmiVersion=\"2.0\"\n  modelName=\"a b=c\" guid = '1'\n  description=\"x=&quot;y&quot;\"/>";
        let root = parse_tree(xml).unwrap();
        let lines: Vec<(&str, u32, &str)> = root
            .attrs
            .iter()
            .map(|attr| (attr.name, attr.line, attr.value.as_ref()))
            .collect();
        assert_eq!(
            lines,
            [
                ("fmiVersion", 1, "2.0"),
                ("modelName", 2, "a b=c"),
                ("guid", 2, "1"),
                ("description", 3, "x=\"y\"")
            ]
        );
        // Values without entities borrow the document.
        assert!(matches!(root.attrs[1].value, Cow::Borrowed(_)));
    }

    #[test]
    fn offsets_of_parts_only() {
        let whole = b"name a=\"1\"";
        assert_eq!(offset_in(whole, &whole[5..6]), Some(5));
        assert_eq!(offset_in(whole, &whole[..]), Some(0));
        assert_eq!(offset_in(&whole[5..], &whole[..4]), None);
        assert_eq!(offset_in(&whole[..4], &whole[2..6]), None);
    }

    #[test]
    fn seen_names_find_duplicates_before_and_after_switching_to_hashing() {
        let names: Vec<String> = (0..100).map(|i| format!("a{i}")).collect();
        let mut seen = SeenNames::default();
        for (offset, name) in names.iter().enumerate() {
            assert_eq!(seen.insert(name.as_bytes(), offset), None);
        }
        assert!(!seen.many.is_empty());
        // The earliest offset is reported, for a name from the list part and from the map part.
        assert_eq!(seen.insert(b"a3", 1000), Some(3));
        assert_eq!(seen.insert(b"a90", 1001), Some(90));
        seen.clear();
        assert_eq!(seen.many.capacity(), 0);
        assert_eq!(seen.insert(b"a3", 7), None);
        assert_eq!(seen.insert(b"a3", 8), Some(7));
    }

    /// Every attribute name the conversion asks a node for (a string literal right after `.attr(`,
    /// `.string(`, `.u32(`, ... in this file) is in `READ_ATTRIBUTES`: a name missing there would
    /// silently read as absent.
    #[test]
    fn every_attribute_the_conversion_reads_is_kept() {
        let source = include_str!("read.rs");
        let conversion = &source[source.find("fn read_model_description").unwrap()
            ..source.find("#[cfg(test)]").unwrap()];
        let accessors = [
            ".attr(",
            ".string(",
            ".required_string(",
            ".u32(",
            ".i32(",
            ".f64(",
            ".bool(",
            ".flag(",
            ".parsed(",
            ".required_parsed(",
        ];
        let mut asked = Vec::new();
        for accessor in accessors {
            for (at, _) in conversion.match_indices(accessor) {
                let rest = conversion[at + accessor.len()..].trim_start();
                if let Some(literal) = rest.strip_prefix('"') {
                    asked.push(&literal[..literal.find('"').unwrap()]);
                }
            }
        }
        assert!(asked.len() > 50, "the scan found only {asked:?}");
        for name in asked {
            assert!(
                READ_ATTRIBUTES.contains(&name),
                "{name} is read but not kept"
            );
        }
        // And `describe` names elements by these.
        for name in ["name", "index"] {
            assert!(READ_ATTRIBUTES.contains(&name));
        }
    }

    #[test]
    fn read_elements_nest_at_most_five_deep() {
        // From the root, follow every kept child name (all element names the conversion knows).
        let names = [
            "fmiModelDescription",
            "CoSimulation",
            "ModelExchange",
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure",
            "SourceFiles",
            "File",
            "Unit",
            "BaseUnit",
            "DisplayUnit",
            "SimpleType",
            "Real",
            "Integer",
            "Boolean",
            "String",
            "Enumeration",
            "Item",
            "Category",
            "ScalarVariable",
            "Outputs",
            "Derivatives",
            "InitialUnknowns",
            "Unknown",
        ];
        let mut level = vec!["fmiModelDescription"];
        let mut depth = 1;
        while !level.is_empty() {
            level = level
                .iter()
                .flat_map(|&parent| {
                    names
                        .into_iter()
                        .filter(move |&child| is_read_element(parent, child))
                })
                .collect();
            if !level.is_empty() {
                depth += 1;
            }
            assert!(depth <= 5, "kept elements nest deeper: {level:?}");
        }
        assert_eq!(depth, 5);
    }

    #[test]
    fn line_counter_counts_newlines_before_an_offset() {
        let text = "a\nb\n\nc";
        let mut lines = LineCounter::new(text);
        assert_eq!(lines.line_at(0), 1);
        assert_eq!(lines.line_at(2), 2);
        assert_eq!(lines.line_at(5), 4);
        // Going back recounts from the start.
        assert_eq!(lines.line_at(1), 1);
        assert_eq!(lines.line_at(1000), 4);
    }

    #[test]
    fn booleans_accept_words_and_digits_only() {
        assert_eq!(parse_bool("true"), Some(true));
        assert_eq!(parse_bool("1"), Some(true));
        assert_eq!(parse_bool("false"), Some(false));
        assert_eq!(parse_bool("0"), Some(false));
        assert_eq!(parse_bool("yes"), None);
        assert_eq!(parse_bool("True"), None);
    }

    #[test]
    fn index_lists_split_on_any_whitespace() {
        assert_eq!(parse_index_list(""), Some(vec![]));
        assert_eq!(parse_index_list(" 1\t2\n 30 "), Some(vec![1, 2, 30]));
        assert_eq!(parse_index_list("1 -2"), None);
    }
}
