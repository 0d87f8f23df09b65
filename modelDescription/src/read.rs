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

use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

use crate::error::{ReadError, ReadErrorKind};
use crate::types::*;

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
    /// The text must already be decoded (the caller turns the file's bytes into a `&str`; the
    /// encoding named in the XML declaration is not looked at).
    pub fn from_xml(xml: &str) -> Result<ModelDescription, ReadError> {
        let root = parse_tree(xml)?;
        read_model_description(&root)
    }
}

/// One attribute with the line it starts on.
struct Attr {
    name: String,
    value: String,
    line: u32,
}

/// One element of the tree (text, comments and the like are dropped).
struct Node {
    name: String,
    line: u32,
    attrs: Vec<Attr>,
    children: Vec<Node>,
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

/// Parses the document into an element tree, checking well-formedness.
fn parse_tree(xml: &str) -> Result<Node, ReadError> {
    let mut reader = Reader::from_str(xml);
    let mut lines = LineCounter::new(xml);
    let mut open: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let event_start = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(error) => {
                return Err(not_xml(
                    lines.line_at(reader.error_position()),
                    error.to_string(),
                ));
            }
        };
        match event {
            Event::Start(tag) => {
                let node = make_node(&tag, event_start, &mut lines)?;
                if open.is_empty() && root.is_some() {
                    return Err(not_xml(
                        node.line,
                        format!("a second root element <{}>", node.name),
                    ));
                }
                open.push(node);
            }
            Event::Empty(tag) => {
                let node = make_node(&tag, event_start, &mut lines)?;
                attach(node, &mut open, &mut root)?;
            }
            Event::End(_) => {
                // quick-xml has checked that the end tag matches the innermost open element.
                if let Some(node) = open.pop() {
                    attach(node, &mut open, &mut root)?;
                }
            }
            Event::Text(text) => {
                if open.is_empty() && !text.iter().all(u8::is_ascii_whitespace) {
                    return Err(not_xml(
                        lines.line_at(event_start),
                        "text outside the root element",
                    ));
                }
            }
            Event::CData(_) => {
                if open.is_empty() {
                    return Err(not_xml(
                        lines.line_at(event_start),
                        "CDATA outside the root element",
                    ));
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(unclosed) = open.last() {
        return Err(not_xml(
            lines.line_at(u64::try_from(xml.len()).unwrap_or(u64::MAX)),
            format!(
                "the document ends before <{}> (opened on line {}) is closed",
                unclosed.name, unclosed.line
            ),
        ));
    }
    root.ok_or_else(|| not_xml(lines.line_at(0), "the document has no root element"))
}

/// Hangs a complete element under its parent, or makes it the root.
fn attach(node: Node, open: &mut [Node], root: &mut Option<Node>) -> Result<(), ReadError> {
    if let Some(parent) = open.last_mut() {
        parent.children.push(node);
    } else if root.is_some() {
        return Err(not_xml(
            node.line,
            format!("a second root element <{}>", node.name),
        ));
    } else {
        *root = Some(node);
    }
    Ok(())
}

fn make_node(
    tag: &BytesStart<'_>,
    tag_start: u64,
    lines: &mut LineCounter<'_>,
) -> Result<Node, ReadError> {
    let line = lines.line_at(tag_start);
    let name = String::from_utf8_lossy(tag.name().as_ref()).into_owned();
    // Where each attribute starts inside the tag, for its line number (multi-line tags are common:
    // Dymola and the Reference FMUs put one attribute per line).
    let offsets = attribute_offsets(tag);
    let mut attrs = Vec::new();
    for (position, attribute) in tag.attributes().enumerate() {
        let attribute = attribute.map_err(|error| not_xml(line, format!("<{name}>: {error}")))?;
        let value = attribute
            .unescape_value()
            .map_err(|error| not_xml(line, format!("<{name}>: {error}")))?
            .into_owned();
        let attribute_line = match offsets.get(position) {
            // +1 for the '<' that the tag's content does not include.
            Some(&offset) => lines.line_at(tag_start + 1 + offset as u64),
            None => line,
        };
        attrs.push(Attr {
            name: String::from_utf8_lossy(attribute.key.as_ref()).into_owned(),
            value,
            line: attribute_line,
        });
    }
    Ok(Node {
        name,
        line,
        attrs,
        children: Vec::new(),
    })
}

/// Byte offsets of the attribute names inside a tag's content (`name a="1" b='2'`), in order.
/// The attributes themselves are parsed (and checked) by quick-xml; this only locates them.
fn attribute_offsets(tag: &[u8]) -> Vec<usize> {
    let is_space = |byte: u8| byte.is_ascii_whitespace();
    let mut offsets = Vec::new();
    let mut i = 0;
    while i < tag.len() && !is_space(tag[i]) {
        i += 1;
    }
    loop {
        while i < tag.len() && is_space(tag[i]) {
            i += 1;
        }
        if i >= tag.len() || tag[i] == b'/' {
            break;
        }
        offsets.push(i);
        while i < tag.len() && tag[i] != b'"' && tag[i] != b'\'' {
            i += 1;
        }
        if i >= tag.len() {
            break;
        }
        let quote = tag[i];
        i += 1;
        while i < tag.len() && tag[i] != quote {
            i += 1;
        }
        i += 1;
    }
    offsets
}

impl Node {
    fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|attr| attr.name == name)
    }

    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|child| child.name == name)
    }

    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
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
        self.attr(name).map(|attr| attr.value.clone())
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
                    value: attr.value.clone(),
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
                found: root.name.clone(),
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
fn type_element(node: &Node) -> Result<&Node, ReadError> {
    node.children
        .iter()
        .find(|child| TYPE_ELEMENTS.contains(&child.name.as_str()))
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
    Ok(match element.name.as_str() {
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
    Ok(match element.name.as_str() {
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
mod tests {
    use super::*;

    #[test]
    fn attribute_offsets_find_each_name_even_with_tricky_values() {
        let tag = br#"ScalarVariable name="a b=c" valueReference = '1'
            description="x=&quot;y&quot;"/"#;
        let offsets = attribute_offsets(tag);
        let names: Vec<&[u8]> = offsets
            .iter()
            .map(|&offset| &tag[offset..offset + 4])
            .collect();
        assert_eq!(names, vec![&b"name"[..], b"valu", b"desc"]);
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
