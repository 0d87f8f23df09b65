//! A small element tree over quick-xml, with the line of every element.
//!
//! SSP files are small; reading them into a tree first keeps the SSD/SSV readers simple and
//! lenient: they look up the children they know by local name (any namespace prefix) and ignore
//! the rest (vendor annotations, geometry, metadata). Text content is dropped: SSP carries all its
//! data in attributes.

use std::collections::HashSet;
use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

use super::error::{Location, SystemError, SystemErrorKind};

/// An element: its name as written (`ssd:Connection`), its local name (`Connection`), its
/// attributes by local name (namespace declarations dropped), its children and its line.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub name: String,
    pub local: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    pub line: usize,
}

impl Element {
    /// The value of the attribute with this local name.
    pub fn attr(&self, local: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(name, _)| name == local)
            .map(|(_, value)| value.as_str())
    }

    /// The children with this local name.
    pub fn children_named<'a>(&'a self, local: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.local == local)
    }

    /// The first child with this local name.
    pub fn child(&self, local: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.local == local)
    }

    /// The first element with this local name in the subtree (depth first, self excluded).
    pub fn descendant(&self, local: &str) -> Option<&Element> {
        for child in &self.children {
            if child.local == local {
                return Some(child);
            }
            if let Some(found) = child.descendant(local) {
                return Some(found);
            }
        }
        None
    }

    /// The location of this element in `file`.
    pub fn location(&self, file: &Path) -> Location {
        Location::at(file, self.line, &self.name)
    }
}

/// Byte offset -> 1-based line.
struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i + 1),
        );
        Self { starts }
    }

    fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&start| start <= offset).max(1)
    }
}

