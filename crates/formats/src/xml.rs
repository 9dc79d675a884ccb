//! A small owned XML tree with source positions.
//!
//! Reading an `.osim`, an ExternalLoads file or a tool setup is done in two
//! steps, as rapier does for MJCF: this module turns text into a plain tree
//! of [`Element`]s that remember the line they started on, and the model
//! builder turns the tree into typed objects. Errors of the second step can
//! therefore name the element and its line, and version upgrades operate on
//! the tree, not on the model.

use std::borrow::Cow;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quick_xml::events::Event;
use quick_xml::Reader;

/// Something wrong with an XML document or with one of its elements.
#[derive(Debug, thiserror::Error)]
pub enum XmlError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{path}:{line}: malformed XML: {message}")]
    Syntax {
        /// File (or `<string>`).
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// What the XML reader said.
        message: String,
    },
    /// An element does not hold what was expected.
    #[error("{path}:{line}: <{tag}>: {message}")]
    Element {
        /// File (or `<string>`).
        path: PathBuf,
        /// 1-based line where the element starts.
        line: usize,
        /// Tag of the offending element.
        tag: String,
        /// What was expected.
        message: String,
    },
}

/// One element: tag, attributes, text content and children, with its line.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Tag name as written.
    pub tag: String,
    /// Attributes in document order.
    pub attributes: Vec<(String, String)>,
    /// Concatenated text content directly inside this element (trimmed).
    pub text: String,
    /// Child elements in document order.
    pub children: Vec<Element>,
    /// 1-based line where the start tag is.
    pub line: usize,
}

/// A parsed document: its root element and the file it came from.
#[derive(Debug, Clone)]
pub struct Document {
    /// The root element (e.g. `OpenSimDocument`).
    pub root: Element,
    /// Path the document was read from (`<string>` for in-memory text).
    pub path: PathBuf,
}

