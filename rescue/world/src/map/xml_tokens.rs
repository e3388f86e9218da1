//! The first half of reading an XML file: quick-xml's events over a [`Utf8Stream`], checked as
//! strictly as a parser that builds the whole document (one root, matching tags, declared
//! prefixes, known entities, unique attributes, only characters XML allows, all of the file
//! UTF-8), with start tags' names resolved by namespace ([`Scopes`] resolves prefixes as the
//! tags go by, which costs less than quick-xml's own resolver, a second pass over every tag's
//! attributes). What passes is handed on as [`Token`]s in [`Batch`]es, so that the checks run
//! on a thread of their own while the reader walks what they passed. The whole file is checked
//! whatever the walk does, up to the first fault, which is noted at its byte offset and located
//! (line, column) only when reported.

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
use std::sync::mpsc::{Receiver, SyncSender};

/// One checked event. Ranges are into the batch's `bytes`.
pub(crate) enum Token {
    /// A start tag, or an element written `<a/>`: the batch's `starts[i]` (kept apart, so that
    /// the many other tokens stay small).
    Start(usize),
    End,
    /// Character data, line ends normalised.
    Text(Range<usize>),
    /// An entity reference, replaced.
    Char(char),
    /// A comment, a processing instruction or the XML declaration.
    Other,
    Eof,
    /// The last token: the file is not XML from here on (the fault is in the [`Outcome`]).
    Malformed,
}

/// A start tag with its names resolved.
#[derive(Clone)]
pub(crate) struct StartTag {
    pub offset: u64,
    pub empty: bool,
    pub ns: Ns,
    /// The tag's text in the batch's `bytes`; the ranges below and the attributes' ranges
    /// count from its start.
    pub text: Range<usize>,
    /// The name as written, and its local part.
    pub written: Range<usize>,
    pub local: Range<usize>,
    /// The tag's attributes in the batch's `attributes`, namespace declarations left out.
    pub attributes: Range<usize>,
}

/// An attribute of a start tag: its local name and its value (entities replaced, white space
/// normalised), within the tag's text.
#[derive(Clone)]
pub(crate) struct Attribute {
    pub ns: Ns,
    pub local: Range<usize>,
    pub value: Range<usize>,
}

/// Tokens handed on together, so that the threads meet once per batch rather than per token.
#[derive(Default)]
pub(crate) struct Batch {
    pub tokens: Vec<Token>,
    pub starts: Vec<StartTag>,
    pub bytes: Vec<u8>,
    pub attributes: Vec<Attribute>,
}

impl Batch {
    pub fn clear(&mut self) {
        self.tokens.clear();
        self.starts.clear();
        self.bytes.clear();
        self.attributes.clear();
    }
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

/// What the check of a whole file found.
pub(crate) struct Outcome {
    /// The first byte that is not UTF-8, found even after a fault of the XML.
    invalid_at: Option<u64>,
    /// The first fault of the XML, after which nothing was checked.
    fault: Option<Fault>,
}

impl Outcome {
    /// The file's first fault as an error, if it has one: a file that is not UTF-8 is reported
    /// as such first, then malformed XML.
    pub fn error(self, source: &Source) -> Option<Error> {
        let malformed = |offset: u64, message: String| {
            let (line, column) = source.position(offset);
            Error::Xml { path: source.path.to_path_buf(), line, column, message }
        };
        if let Some(offset) = self.invalid_at {
            return Some(malformed(offset, NotUtf8.to_string()));
        }
        Some(match self.fault? {
            Fault::Io(e) => Error::Io { path: source.path.to_path_buf(), source: e },
            Fault::NotUtf8(offset) => malformed(offset, NotUtf8.to_string()),
            Fault::Malformed { offset, message } => malformed(offset, message),
        })
    }
}

/// The check stopped at a fault, noted in the checker.
struct Stopped;

type Checked<T> = std::result::Result<T, Stopped>;

type Parser<'s> = Reader<Utf8Stream<Box<dyn Read + Send + 's>>>;

/// Checks one XML file; see the module documentation.
pub(crate) struct Checker<'s> {
    parser: Parser<'s>,
    buf: Vec<u8>,
    state: State<'s>,
}

