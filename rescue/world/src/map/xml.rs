//! What the GML and scenario readers share: a streaming walk down an XML file's element tree.
//! Elements and attributes are matched by namespace URI, since files differ in prefixes and
//! some redeclare them on every element. The file is checked and tokenised on a thread of its
//! own ([`Checker`]) while the walk takes its tokens in batches; only a few batches and the
//! current start tag are held, so memory does not grow with the file.
//!
//! The check is as strict as a parser that builds the whole document, and covers the whole
//! file whatever the walk does. A reader's own error (a bad id, say) stops its walk, but not the
//! check of the rest of the file: a file that is not UTF-8 is reported as such first, then
//! malformed XML, and only then what the reader found, so that the first fix asked for is the
//! one that counts.

use super::namespaces::Ns;
use super::source::Source;
use super::xml_tokens::{Attribute, Batch, Checker, StartTag, Token};
use crate::error::{Error, Result};
use std::ops::Range;
use std::sync::mpsc::{self, Receiver, Sender};

/// How many tokens a batch holds.
const BATCH: usize = 4096;
/// How many batches the checker may be ahead of the walk.
const AHEAD: usize = 4;

/// The current start tag: read where it is in its batch, or kept when the batch goes back.
struct Tag<'a> {
    offset: u64,
    ns: Ns,
    /// The name as written, its local part, and the attributes' local names and values.
    text: &'a [u8],
    written: Range<usize>,
    local: Range<usize>,
    attributes: &'a [Attribute],
}

impl<'a> Tag<'a> {
    /// Text of the tag (UTF-8: the stream checked it).
    fn str(&self, range: &Range<usize>) -> &'a str {
        std::str::from_utf8(&self.text[range.clone()]).unwrap_or_default()
    }
}

/// Where the current start tag is.
enum Current {
    /// The batch's start tag at this position.
    InBatch(usize),
    /// The start tag of `kept`.
    Kept,
}

/// One token of the walk.
enum Step {
    Start {
        empty: bool,
    },
    End,
    /// Character data (in the batch's bytes), or (`Char`) an entity reference replaced.
    Text(Range<usize>),
    Char(char),
    /// A comment, a processing instruction or the XML declaration.
    Other,
    Eof,
}

/// Reads one XML file; see the module documentation.
pub(crate) struct XmlReader<'s> {
    source: Source<'s>,
    batches: Receiver<Batch>,
    /// Where emptied batches go back to the checker.
    spare: Sender<Batch>,
    batch: Batch,
    /// The next token of `batch`.
    next: usize,
    current: Current,
    /// The current start tag once its batch has gone back.
    kept: Batch,
    /// The text of the last element read with [`XmlReader::text`].
    text: String,
    /// Open elements, the current one included.
    depth: usize,
    /// The current element was written `<a/>`: its end is still to be reported.
    empty_pending: bool,
}

/// The result of a step of a walk.
pub(crate) type Walk<T> = std::result::Result<T, Stop>;

/// Why a walk stopped early.
#[derive(Debug)]
pub(crate) enum Stop {
    /// The XML itself is broken; the checker keeps the fault and [`read`] reports it.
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

/// Walks `source` with `walk`, which is handed the reader at the root element, while the whole
/// file is checked; reports the first fault by the order in the module documentation.
pub(crate) fn read<'s, T>(
    source: Source<'s>,
    namespaces: &'static [&'static str],
    walk: impl FnOnce(&mut XmlReader<'s>) -> Walk<T>,
) -> Result<T> {
    read_in_batches(source, namespaces, BATCH, walk)
}