impl Document {
    /// Read and parse a file.
    pub fn read(path: &Path) -> Result<Self, XmlError> {
        let text = std::fs::read_to_string(path).map_err(|source| XmlError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parse text; `path` is used in error messages and to resolve `file=` includes.
    pub fn parse(text: &str, path: &Path) -> Result<Self, XmlError> {
        let root = parse_tree(text, path)?;
        Ok(Self {
            root,
            path: path.to_path_buf(),
        })
    }

    /// Build an error about `element` in this document.
    pub fn error(&self, element: &Element, message: impl Into<String>) -> XmlError {
        element_error(&self.path, element, message)
    }
}

/// Build an [`XmlError::Element`] for `element` of file `path`.
pub fn element_error(path: &Path, element: &Element, message: impl Into<String>) -> XmlError {
    XmlError::Element {
        path: path.to_path_buf(),
        line: element.line,
        tag: element.tag.clone(),
        message: message.into(),
    }
}

fn line_of(text: &str, byte: usize) -> usize {
    let end = byte.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Counts lines incrementally: element start positions only move forward,
/// so re-counting from the start of the text for every element would make
/// parsing quadratic in the file size.
struct LineCounter {
    pos: usize,
    line: usize,
}

impl LineCounter {
    fn at(&mut self, text: &str, byte: usize) -> usize {
        let end = byte.min(text.len());
        if end < self.pos {
            return line_of(text, end);
        }
        self.line += text.as_bytes()[self.pos..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.pos = end;
        self.line
    }
}

/// Deepest element nesting accepted. OpenSim documents nest about 15
/// levels; the tree's readers, writer and drop recurse, so a hostile or
/// corrupt file nested thousands deep must be refused rather than
/// overflow the stack.
pub const MAX_DEPTH: usize = 256;

fn parse_tree(text: &str, path: &Path) -> Result<Element, XmlError> {
    // quick-xml skips a BOM and counts positions after it; strip it so
    // positions index `text`.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = Reader::from_str(text);
    let mut lines = LineCounter { pos: 0, line: 1 };
    let syntax = |pos: usize, message: String| XmlError::Syntax {
        path: path.to_path_buf(),
        line: line_of(text, pos),
        message,
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let start = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| syntax(reader.error_position() as usize, e.to_string()))?;
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                return Err(syntax(
                    start,
                    format!("content after the root element: <{}>", e.name().0),
                ));
            }
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(event, Event::Empty(_));
                if stack.len() >= MAX_DEPTH {
                    return Err(syntax(
                        start,
                        format!(
                            "<{}> nested deeper than {MAX_DEPTH} elements; expected an OpenSim document",
                            e.name().0
                        ),
                    ));
                }
                let mut attributes = Vec::new();
                for attr in e.attributes() {
                    let attr = attr.map_err(|err| syntax(start, err.to_string()))?;
                    let value = attr
                        .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                        .map_err(|err| syntax(start, err.to_string()))?;
                    attributes.push((attr.key.0.to_string(), value.into_owned()));
                }
                // Byte slice, so a position off a char boundary cannot panic
                // (a leading BOM would otherwise cause one).
                let skip = text.as_bytes()[start.min(text.len())..]
                    .iter()
                    .take_while(|b| b.is_ascii_whitespace())
                    .count();
                let element = Element {
                    tag: e.name().0.to_string(),
                    attributes,
                    text: String::new(),
                    children: Vec::new(),
                    line: lines.at(text, start + skip),
                };
                if is_empty {
                    attach(&mut stack, &mut root, element);
                } else {
                    stack.push(element);
                }
            }
            Event::End(e) => {
                let Some(mut element) = stack.pop() else {
                    return Err(syntax(start, format!("unexpected </{}>", e.name().0)));
                };
                if element.tag != e.name().0 {
                    return Err(syntax(
                        start,
                        format!(
                            "</{}> closes <{}> opened on line {}",
                            e.name().0,
                            element.tag,
                            element.line
                        ),
                    ));
                }
                let trimmed = element.text.trim();
                if trimmed.len() != element.text.len() {
                    element.text = trimmed.to_string();
                }
                attach(&mut stack, &mut root, element);
            }
            Event::Text(t) => {
                if let Some(top) = stack.last_mut() {
                    top.text.push_str(&t.xml10_content());
                }
            }
            Event::CData(t) => {
                if let Some(top) = stack.last_mut() {
                    top.text.push_str(&t.xml10_content());
                }
            }
            Event::GeneralRef(r) => {
                if let Some(top) = stack.last_mut() {
                    let resolved: Cow<'_, str> = match r.resolve_char_ref() {
                        Ok(Some(c)) => Cow::Owned(c.to_string()),
                        _ => match &*r.xml10_content() {
                            "lt" => "<".into(),
                            "gt" => ">".into(),
                            "amp" => "&".into(),
                            "apos" => "'".into(),
                            "quot" => "\"".into(),
                            other => {
                                return Err(syntax(start, format!("unknown entity &{other};")))
                            }
                        },
                    };
                    top.text.push_str(&resolved);
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(XmlError::Syntax {
            path: path.to_path_buf(),
            line: line_of(text, text.len()),
            message: format!(
                "document ends inside <{}> opened on line {}",
                open.tag, open.line
            ),
        });
    }
    root.ok_or_else(|| XmlError::Syntax {
        path: path.to_path_buf(),
        line: 1,
        message: "no root element".into(),
    })
}

fn attach(stack: &mut [Element], root: &mut Option<Element>, element: Element) {
    match stack.last_mut() {
        Some(parent) => parent.children.push(element),
        None => *root = Some(element),
    }
}

impl Element {
    /// A new element with a tag and nothing else (for writers).
    pub fn new(tag: impl Into<String>) -> Self {
        Self {
            tag: tag.into(),
            attributes: Vec::new(),
            text: String::new(),
            children: Vec::new(),
            line: 0,
        }
    }

    /// Builder: set the text.
    pub fn with_text(mut self, text: impl Into<String>) -> Self {
        self.text = text.into();
        self
    }

    /// Builder: add an attribute.
    pub fn with_attr(mut self, key: impl Into<String>, value: impl Into<String>) -> Self {
        self.attributes.push((key.into(), value.into()));
        self
    }

    /// Builder: add a child.
    pub fn with_child(mut self, child: Element) -> Self {
        self.children.push(child);
        self
    }

    /// Add a child `<tag>text</tag>`.
    pub fn push_text_child(&mut self, tag: impl Into<String>, text: impl Into<String>) {
        self.children.push(Element::new(tag).with_text(text));
    }

    /// The value of an attribute.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The `name` attribute, or "" when absent.
    pub fn name(&self) -> &str {
        self.attr("name").unwrap_or("")
    }

    /// First child with this tag.
    pub fn child(&self, tag: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.tag == tag)
    }

    /// All children with this tag.
    pub fn children_named<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }

