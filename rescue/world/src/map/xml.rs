//! What the GML and scenario readers share: a streaming walk down an XML file's element tree,
//! built on quick-xml's reader over a [`Utf8Stream`]. Elements and attributes are matched by
//! namespace URI ([`Scopes`] resolves prefixes as the tags go by, which costs less than
//! quick-xml's own resolver, a second pass over every tag's attributes), since files differ in
//! prefixes and some redeclare them on every element. Only the current start tag is held, so
//! memory does not grow with the file.
//!
//! The walk is as strict as a parser that builds the whole document: one root, matching tags,
//! declared prefixes, known entities, unique attributes, only characters XML allows, and all of
//! the file UTF-8. Faults are noted at their byte offset and located (line, column) only when
//! reported. A reader's own error (a bad id, say) stops its walk, but not the check of the rest
//! of the file: a file that is not UTF-8 is reported as such first, then malformed XML, and
//! only then what the reader found, so that the first fix asked for is the one that counts.

use super::namespaces::{self, Ns, Scopes};
use super::source::Source;
use super::utf8_stream::{NotUtf8, Utf8Stream};
use super::xml_syntax;
use crate::error::{Error, Result};
use quick_xml::errors::{Error as QuickError, IllFormedError, SyntaxError};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::io::Read;
use std::ops::Range;

/// An attribute of the current start tag: ranges into [`Tag::text`].
struct Attribute {
    ns: Ns,
    local: Range<usize>,
    value: Range<usize>,
}

/// The current start tag, copied out of the parser's buffer.
struct Tag {
    offset: u64,
    ns: Ns,
    /// The name as written, its local part, and the attributes' local names and values.
    text: Vec<u8>,
    written: Range<usize>,
    local: Range<usize>,
    attributes: Vec<Attribute>,
}

impl Tag {
    /// Text of the tag (UTF-8: the stream checked it).
    fn str(&self, range: &Range<usize>) -> &str {
        std::str::from_utf8(&self.text[range.clone()]).unwrap_or_default()
    }
}

/// One event of the walk.
enum Step {
    Start {
        empty: bool,
    },
    End,
    /// Character data, or (`Char`) an entity reference and what it stands for.
    Text,
    Char(char),
    /// A comment, a processing instruction or the XML declaration.
    Other,
    Eof,
}

type Parser<'s> = Reader<Utf8Stream<Box<dyn Read + 's>>>;

/// Reads one XML file; see the module documentation.
pub(crate) struct XmlReader<'s> {
    parser: Parser<'s>,
    buf: Vec<u8>,
    state: State<'s>,
}

/// Everything but the parser and its buffer, which an event borrows while it is checked.
struct State<'s> {
    source: Source<'s>,
    tag: Tag,
    /// The attributes of the tag being read.
    spans: Vec<xml_syntax::Span>,
    scopes: Scopes,
    /// The text of the last element read with [`XmlReader::text`].
    text: String,
    /// Open elements, the current one included.
    depth: usize,
    /// The current element was written `<a/>`: its end is still to be reported.
    empty_pending: bool,
    root_seen: bool,
    /// The parser's offsets leave out a byte order mark; this puts it back.
    shift: u64,
    /// The first fault of the XML itself, once found: nothing more is parsed after it.
    fault: Option<Fault>,
}

/// A fault of the file rather than of what it says.
enum Fault {
    /// Not XML, at this offset.
    Malformed { offset: u64, message: String },
    /// A byte that is not UTF-8, at this offset.
    NotUtf8(u64),
    /// The file could not be read.
    Io(std::io::Error),
}

/// The result of a step of a walk.
pub(crate) type Walk<T> = std::result::Result<T, Stop>;

/// Why a walk stopped early.
#[derive(Debug)]
pub(crate) enum Stop {
    /// The XML itself is broken; the fault is kept in the reader and reported by [`read`].
    Malformed,
    /// What the file says is wrong (boxed: every step of a walk returns a `Walk`, which stays
    /// small this way).
    Invalid(Box<Error>),
}

impl From<Error> for Stop {
    fn from(e: Error) -> Stop {
        Stop::Invalid(Box::new(e))
    }
}