/// [`read`] with batches of `batch_len` tokens.
fn read_in_batches<'s, T>(
    source: Source<'s>,
    namespaces: &'static [&'static str],
    batch_len: usize,
    walk: impl FnOnce(&mut XmlReader<'s>) -> Walk<T>,
) -> Result<T> {
    let checker = Checker::open(source, namespaces)?;
    let (full, batches) = mpsc::sync_channel(AHEAD);
    let (spare, spares) = mpsc::channel();
    std::thread::scope(|scope| {
        let checking = scope.spawn(move || checker.run(batch_len, full, spares));
        let mut xml = XmlReader {
            source,
            batches,
            spare,
            batch: Batch::default(),
            next: 0,
            current: Current::Kept,
            kept: Batch::default(),
            text: String::new(),
            depth: 0,
            empty_pending: false,
        };
        let walked = xml.root().and_then(|()| walk(&mut xml));
        // The checker goes on alone to the end of the file.
        drop(xml);
        let outcome = checking.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        if let Some(e) = outcome.error(&source) {
            return Err(e);
        }
        match walked {
            Ok(value) => Ok(value),
            Err(Stop::Invalid(e)) => Err(*e),
            // The checker stops the walk only at a fault it keeps.
            Err(Stop::Malformed) => Err(source.file_error("malformed XML")),
        }
    })
}