/// Everything but the parser and its buffer, which an event borrows while it is checked.
struct State<'s> {
    source: Source<'s>,
    /// The attributes of the tag being read.
    spans: Vec<xml_syntax::Span>,
    scopes: Scopes,
    /// Open elements.
    depth: usize,
    root_seen: bool,
    /// The parser's offsets leave out a byte order mark; this puts it back.
    shift: u64,
    fault: Option<Fault>,
}

impl<'s> Checker<'s> {
    /// Opens `source`; `namespaces` are the URIs the reader matches names against.
    pub fn open(source: Source<'s>, namespaces: &'static [&'static str]) -> Result<Checker<'s>> {
        let mut parser = Reader::from_reader(Utf8Stream::new(source.open()?));
        // A comment with "--" inside is not XML.
        parser.config_mut().check_comments = true;
        Ok(Checker {
            parser,
            buf: Vec::with_capacity(1 << 12),
            state: State {
                source,
                spans: Vec::new(),
                scopes: Scopes::new(namespaces),
                depth: 0,
                root_seen: false,
                shift: 0,
                fault: None,
            },
        })
    }

    /// Checks the whole file, sending batches of up to `batch_len` tokens to `full` (taking
    /// emptied ones back from `spare`) until the receiver goes away; the checks go on after it.
    pub fn run(mut self, batch_len: usize, full: SyncSender<Batch>, spare: Receiver<Batch>) -> Outcome {
        let mut full = Some(full);
        let mut batch = Batch::default();
        loop {
            let last = match self.token(&mut batch) {
                Ok(token) => {
                    let last = matches!(token, Token::Eof);
                    batch.tokens.push(token);
                    last
                }
                Err(Stopped) => {
                    batch.tokens.push(Token::Malformed);
                    true
                }
            };
            if last || batch.tokens.len() >= batch_len {
                if let Some(sender) = &full {
                    let next = spare.try_recv().unwrap_or_default();
                    if sender.send(std::mem::replace(&mut batch, next)).is_err() {
                        full = None;
                    }
                }
                batch.clear();
            }
            if last {
                break;
            }
        }
        let stream = self.parser.get_mut();
        stream.drain();
        Outcome { invalid_at: stream.invalid_at(), fault: self.state.fault }
    }

    /// Reads one event and checks it, up to the end of the file.
    fn token(&mut self, batch: &mut Batch) -> Checked<Token> {
        self.buf.clear();
        let before = self.parser.buffer_position();
        let event = self.parser.read_event_into(&mut self.buf);
        let state = &mut self.state;
        let token = state.handle(&self.parser, before, event, batch)?;
        if let Token::Eof = token {
            if !state.root_seen {
                return Err(state.fail(0, "the document does not have a root node"));
            }
            if state.depth > 0 {
                let end = self.parser.buffer_position() + state.shift;
                return Err(state.fail(end, "the root node was opened but never closed"));
            }
        }
        Ok(token)
    }
}

impl State<'_> {
    /// Checks an event that started at the parser's offset `before`: what a document allows
    /// where it stands.
    fn handle(
        &mut self,
        parser: &Parser,
        before: u64,
        event: quick_xml::Result<Event<'_>>,
        batch: &mut Batch,
    ) -> Checked<Token> {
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
        let token = match event {
            Event::Start(_) | Event::Empty(_) if outside && self.root_seen => {
                return Err(self.fail(before, "unknown token"));
            }
            Event::Start(start) => {
                self.depth += 1;
                let tag = self.read_tag(before, &start, false, batch)?;
                batch.starts.push(tag);
                Token::Start(batch.starts.len() - 1)
            }
            Event::Empty(start) => {
                let tag = self.read_tag(before, &start, true, batch)?;
                batch.starts.push(tag);
                Token::Start(batch.starts.len() - 1)
            }
            // After "<?xml".
            Event::Decl(decl) if before <= self.shift => {
                let content = decl.get(3..).unwrap_or_default();
                xml_syntax::declaration(content).map_err(|(i, m)| self.fail(before + 5 + i as u64, m))?;
                Token::Other
            }
            Event::PI(pi) => {
                xml_syntax::target(&pi).map_err(|(i, m)| self.fail(before + 2 + i as u64, m))?;
                Token::Other
            }
            Event::End(_) => {
                self.scopes.close();
                self.depth -= 1;
                Token::End
            }
            Event::Text(text) if outside && !text.iter().all(|b| b.is_ascii_whitespace()) => {
                return Err(self.fail(before, "unknown token"));
            }
            Event::CData(_) if outside => return Err(self.fail(before, "unknown token")),
            Event::Text(text) => {
                Token::Text(push(&mut batch.bytes, text.xml10_content().unwrap_or_default().as_bytes()))
            }
            Event::CData(text) => {
                Token::Text(push(&mut batch.bytes, text.xml10_content().unwrap_or_default().as_bytes()))
            }
            Event::GeneralRef(_) if outside => return Err(self.fail(before, "unknown token")),
            Event::GeneralRef(r) => {
                let name = r.decode().map(|n| n.into_owned()).unwrap_or_default();
                let replaced = self.entity(&name, before)?;
                Token::Char(replaced)
            }
            Event::Decl(_) if before > self.shift => return Err(self.fail(before, "unexpected XML declaration")),
            Event::DocType(_) => return Err(self.fail(before, "XML with DTD detected")),
            Event::Eof => Token::Eof,
            _ => Token::Other,
        };
        if let Token::Start(_) = token {
            self.root_seen = true;
        }
        match parser.get_ref().forbidden() {
            Some((at, c)) if at < parser.buffer_position() + self.shift => {
                Err(self.fail(at, format!("a non-XML character {c:?} found")))
            }
            _ => Ok(token),
        }
    }

    /// Copies a start tag out of the parser's buffer into `batch`, resolving its names. An
    /// element written `<a/>` ends here for the namespaces' sake: its names are resolved already.
    fn read_tag(&mut self, offset: u64, start: &BytesStart, empty: bool, batch: &mut Batch) -> Checked<StartTag> {
        // Positions in the tag count from the character after `<`.
        let at = |i: usize| offset + 1 + i as u64;
        let content: &[u8] = start;
        self.spans.clear();
        let name_end = xml_syntax::start_tag(content, &mut self.spans).map_err(|(i, m)| self.fail(at(i), m))?;
        let (text, attributes) = (&mut batch.bytes, &mut batch.attributes);
        let (base, first_attribute) = (text.len(), attributes.len());
        // Ranges within the tag's text.
        let within = |range: Range<usize>| range.start - base..range.end - base;
        let written = within(push(text, &content[..name_end]));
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
            let local = within(push(text, local));
            let value_start = text.len() - base;
            if span.plain {
                text.extend_from_slice(&content[span.value.clone()]);
            } else {
                value.clear();
                let raw = std::str::from_utf8(&content[span.value.clone()]).unwrap_or_default();
                if let Err((i, message)) = xml_syntax::normalize(raw, &mut value) {
                    fault = Some((at(span.value.start + i), message));
                    break;
                }
                text.extend_from_slice(value.as_bytes());
            }
            attributes.push(Attribute { ns, local, value: value_start..text.len() - base });
        }
        if let Some((at, message)) = fault {
            return Err(self.fail(at, message));
        }
        let (prefix, local) = namespaces::split(&content[..name_end]);
        let Some(ns) = self.scopes.element(prefix) else {
            let prefix = String::from_utf8_lossy(prefix.unwrap_or_default()).into_owned();
            return Err(self.fail(at(0), format!("an unknown namespace prefix '{prefix}'")));
        };
        let local = within(push(text, local));
        if empty {
            self.scopes.close();
        }
        Ok(StartTag {
            offset,
            empty,
            ns,
            text: base..text.len(),
            written,
            local,
            attributes: first_attribute..attributes.len(),
        })
    }

    /// The replacement text of an entity reference `&name;` at `offset`.
    fn entity(&mut self, name: &str, offset: u64) -> Checked<char> {
        xml_syntax::entity(name).map_err(|message| self.fail(offset, message))
    }

    /// Notes a fault of the XML at `offset` (unless one came first) and stops the walk.
    fn fail(&mut self, offset: u64, message: impl Into<String>) -> Stopped {
        if self.fault.is_none() {
            self.fault = Some(Fault::Malformed { offset, message: message.into() });
        }
        Stopped
    }

    /// Notes what the parser could not read.
    fn parse_error(&mut self, parser: &Parser, e: QuickError) -> Stopped {
        let stream = parser.get_ref();
        if let Some(offset) = stream.invalid_at() {
            self.fault = Some(Fault::NotUtf8(offset));
            return Stopped;
        }
        if let QuickError::Io(io) = &e {
            self.fault = Some(Fault::Io(std::io::Error::new(io.kind(), io.to_string())));
            return Stopped;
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