    /// Text of the first child with this tag.
    pub fn child_text(&self, tag: &str) -> Option<&str> {
        self.child(tag).map(|c| c.text.as_str())
    }

    /// Depth-first search for the first descendant (or self) with this tag.
    pub fn find(&self, tag: &str) -> Option<&Element> {
        if self.tag == tag {
            return Some(self);
        }
        self.children.iter().find_map(|c| c.find(tag))
    }

    /// Serialize as indented XML (one tab per level, as OpenSim writes).
    pub fn write_to(&self, out: &mut String, depth: usize) {
        let indent = "\t".repeat(depth);
        let _ = write!(out, "{indent}<{}", self.tag);
        for (k, v) in &self.attributes {
            let _ = write!(out, " {k}=\"{}\"", escape(v));
        }
        if self.children.is_empty() && self.text.is_empty() {
            out.push_str(" />\n");
            return;
        }
        out.push('>');
        if self.children.is_empty() {
            out.push_str(&escape(&self.text));
        } else {
            out.push('\n');
            if !self.text.is_empty() {
                let _ = writeln!(out, "{indent}\t{}", escape(&self.text));
            }
            for child in &self.children {
                child.write_to(out, depth + 1);
            }
            out.push_str(&indent);
        }
        let _ = writeln!(out, "</{}>", self.tag);
    }

    /// Serialize a whole document with an XML declaration.
    pub fn to_document_string(&self) -> String {
        let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n");
        self.write_to(&mut out, 0);
        out
    }
}

/// Escape the five XML special characters.
pub fn escape(text: &str) -> Cow<'_, str> {
    if !text.contains(['<', '>', '&', '"', '\'']) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

/// Parse one OpenSim number: accepts `Inf`, `-Inf`, `Infinity`, `NaN`, `1e-005`.
pub fn parse_f64(token: &str) -> Option<f64> {
    let t = token.trim();
    if let Ok(v) = t.parse::<f64>() {
        return Some(v);
    }
    let (sign, body) = match t.strip_prefix('-') {
        Some(rest) => (-1.0, rest),
        None => (1.0, t.strip_prefix('+').unwrap_or(t)),
    };
    match body.to_ascii_lowercase().as_str() {
        "inf" | "infinity" | "1.#inf" => Some(sign * f64::INFINITY),
        "nan" | "-nan" | "1.#ind" | "nan(ind)" => Some(f64::NAN),
        _ => None,
    }
}

/// Parse whitespace-separated numbers.
pub fn parse_f64_list(text: &str) -> Option<Vec<f64>> {
    text.split_whitespace().map(parse_f64).collect()
}

/// Typed accessors that produce positioned errors.
pub struct Reading<'a> {
    /// File being read (for messages).
    pub path: &'a Path,
}