impl<'s> XmlReader<'s> {
    /// The file being read.
    pub fn source(&self) -> &Source<'s> {
        &self.source
    }

    /// Reads up to the root element's start tag, which becomes the current element.
    fn root(&mut self) -> Walk<()> {
        loop {
            match self.step()? {
                Step::Start { empty } => {
                    self.depth = 1;
                    self.empty_pending = empty;
                    return Ok(());
                }
                Step::Text(_) | Step::Char(_) | Step::Other => {}
                // The checker does not pass an end without its root.
                Step::End | Step::Eof => return Err(Stop::Malformed),
            }
        }
    }

    /// Reads up to the next child element of the current element, which then becomes the
    /// current one and must be walked to its end ([`XmlReader::child`] until `None`) or
    /// skipped. `None` when the current element ends: its parent is current again. Returns the
    /// child's offset, to locate errors.
    pub fn child(&mut self) -> Walk<Option<u64>> {
        if self.close_empty() {
            return Ok(None);
        }
        loop {
            match self.step()? {
                Step::Start { empty } => {
                    self.depth += 1;
                    self.empty_pending = empty;
                    return Ok(Some(self.offset()));
                }
                Step::End => {
                    self.depth -= 1;
                    return Ok(None);
                }
                Step::Text(_) | Step::Char(_) | Step::Other => {}
                Step::Eof => return Err(Stop::Malformed),
            }
        }
    }

    /// Skips the rest of the current element: its parent is current again.
    pub fn skip(&mut self) -> Walk<()> {
        if self.close_empty() {
            return Ok(());
        }
        let mut nested = 0usize;
        loop {
            match self.step()? {
                Step::Start { empty: false } => nested += 1,
                Step::End if nested == 0 => {
                    self.depth -= 1;
                    return Ok(());
                }
                Step::End => nested -= 1,
                Step::Start { empty: true } | Step::Text(_) | Step::Char(_) | Step::Other => {}
                Step::Eof => return Err(Stop::Malformed),
            }
        }
    }

    /// Skips the rest of the elements open below `depth` (the root is at depth 1).
    pub fn leave_to(&mut self, depth: usize) -> Walk<()> {
        while self.depth > depth {
            self.skip()?;
        }
        Ok(())
    }

    /// The offset of the current element's start tag, once it has been returned and before
    /// its children are read.
    pub fn offset(&self) -> u64 {
        self.tag().offset
    }

    /// The text at the start of the current element (up to its first child element, comment
    /// or processing instruction), entities replaced; the rest of the element is skipped.
    pub fn text(&mut self) -> Walk<&str> {
        self.text.clear();
        if !self.close_empty() {
            let mut leading = true;
            let mut nested = 0usize;
            loop {
                match self.step()? {
                    Step::Start { empty } => {
                        leading = false;
                        if !empty {
                            nested += 1;
                        }
                    }
                    Step::End if nested == 0 => {
                        self.depth -= 1;
                        break;
                    }
                    Step::End => nested -= 1,
                    Step::Text(range) if leading && nested == 0 => {
                        self.text.push_str(std::str::from_utf8(&self.batch.bytes[range]).unwrap_or_default());
                    }
                    Step::Char(c) if leading && nested == 0 => self.text.push(c),
                    Step::Text(_) | Step::Char(_) => {}
                    Step::Other => leading = false,
                    Step::Eof => return Err(Stop::Malformed),
                }
            }
        }
        Ok(&self.text)
    }

    /// Whether the current element is `name` in namespace `ns`.
    pub fn is(&self, ns: &str, name: &str) -> bool {
        let tag = self.tag();
        tag.ns.is(ns) && tag.text[tag.local.clone()] == *name.as_bytes()
    }

    /// Whether the current element is in namespace `ns`.
    pub fn in_namespace(&self, ns: &str) -> bool {
        self.tag().ns.is(ns)
    }

    /// The current element's name without its prefix.
    pub fn local_name(&self) -> &str {
        let tag = self.tag();
        tag.str(&tag.local)
    }

    /// The current element's name as written, with its prefix.
    pub fn written_name(&self) -> &str {
        let tag = self.tag();
        tag.str(&tag.written)
    }

    /// The value of the current element's attribute `name` in namespace `ns` (`None`: an
    /// attribute without a prefix), entities replaced and white space normalised.
    pub fn attribute(&self, ns: Option<&str>, name: &str) -> Option<&str> {
        let tag = self.tag();
        let a = tag.attributes.iter().find(|a| {
            tag.text[a.local.clone()] == *name.as_bytes() && ns.map_or(a.ns == Ns::None, |uri| a.ns.is(uri))
        })?;
        Some(tag.str(&a.value))
    }

    /// The next token, taking the next batch when this one is done. A start tag becomes the
    /// current one.
    fn step(&mut self) -> Walk<Step> {
        if self.next == self.batch.tokens.len() {
            self.keep_tag();
            let done = std::mem::take(&mut self.batch);
            // The checker may have finished and gone: it then needs no batch back.
            let _ = self.spare.send(done);
            // A checker that has gone without a last token has panicked; `read` reports that.
            self.batch = self.batches.recv().map_err(|_| Stop::Malformed)?;
            self.next = 0;
        }
        let token = &self.batch.tokens[self.next];
        self.next += 1;
        Ok(match token {
            &Token::Start(at) => {
                self.current = Current::InBatch(at);
                Step::Start { empty: self.batch.starts[at].empty }
            }
            Token::End => Step::End,
            Token::Text(range) => Step::Text(range.clone()),
            &Token::Char(c) => Step::Char(c),
            Token::Other => Step::Other,
            Token::Eof => Step::Eof,
            Token::Malformed => return Err(Stop::Malformed),
        })
    }

    /// The current start tag.
    fn tag(&self) -> Tag<'_> {
        let (batch, at) = match self.current {
            Current::InBatch(at) => (&self.batch, at),
            Current::Kept => (&self.kept, 0),
        };
        match batch.starts.get(at) {
            Some(start) => Tag {
                offset: start.offset,
                ns: start.ns,
                text: &batch.bytes[start.text.clone()],
                written: start.written.clone(),
                local: start.local.clone(),
                attributes: &batch.attributes[start.attributes.clone()],
            },
            // Before the root, only.
            None => Tag { offset: 0, ns: Ns::None, text: &[], written: 0..0, local: 0..0, attributes: &[] },
        }
    }

    /// Copies the current start tag out of the batch about to go back.
    fn keep_tag(&mut self) {
        if let Current::InBatch(at) = self.current {
            self.kept.clear();
            if let Some(start) = self.batch.starts.get(at) {
                let bytes = &self.batch.bytes[start.text.clone()];
                let attributes = &self.batch.attributes[start.attributes.clone()];
                self.kept.bytes.extend_from_slice(bytes);
                self.kept.attributes.extend_from_slice(attributes);
                self.kept.starts.push(StartTag {
                    text: 0..bytes.len(),
                    attributes: 0..attributes.len(),
                    ..start.clone()
                });
            }
            self.current = Current::Kept;
        }
    }

    /// Ends the current element if it was written `<a/>`.
    fn close_empty(&mut self) -> bool {
        if std::mem::take(&mut self.empty_pending) {
            self.depth -= 1;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Every element's name, attributes and text, as a walk down the tree sees them; an
    /// element named `bad` is an error of the reader.
    fn walk_all(xml: &mut XmlReader, out: &mut Vec<String>) -> Walk<()> {
        while let Some(at) = xml.child()? {
            let name = xml.written_name().to_string();
            if name == "bad" {
                return Err(xml.source().invalid(at, "bad", "a bad element").into());
            }
            let attributes = ["a", "b"].map(|a| xml.attribute(None, a).map(str::to_string));
            out.push(format!("{name} at {at} {attributes:?}"));
            if name == "t" {
                let text = xml.text()?.to_string();
                out.push(format!("text {text:?}"));
            } else {
                walk_all(xml, out)?;
            }
        }
        Ok(())
    }

    fn read_with(bytes: &[u8], batch_len: usize) -> std::result::Result<Vec<String>, String> {
        let source = Source::bytes(bytes, Path::new("test.xml"));
        read_in_batches(source, &[], batch_len, |xml| {
            let mut out = vec![xml.written_name().to_string()];
            walk_all(xml, &mut out).map(|()| out)
        })
        .map_err(|e| e.to_string())
    }

    /// However the tokens are cut into batches, the walk sees the same and the same error is
    /// reported, also when the walk stops long before the checker does.
    #[test]
    fn batches_do_not_change_what_is_read() {
        let body = "<e a=\"1\" b='x&amp;y'><t>1,2&lt;3</t><empty a=\"2\"/><!-- c --><t>a<i/>b</t></e>\n".repeat(20);
        let documents = [
            format!("<?xml version=\"1.0\"?>\n<root>{body}</root>\n"),
            format!("\u{feff}<root>{body}</root><!-- after -->"),
            format!("<root>{body}<bad/>{body}</root>"),
            format!("<root>{body}<bad/>{body}</root><late/>"),
            format!("<root>{body}<bad/>{body}</rot>"),
            format!("<root>{body}<bad/>{body}"),
            format!("<root>{body}<bad/>{body}</root>\u{1}"),
            format!("<root>{body}<e c=\"1\" c=\"2\"/></root>"),
            String::new(),
        ];
        for document in &documents {
            let mut bytes = document.clone().into_bytes();
            let whole = read_with(&bytes, BATCH);
            for batch_len in [1, 2, 3, 17] {
                assert_eq!(read_with(&bytes, batch_len), whole, "{document:?} in batches of {batch_len}");
            }
            // Not UTF-8 at the very end comes first, whatever came before.
            bytes.push(0xff);
            let not_utf8 = read_with(&bytes, 1).unwrap_err();
            assert!(not_utf8.contains("not valid UTF-8"), "{not_utf8}");
            assert_eq!(read_with(&bytes, BATCH).unwrap_err(), not_utf8);
        }
        assert_eq!(read_with(documents[0].as_bytes(), BATCH).map(|out| out.len()), Ok(1 + 20 * 6));
        let errors: Vec<_> = documents[2..].iter().map(|d| read_with(d.as_bytes(), 5).unwrap_err()).collect();
        assert_eq!(
            errors,
            [
                "test.xml:21:1: bad: a bad element",
                "test.xml:41:8: malformed XML: unknown token",
                "test.xml:41:1: malformed XML: expected 'root' tag, not 'rot'",
                "test.xml:41:1: malformed XML: the root node was opened but never closed",
                "test.xml:41:8: malformed XML: unknown token",
                "test.xml:21:10: malformed XML: attribute 'c' at 21:10 is already defined",
                "test.xml:1:1: malformed XML: the document does not have a root node",
            ]
        );
    }
}