/// Reads a whole file as UTF-8 text (a BOM is dropped): a regular file of at most
/// [`fmi_import::archive::MAX_XML_SIZE`] (256 MiB).
pub(crate) fn read_text(path: &Path) -> Result<String, SystemError> {
    let bytes = fmi_import::archive::read_xml_file(path).map_err(|source| {
        SystemError::new(
            Location::file(path),
            SystemErrorKind::Io {
                path: path.to_path_buf(),
                source,
            },
        )
    })?;
    let text = String::from_utf8(bytes)
        .map_err(|_| SystemError::new(Location::file(path), SystemErrorKind::NotUtf8))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// How deep elements may nest. Real SSP files nest fewer than 15 levels; the limit keeps the
/// recursive walks over the tree (lookups, drop) far from the stack's end on hostile input.
pub const MAX_DEPTH: usize = 256;

/// Parses `text` (the content of `file`) into its root element.
pub(crate) fn parse(text: &str, file: &Path) -> Result<Element, SystemError> {
    let lines = LineIndex::new(text);
    let mut reader = Reader::from_str(text);
    let config = reader.config_mut();
    config.trim_text(false);
    config.check_end_names = true;

    let xml_error = |offset: u64, message: String| {
        let line = lines.line(usize::try_from(offset).unwrap_or(usize::MAX));
        SystemError::new(
            Location {
                file: file.to_path_buf(),
                line: Some(line),
                element: None,
            },
            SystemErrorKind::Xml(message),
        )
    };

    // Elements being read (open start tags); the root is found when the stack empties.
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        // Whitespace is reported as text events (no trimming), so the position before an event
        // is the offset of its first byte: the `<` of a start tag.
        let offset = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader
            .read_event()
            .map_err(|e| xml_error(reader.error_position(), e.to_string()))?;
        match event {
            Event::Start(start) => {
                if stack.len() >= MAX_DEPTH {
                    return Err(xml_error(
                        offset as u64,
                        format!("elements nested deeper than {MAX_DEPTH} levels"),
                    ));
                }
                let element = element(&start, lines.line(offset))
                    .map_err(|message| xml_error(offset as u64, message))?;
                stack.push(element);
            }
            Event::Empty(start) => {
                let element = element(&start, lines.line(offset))
                    .map_err(|message| xml_error(offset as u64, message))?;
                attach(&mut stack, &mut root, element)
                    .map_err(|message| xml_error(offset as u64, message))?;
            }
            Event::End(_) => {
                if let Some(element) = stack.pop() {
                    attach(&mut stack, &mut root, element)
                        .map_err(|message| xml_error(offset as u64, message))?;
                }
            }
            Event::Text(text) => {
                let outside_root = stack.is_empty();
                if outside_root && !text.iter().all(|b| b.is_ascii_whitespace()) {
                    return Err(xml_error(
                        offset as u64,
                        "text outside the root element (not an XML document?)".to_string(),
                    ));
                }
            }
            Event::Eof => break,
            // Declarations, comments, CDATA, processing instructions, doctype: nothing to keep.
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(xml_error(
            text.len() as u64,
            format!("unexpected end of file: <{}> is not closed", open.name),
        ));
    }
    root.ok_or_else(|| {
        xml_error(
            0,
            "no root element (an empty file, or not an XML document)".to_string(),
        )
    })
}

/// Adds a finished element to its parent, or makes it the root.
fn attach(
    stack: &mut [Element],
    root: &mut Option<Element>,
    element: Element,
) -> Result<(), String> {
    match stack.last_mut() {
        Some(parent) => {
            parent.children.push(element);
            Ok(())
        }
        None if root.is_none() => {
            *root = Some(element);
            Ok(())
        }
        None => Err(format!(
            "a second root element <{}> (an XML document has one)",
            element.name
        )),
    }
}

fn element(start: &BytesStart<'_>, line: usize) -> Result<Element, String> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let local = String::from_utf8_lossy(start.local_name().as_ref()).into_owned();
    let mut attributes = Vec::new();
    // quick-xml's own duplicate check compares each attribute with all before it (quadratic in
    // their number); a set of the raw keys does the same in linear time.
    let mut seen = HashSet::new();
    for attribute in start.attributes().with_checks(false) {
        let attribute = attribute.map_err(|e| e.to_string())?;
        if !seen.insert(attribute.key.as_ref().to_vec()) {
            return Err(format!(
                "duplicate attribute {} on <{name}>",
                String::from_utf8_lossy(attribute.key.as_ref())
            ));
        }
        let key = attribute.key;
        let is_namespace_declaration = key.as_ref() == b"xmlns"
            || key
                .prefix()
                .is_some_and(|prefix| prefix.as_ref() == b"xmlns");
        if is_namespace_declaration {
            continue;
        }
        let value = attribute.unescape_value().map_err(|e| e.to_string())?;
        attributes.push((
            String::from_utf8_lossy(key.local_name().as_ref()).into_owned(),
            value.into_owned(),
        ));
    }
    Ok(Element {
        name,
        local,
        attributes,
        children: Vec::new(),
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_carry_their_line_and_local_names() {
        let text = "<?xml version=\"1.0\"?>\n<a:Root xmlns:a=\"urn:x\" a:k=\"v\">\n  <a:Child n=\"1\"/>\n\n  <Other>\n    <a:Child n=\"2\"></a:Child>\n  </Other>\n</a:Root>\n";
        let root = parse(text, Path::new("t.xml")).unwrap();
        assert_eq!(root.local, "Root");
        assert_eq!(root.name, "a:Root");
        assert_eq!(root.line, 2);
        assert_eq!(root.attributes, vec![("k".to_string(), "v".to_string())]);
        assert_eq!(root.children.len(), 2);
        assert_eq!(root.children[0].line, 3);
        assert_eq!(root.children[0].attr("n"), Some("1"));
        assert_eq!(root.children[1].line, 5);
        let nested = root.descendant("Child").unwrap();
        assert_eq!(nested.line, 3);
        assert_eq!(root.children[1].children[0].line, 6);
    }

    #[test]
    fn malformed_xml_reports_the_line() {
        let text = "<Root>\n  <A>\n  </B>\n</Root>\n";
        let error = parse(text, Path::new("bad.xml")).unwrap_err();
        assert!(matches!(error.kind(), SystemErrorKind::Xml(_)), "{error}");
        assert_eq!(error.location().line, Some(3), "{error}");
    }

    #[test]
    fn plain_text_is_not_xml() {
        let error = parse("hello, world\n", Path::new("t.txt")).unwrap_err();
        assert!(error.to_string().contains("not an XML document"), "{error}");
        let error = parse("", Path::new("t.txt")).unwrap_err();
        assert!(error.to_string().contains("no root element"), "{error}");
    }

    #[test]
    fn unclosed_root_is_an_error() {
        let error = parse("<Root>\n<A/>\n", Path::new("t.xml")).unwrap_err();
        assert!(error.to_string().contains("not closed"), "{error}");
    }

    #[test]
    fn deep_nesting_is_refused_with_its_line_not_a_stack_overflow() {
        let depth = 1_000_000;
        let text = format!("{}{}", "<a>".repeat(depth), "</a>".repeat(depth));
        // A small stack: a recursive reader or a recursive drop of the tree would overflow it.
        let result = std::thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(move || parse(&text, Path::new("deep.ssd")).map(|_| ()))
            .unwrap()
            .join()
            .unwrap();
        let message = result.unwrap_err().to_string();
        assert!(message.contains("nested deeper than 256"), "{message}");
        assert!(message.contains("deep.ssd:1"), "{message}");
    }

    #[test]
    fn nesting_up_to_the_limit_is_read() {
        let text = format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH));
        assert!(parse(&text, Path::new("t.ssd")).is_ok());
    }

    #[test]
    fn many_attributes_are_read_in_linear_time_and_duplicates_refused() {
        // 200,000 attributes: quick-xml's quadratic duplicate check took about 30 s on them; the
        // linear one finishes at once (no time is asserted: a quadratic reader would stall the
        // suite instead).
        let n = 200_000;
        let attributes: String = (0..n).map(|i| format!(" a{i}=\"{i}\"")).collect();
        let root = parse(&format!("<r{attributes}/>"), Path::new("t.ssd")).unwrap();
        assert_eq!(root.attributes.len(), n);
        assert_eq!(root.attr("a199999"), Some("199999"));
        let message = parse("<r a=\"1\" b=\"2\" a=\"3\"/>", Path::new("t.ssd"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("duplicate attribute a"), "{message}");
    }
}