impl Reading<'_> {
    /// Error about an element.
    pub fn error(&self, element: &Element, message: impl Into<String>) -> XmlError {
        element_error(self.path, element, message)
    }

    /// The number held by `element`.
    pub fn f64(&self, element: &Element) -> Result<f64, XmlError> {
        parse_f64(&element.text).ok_or_else(|| {
            self.error(
                element,
                format!("expected a number, found {:?}", element.text),
            )
        })
    }

    /// The numbers held by `element`, exactly `n` of them.
    pub fn f64_n<const N: usize>(&self, element: &Element) -> Result<[f64; N], XmlError> {
        let values = parse_f64_list(&element.text).ok_or_else(|| {
            self.error(
                element,
                format!("expected {N} numbers, found {:?}", element.text),
            )
        })?;
        values.try_into().map_err(|v: Vec<f64>| {
            self.error(
                element,
                format!(
                    "expected {N} numbers, found {} in {:?}",
                    v.len(),
                    element.text
                ),
            )
        })
    }

    /// Any count of numbers held by `element`.
    pub fn f64_vec(&self, element: &Element) -> Result<Vec<f64>, XmlError> {
        parse_f64_list(&element.text).ok_or_else(|| {
            self.error(
                element,
                format!("expected numbers, found {:?}", element.text),
            )
        })
    }

    /// A boolean (`true`/`false`, also `1`/`0`).
    pub fn bool(&self, element: &Element) -> Result<bool, XmlError> {
        match element.text.trim().to_ascii_lowercase().as_str() {
            "true" | "1" | "yes" => Ok(true),
            "false" | "0" | "no" => Ok(false),
            other => Err(self.error(element, format!("expected true or false, found {other:?}"))),
        }
    }

    /// Optional child number, `default` when absent.
    pub fn child_f64_or(&self, parent: &Element, tag: &str, default: f64) -> Result<f64, XmlError> {
        parent.child(tag).map_or(Ok(default), |c| self.f64(c))
    }

    /// Optional child boolean, `default` when absent or empty.
    pub fn child_bool_or(
        &self,
        parent: &Element,
        tag: &str,
        default: bool,
    ) -> Result<bool, XmlError> {
        match parent.child(tag) {
            Some(c) if !c.text.trim().is_empty() => self.bool(c),
            _ => Ok(default),
        }
    }

    /// Required child element.
    pub fn required<'e>(&self, parent: &'e Element, tag: &str) -> Result<&'e Element, XmlError> {
        parent
            .child(tag)
            .ok_or_else(|| self.error(parent, format!("missing <{tag}>")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_text() {
        let doc = Document::parse(
            "<?xml version=\"1.0\"?>\n<A x=\"1\">\n  <B>  3 4 5 </B>\n  <C/>\n</A>\n",
            Path::new("t.xml"),
        )
        .unwrap();
        assert_eq!(doc.root.tag, "A");
        assert_eq!(doc.root.line, 2);
        assert_eq!(doc.root.attr("x"), Some("1"));
        let b = doc.root.child("B").unwrap();
        assert_eq!(b.line, 3);
        assert_eq!(b.text, "3 4 5");
        assert_eq!(doc.root.child("C").unwrap().line, 4);
        let r = Reading {
            path: Path::new("t.xml"),
        };
        assert_eq!(r.f64_n::<3>(b).unwrap(), [3.0, 4.0, 5.0]);
        let err = r.f64_n::<2>(b).unwrap_err().to_string();
        assert!(
            err.contains("t.xml:3") && err.contains("expected 2 numbers"),
            "{err}"
        );
    }

    #[test]
    fn truncated_document_is_an_error_with_a_line() {
        let err = Document::parse("<A>\n<B>\n", Path::new("bad.xml")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("bad.xml:"), "{msg}");
    }

    #[test]
    fn mismatched_close_names_both_tags() {
        let err = Document::parse("<A>\n<B></C>\n</A>", Path::new("m.xml")).unwrap_err();
        assert!(err.to_string().contains("m.xml:2"), "{err}");
    }

    #[test]
    fn leading_bom_and_odd_bytes_do_not_panic() {
        let _ = Document::parse("\u{feff}1<\u{6}\u{4}|>", Path::new("f.xml"));
        let doc = Document::parse("\u{feff}<A>\n<B/></A>", Path::new("f.xml")).unwrap();
        assert_eq!(doc.root.child("B").unwrap().line, 2);
    }

    #[test]
    fn absurd_nesting_is_an_error_not_a_stack_overflow() {
        let depth = 100_000;
        let text = format!("{}{}", "<a>".repeat(depth), "</a>".repeat(depth));
        let e = Document::parse(&text, Path::new("deep.xml")).unwrap_err();
        let message = e.to_string();
        assert!(
            message.contains("deep.xml") && message.contains("nested deeper"),
            "{message}"
        );
        let ok = format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH));
        assert!(Document::parse(&ok, Path::new("ok.xml")).is_ok());
    }

    #[test]
    fn opensim_numbers() {
        assert_eq!(parse_f64("Inf"), Some(f64::INFINITY));
        assert_eq!(parse_f64("-Infinity"), Some(f64::NEG_INFINITY));
        assert!(parse_f64("NaN").unwrap().is_nan());
        assert_eq!(parse_f64("1e-005"), Some(1e-5));
        assert_eq!(parse_f64("abc"), None);
    }

    #[test]
    fn write_then_read_is_identity() {
        let e = Element::new("Root")
            .with_attr("name", "a&b")
            .with_child(Element::new("x").with_text("1 2 <3>"))
            .with_child(Element::new("empty"));
        let text = e.to_document_string();
        let back = Document::parse(&text, Path::new("w.xml")).unwrap().root;
        assert_eq!(back.attr("name"), Some("a&b"));
        assert_eq!(back.child_text("x"), Some("1 2 <3>"));
        assert!(back.child("empty").is_some());
    }
}