/// Walks `source` with `walk`, which is handed the reader at the root element; then checks the
/// rest of the file and reports the first fault by the order in the module documentation.
pub(crate) fn read<'s, T>(
    source: Source<'s>,
    namespaces: &'static [&'static str],
    walk: impl FnOnce(&mut XmlReader<'s>) -> Walk<T>,
) -> Result<T> {
    let mut xml = XmlReader::open(source, namespaces)?;
    let walked = xml.root().and_then(|()| walk(&mut xml));
    if xml.state.fault.is_none() {
        // Whatever the walk left, up to the end of the file, must still be XML.
        let _ = xml.finish();
    }
    let stream = xml.parser.get_mut();
    stream.drain();
    let state = &mut xml.state;
    if let Some(offset) = stream.invalid_at() {
        return Err(state.malformed(offset, NotUtf8.to_string()));
    }
    match state.fault.take() {
        Some(Fault::Io(source)) => Err(Error::Io { path: state.source.path.to_path_buf(), source }),
        Some(Fault::NotUtf8(offset)) => Err(state.malformed(offset, NotUtf8.to_string())),
        Some(Fault::Malformed { offset, message }) => Err(state.malformed(offset, message)),
        None => match walked {
            Ok(value) => Ok(value),
            Err(Stop::Invalid(e)) => Err(*e),
            // A fault is always kept before the walk is stopped for it.
            Err(Stop::Malformed) => Err(state.source.file_error("malformed XML")),
        },
    }
}

