//! The element tree both readers (FMI 2.0 in `read.rs`, FMI 3.0 in `fmi3/read.rs`) build from a
//! document: one pass of quick-xml's event reader with explicit stacks (nothing recurses),
//! duplicate attributes found by hashing, line numbers counted forward once, and only the
//! elements and attributes a [`Schema`] names kept (borrowing their text from the document).
//! The typed accessors of [`Node`] turn attribute values into numbers, booleans and lists, and
//! a value that does not parse into an error with its line.

use std::borrow::Cow;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

use quick_xml::events::attributes::{AttrError, Attributes};
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

use crate::error::{ReadError, ReadErrorKind};
use crate::read::MAX_NESTING_DEPTH;

/// What a reader converts: which child elements of which parents it looks at, and the names of
/// the attributes it reads. Everything else is skipped while parsing (its syntax is still
/// checked) and costs no memory.
pub(crate) struct Schema {
    /// Whether the conversion reads a `child` element of a `parent` element. The pairs must form
    /// no cycle, so that the kept tree has a bounded depth whatever the document.
    pub(crate) is_read_element: fn(parent: &str, child: &str) -> bool,
    /// Every attribute name the conversion reads, of any element.
    pub(crate) attributes: &'static [&'static str],
}

impl Schema {
    fn attribute_name(&self, key: &[u8]) -> Option<&'static str> {
        self.attributes
            .iter()
            .copied()
            .find(|name| name.as_bytes() == key)
    }
}

/// One attribute that the conversion reads, with the line it starts on. Its value borrows the
/// document unless it had to be unescaped.
pub(crate) struct Attr<'a> {
    pub(crate) name: &'static str,
    pub(crate) value: Cow<'a, str>,
    pub(crate) line: u32,
}

/// One element of the tree (text, comments and the like are dropped). Only the elements and
/// attributes that the conversion reads are kept (see [`Schema`]), so the tree is as shallow as
/// the schema's pairs allow and vendor annotations cost no memory however large they are.
pub(crate) struct Node<'a> {
    pub(crate) name: &'a str,
    pub(crate) line: u32,
    pub(crate) attrs: Vec<Attr<'a>>,
    pub(crate) children: Vec<Node<'a>>,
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

pub(crate) fn not_xml(line: u32, message: impl Into<String>) -> ReadError {
    ReadError::new(Some(line), None, ReadErrorKind::NotXml(message.into()))
}

/// Parses the document into an element tree, checking well-formedness. A loop over quick-xml's
/// events with explicit stacks: nothing recurses, whatever the nesting.
pub(crate) fn parse_tree<'a>(xml: &'a str, schema: &'static Schema) -> Result<Node<'a>, ReadError> {
    let mut reader = Reader::from_str(xml);
    let mut tree = TreeBuilder {
        xml,
        lines: LineCounter::new(xml),
        open_names: Vec::new(),
        open: Vec::new(),
        root: None,
        seen: SeenNames::default(),
        schema,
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
    schema: &'static Schema,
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
                    .is_some_and(|parent| (self.schema.is_read_element)(parent.name, name)));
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
            if keep && let Some(name) = self.schema.attribute_name(key) {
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

impl Node<'_> {
    pub(crate) fn attr(&self, name: &str) -> Option<&Attr<'_>> {
        self.attrs.iter().find(|attr| attr.name == name)
    }

    pub(crate) fn child(&self, name: &str) -> Option<&Node<'_>> {
        self.children.iter().find(|child| child.name == name)
    }

    pub(crate) fn children_named<'n>(
        &'n self,
        name: &'n str,
    ) -> impl Iterator<Item = &'n Node<'n>> + 'n {
        self.children.iter().filter(move |child| child.name == name)
    }

    /// The element as a short tag for messages: `<ScalarVariable name="x">`, `<Unknown index="3">`.
    pub(crate) fn describe(&self) -> String {
        let key = ["name", "index"].into_iter().find_map(|key| self.attr(key));
        match key {
            Some(attr) => format!("<{} {}=\"{}\">", self.name, attr.name, attr.value),
            None => format!("<{}>", self.name),
        }
    }

    pub(crate) fn error(&self, line: u32, kind: ReadErrorKind) -> ReadError {
        ReadError::new(Some(line), Some(self.describe()), kind)
    }

    pub(crate) fn string(&self, name: &str) -> Option<String> {
        self.attr(name).map(|attr| attr.value.as_ref().to_owned())
    }

    pub(crate) fn required_string(&self, name: &'static str) -> Result<String, ReadError> {
        self.string(name).ok_or_else(|| {
            self.error(
                self.line,
                ReadErrorKind::MissingAttribute { attribute: name },
            )
        })
    }

    /// An optional attribute parsed by `parse`; a value that does not parse is an error.
    pub(crate) fn parsed<T>(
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

    pub(crate) fn required_parsed<T>(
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

    pub(crate) fn u32(&self, name: &'static str) -> Result<Option<u32>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "an unsigned integer")
    }

    pub(crate) fn i32(&self, name: &'static str) -> Result<Option<i32>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "a 32-bit integer")
    }

    pub(crate) fn f64(&self, name: &'static str) -> Result<Option<f64>, ReadError> {
        self.parsed(name, |text| text.parse().ok(), "a number")
    }

    pub(crate) fn bool(&self, name: &'static str) -> Result<Option<bool>, ReadError> {
        self.parsed(name, parse_bool, "a boolean (true, false, 1 or 0)")
    }

    pub(crate) fn flag(&self, name: &'static str) -> Result<bool, ReadError> {
        Ok(self.bool(name)?.unwrap_or(false))
    }
}

/// xs:boolean: "true", "false", "1", "0".
pub(crate) fn parse_bool(text: &str) -> Option<bool> {
    match text {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

pub(crate) fn parse_index_list(text: &str) -> Option<Vec<u32>> {
    text.split_ascii_whitespace()
        .map(|item| item.parse().ok())
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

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