impl<'s> XmlReader<'s> {
    fn open(source: Source<'s>, namespaces: &'static [&'static str]) -> Result<XmlReader<'s>> {
        let mut parser = Reader::from_reader(Utf8Stream::new(source.open()?));
        // A comment with "--" inside is not XML.
        parser.config_mut().check_comments = true;
        let tag = Tag { offset: 0, ns: Ns::None, text: Vec::new(), written: 0..0, local: 0..0, attributes: Vec::new() };
        Ok(XmlReader {
            parser,
            buf: Vec::with_capacity(1 << 12),
            state: State {
                source,
                tag,
                spans: Vec::new(),
                scopes: Scopes::new(namespaces),
                text: String::new(),
                depth: 0,
                empty_pending: false,
                root_seen: false,
                shift: 0,
                fault: None,
            },
        })
    }

    /// The file being read.
    pub fn source(&self) -> &Source<'s> {
        &self.state.source
    }

    /// Reads up to the root element's start tag, which becomes the current element.
    fn root(&mut self) -> Walk<()> {
        loop {
            match self.step()? {
                Step::Start { empty } => {
                    self.state.depth = 1;
                    self.state.empty_pending = empty;
                    return Ok(());
                }
                Step::Text | Step::Char(_) | Step::Other => {}
                Step::End | Step::Eof => return Err(self.state.fail(0, "the document does not have a root node")),
            }
        }
    }

    /// Reads up to the next child element of the current element, which then becomes the
    /// current one and must be walked to its end ([`XmlReader::child`] until `None`) or
    /// skipped. `None` when the current element ends: its parent is current again. Returns the
    /// child's offset, to locate errors.
    pub fn child(&mut self) -> Walk<Option<u64>> {
        if self.state.close_empty() {
            return Ok(None);
        }
        loop {
            match self.step()? {
                Step::Start { empty } => {
                    self.state.depth += 1;
                    self.state.empty_pending = empty;
                    return Ok(Some(self.state.tag.offset));
                }
                Step::End => {
                    self.state.depth -= 1;
                    return Ok(None);
                }
                Step::Text | Step::Char(_) | Step::Other => {}
                Step::Eof => return Err(self.unclosed()),
            }
        }
    }

    /// Skips the rest of the current element: its parent is current again.
    pub fn skip(&mut self) -> Walk<()> {
        if self.state.close_empty() {
            return Ok(());
        }
        let mut nested = 0usize;
        loop {
            match self.step()? {
                Step::Start { empty: false } => nested += 1,
                Step::End if nested == 0 => {
                    self.state.depth -= 1;
                    return Ok(());
                }
                Step::End => nested -= 1,
                Step::Start { empty: true } | Step::Text | Step::Char(_) | Step::Other => {}
                Step::Eof => return Err(self.unclosed()),
            }
        }
    }

    /// Skips the rest of the elements open below `depth` (the root is at depth 1).
    pub fn leave_to(&mut self, depth: usize) -> Walk<()> {
        while self.state.depth > depth {
            self.skip()?;
        }
        Ok(())
    }

    /// The offset of the current element's start tag, once it has been returned and before
    /// its children are read.
    pub fn offset(&self) -> u64 {
        self.state.tag.offset
    }

    /// The text at the start of the current element (up to its first child element, comment
    /// or processing instruction), entities replaced; the rest of the element is skipped.
    pub fn text(&mut self) -> Walk<&str> {
        self.state.text.clear();
        if !self.state.close_empty() {
            let mut leading = true;
            let mut nested = 0usize;
            loop {
                self.buf.clear();
                let before = self.parser.buffer_position();
                let event = self.parser.read_event_into(&mut self.buf);
                let state = &mut self.state;
                if leading && nested == 0 {
                    let text = match &event {
                        Ok(Event::Text(t)) => t.xml10_content().ok(),
                        Ok(Event::CData(t)) => t.xml10_content().ok(),
                        _ => None,
                    };
                    state.text.push_str(text.as_deref().unwrap_or(""));
                }
                match state.handle(&self.parser, before, event)? {
                    Step::Start { empty } => {
                        leading = false;
                        if !empty {
                            nested += 1;
                        }
                    }
                    Step::End if nested == 0 => {
                        state.depth -= 1;
                        break;
                    }
                    Step::End => nested -= 1,
                    Step::Char(c) if leading && nested == 0 => state.text.push(c),
                    Step::Text | Step::Char(_) => {}
                    Step::Other => leading = false,
                    Step::Eof => return Err(self.unclosed()),
                }
            }
        }
        Ok(&self.state.text)
    }

    /// Whether the current element is `name` in namespace `ns`.
    pub fn is(&self, ns: &str, name: &str) -> bool {
        let tag = &self.state.tag;
        tag.ns.is(ns) && tag.text[tag.local.clone()] == *name.as_bytes()
    }

    /// Whether the current element is in namespace `ns`.
    pub fn in_namespace(&self, ns: &str) -> bool {
        self.state.tag.ns.is(ns)
    }

    /// The current element's name without its prefix.
    pub fn local_name(&self) -> &str {
        self.state.tag.str(&self.state.tag.local)
    }

    /// The current element's name as written, with its prefix.
    pub fn written_name(&self) -> &str {
        self.state.tag.str(&self.state.tag.written)
    }

    /// The value of the current element's attribute `name` in namespace `ns` (`None`: an
    /// attribute without a prefix), entities replaced and white space normalised.
    pub fn attribute(&self, ns: Option<&str>, name: &str) -> Option<&str> {
        let tag = &self.state.tag;
        let a = tag.attributes.iter().find(|a| {
            tag.text[a.local.clone()] == *name.as_bytes() && ns.map_or(a.ns == Ns::None, |uri| a.ns.is(uri))
        })?;
        Some(tag.str(&a.value))
    }

    /// After the walk: the rest of the root element, then only comments, processing
    /// instructions and white space.
    fn finish(&mut self) -> Walk<()> {
        self.leave_to(0)?;
        loop {
            match self.step()? {
                Step::Eof => return Ok(()),
                Step::Text | Step::Char(_) | Step::Other => {}
                // `handle` rejects a second root and stray end tags before they get here.
                Step::Start { .. } | Step::End => return Err(Stop::Malformed),
            }
        }
    }

    /// The offset in the file where the parser stands.
    fn position(&self) -> u64 {
        self.parser.buffer_position() + self.state.shift
    }

    /// Reads one event and checks it.
    fn step(&mut self) -> Walk<Step> {
        self.buf.clear();
        let before = self.parser.buffer_position();
        let event = self.parser.read_event_into(&mut self.buf);
        self.state.handle(&self.parser, before, event)
    }

    /// The file ended inside the root element.
    fn unclosed(&mut self) -> Stop {
        let end = self.position();
        self.state.fail(end, "the root node was opened but never closed")
    }
}

impl State<'_> {
    /// Ends the current element if it was written `<a/>`.
    fn close_empty(&mut self) -> bool {
        if std::mem::take(&mut self.empty_pending) {
            self.depth -= 1;
            true
        } else {
            false
        }
    }

    /// Checks an event that started at the parser's offset `before`: what a document allows
    /// where it stands.
    fn handle(&mut self, parser: &Parser, before: u64, event: quick_xml::Result<Event<'_>>) -> Walk<Step> {
        if before == 0 {
            // The parser has just skipped the byte order mark, if there is one.
            self.shift = parser.get_ref().bom_len();
        }
        let before = before + self.shift;
        let event = match event {
            Ok(event) => event,
            Err(e) => return Err(self.parse_error(parser, e)),
        };
        let outside = self.depth == 0;
        let step = match event {
            Event::Start(_) | Event::Empty(_) if outside && self.root_seen => {
                return Err(self.fail(before, "unknown token"));
            }
            Event::Start(start) => {
                self.read_tag(before, &start, false)?;
                Step::Start { empty: false }
            }
            Event::Empty(start) => {
                self.read_tag(before, &start, true)?;
                Step::Start { empty: true }
            }
            // After "<?xml".
            Event::Decl(decl) if before <= self.shift => {
                let content = decl.get(3..).unwrap_or_default();
                xml_syntax::declaration(content).map_err(|(i, m)| self.fail(before + 5 + i as u64, m))?;
                Step::Other
            }
            Event::PI(pi) => {
                xml_syntax::target(&pi).map_err(|(i, m)| self.fail(before + 2 + i as u64, m))?;
                Step::Other
            }
            Event::End(_) => {
                self.scopes.close();
                Step::End
            }
            Event::Text(text) if outside && !text.iter().all(|b| b.is_ascii_whitespace()) => {
                return Err(self.fail(before, "unknown token"));
            }
            Event::CData(_) if outside => return Err(self.fail(before, "unknown token")),
            Event::Text(_) | Event::CData(_) => Step::Text,
            Event::GeneralRef(_) if outside => return Err(self.fail(before, "unknown token")),
            Event::GeneralRef(r) => {
                let name = r.decode().map(|n| n.into_owned()).unwrap_or_default();
                let replaced = self.entity(&name, before)?;
                Step::Char(replaced)
            }
            Event::Decl(_) if before > self.shift => return Err(self.fail(before, "unexpected XML declaration")),
            Event::DocType(_) => return Err(self.fail(before, "XML with DTD detected")),
            Event::Eof => Step::Eof,
            _ => Step::Other,
        };
        if matches!(step, Step::Start { .. }) {
            self.root_seen = true;
        }
        match parser.get_ref().forbidden() {
            Some((at, c)) if at < parser.buffer_position() + self.shift => {
                Err(self.fail(at, format!("a non-XML character {c:?} found")))
            }
            _ => Ok(step),
        }
    }

    /// Copies a start tag out of the parser's buffer, resolving its names. An element written
    /// `<a/>` ends here for the namespaces' sake: its names are resolved already.
    fn read_tag(&mut self, offset: u64, start: &BytesStart, empty: bool) -> Walk<()> {
        // Positions in the tag count from the character after `<`.
        let at = |i: usize| offset + 1 + i as u64;
        let content: &[u8] = start;
        self.spans.clear();
        let name_end = xml_syntax::start_tag(content, &mut self.spans).map_err(|(i, m)| self.fail(at(i), m))?;
        let tag = &mut self.tag;
        tag.offset = offset;
        tag.text.clear();
        tag.attributes.clear();
        tag.written = push(&mut tag.text, &content[..name_end]);
        let mut fault = None;
        self.scopes.open();
        let mut value = String::new();
        // Declarations first: they hold for the element's own name and attributes.
        for (n, span) in self.spans.iter().enumerate() {
            let key = &content[span.name.clone()];
            if self.spans[..n].iter().any(|earlier| content[earlier.name.clone()] == *key) {
                let (line, column) = self.source.position(at(span.name.start));
                let name = String::from_utf8_lossy(key);
                let message = format!("attribute '{name}' at {line}:{column} is already defined");
                fault = Some((at(span.name.start), message));
                break;
            }
            let prefix = match namespaces::split(key) {
                (None, b"xmlns") => b"".as_slice(),
                (Some(b"xmlns"), prefix) => prefix,
                _ => continue,
            };
            value.clear();
            let raw = std::str::from_utf8(&content[span.value.clone()]).unwrap_or_default();
            if let Err((i, message)) = xml_syntax::normalize(raw, &mut value) {
                fault = Some((at(span.value.start + i), message));
                break;
            }
            self.scopes.declare(prefix, &value);
        }
        for span in &self.spans {
            if fault.is_some() {
                break;
            }
            let key = &content[span.name.clone()];
            let (prefix, local) = namespaces::split(key);
            if key == b"xmlns" || prefix == Some(b"xmlns") {
                continue;
            }
            let Some(ns) = self.scopes.attribute(prefix) else {
                let prefix = String::from_utf8_lossy(prefix.unwrap_or_default());
                fault = Some((at(span.name.start), format!("an unknown namespace prefix '{prefix}'")));
                break;
            };
            let local = push(&mut tag.text, local);
            let value_start = tag.text.len();
            if span.plain {
                tag.text.extend_from_slice(&content[span.value.clone()]);
            } else {
                value.clear();
                let raw = std::str::from_utf8(&content[span.value.clone()]).unwrap_or_default();
                if let Err((i, message)) = xml_syntax::normalize(raw, &mut value) {
                    fault = Some((at(span.value.start + i), message));
                    break;
                }
                tag.text.extend_from_slice(value.as_bytes());
            }
            tag.attributes.push(Attribute { ns, local, value: value_start..tag.text.len() });
        }
        if let Some((at, message)) = fault {
            return Err(self.fail(at, message));
        }
        let (prefix, local) = namespaces::split(&content[..name_end]);
        let Some(ns) = self.scopes.element(prefix) else {
            let prefix = String::from_utf8_lossy(prefix.unwrap_or_default()).into_owned();
            return Err(self.fail(at(0), format!("an unknown namespace prefix '{prefix}'")));
        };
        tag.ns = ns;
        tag.local = push(&mut tag.text, local);
        if empty {
            self.scopes.close();
        }
        Ok(())
    }

    /// The replacement text of an entity reference `&name;` at `offset`.
    fn entity(&mut self, name: &str, offset: u64) -> Walk<char> {
        xml_syntax::entity(name).map_err(|message| self.fail(offset, message))
    }

    /// Notes a fault of the XML at `offset` (unless one came first) and stops the walk.
    fn fail(&mut self, offset: u64, message: impl Into<String>) -> Stop {
        if self.fault.is_none() {
            self.fault = Some(Fault::Malformed { offset, message: message.into() });
        }
        Stop::Malformed
    }

    /// Notes what the parser could not read.
    fn parse_error(&mut self, parser: &Parser, e: QuickError) -> Stop {
        let stream = parser.get_ref();
        if let Some(offset) = stream.invalid_at() {
            self.fault = Some(Fault::NotUtf8(offset));
            return Stop::Malformed;
        }
        if let QuickError::Io(io) = &e {
            self.fault = Some(Fault::Io(std::io::Error::new(io.kind(), io.to_string())));
            return Stop::Malformed;
        }
        let at = parser.error_position() + self.shift;
        // A character XML forbids before the point of failure is the first fault.
        if let Some((forbidden, c)) = stream.forbidden().filter(|&(f, _)| f < at) {
            return self.fail(forbidden, format!("a non-XML character {c:?} found"));
        }
        let end = parser.buffer_position() + self.shift;
        let (offset, message) = match e {
            QuickError::Syntax(SyntaxError::InvalidBangMarkup) => (at, "unknown token".to_string()),
            // Markup still open at the end of the file: cut there, or never closed.
            QuickError::Syntax(kind) if self.source.any_after(at + 1, b'<') => (at, never_closed(kind)),
            QuickError::Syntax(_) => (end, "unexpected end of stream".to_string()),
            QuickError::IllFormed(IllFormedError::MismatchedEndTag { expected, found }) => {
                match xml_syntax::end_tag(found.as_bytes()) {
                    // After "</".
                    Err((i, message)) => (at + 2 + i as u64, message),
                    Ok(()) => (at, format!("expected '{expected}' tag, not '{found}'")),
                }
            }
            QuickError::IllFormed(IllFormedError::UnmatchedEndTag(_)) => (at, "unknown token".to_string()),
            QuickError::IllFormed(IllFormedError::DoubleHyphenInComment) => {
                let (line, column) = self.source.position(at);
                (at, format!("comment at {line}:{column} contains '--'"))
            }
            QuickError::IllFormed(IllFormedError::UnclosedReference) => (at, "malformed entity reference".to_string()),
            other => (at, other.to_string()),
        };
        self.fail(offset, message)
    }

    /// An `Error::Xml` at `offset`.
    fn malformed(&self, offset: u64, message: String) -> Error {
        let (line, column) = self.source.position(offset);
        Error::Xml { path: self.source.path.to_path_buf(), line, column, message }
    }
}

/// What is left open when markup runs on to the end of the file past other markup.
fn never_closed(kind: SyntaxError) -> String {
    let what = match kind {
        SyntaxError::UnclosedComment => "this comment is",
        SyntaxError::UnclosedCData => "this CDATA section is",
        SyntaxError::UnclosedDoctype => "this DTD is",
        SyntaxError::UnclosedPI => "this processing instruction is",
        SyntaxError::UnclosedXmlDecl => "this XML declaration is",
        SyntaxError::UnclosedSingleQuotedAttributeValue | SyntaxError::UnclosedDoubleQuotedAttributeValue => {
            "a quoted value in this tag is"
        }
        _ => "this tag is",
    };
    format!("{what} never closed")
}

/// Appends `bytes` and returns where they are.
fn push(text: &mut Vec<u8>, bytes: &[u8]) -> Range<usize> {
    let start = text.len();
    text.extend_from_slice(bytes);
    start..text.len()
}
