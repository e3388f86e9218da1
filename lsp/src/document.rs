//! An open file: its text, and what the compiler makes of it. A file is one knowledge base,
//! as `fsc check` treats it; every edit checks it again through the compiler's own
//! `check_source`.

use crate::index::Index;
use crate::position::{Encoding, Lines};
use framescript::check::{check_source, Checked};
use framescript::span::Span;
use framescript::syntax::ast::Program;
use lsp_types::{Position, Range, TextDocumentContentChangeEvent};
use std::sync::Arc;

pub struct Document {
    pub text: String,
    pub version: i32,
    pub lines: Lines,
    pub program: Program,
    pub checked: Arc<Checked>,
    pub index: Index,
    /// While the text does not parse, the last analysis of it that did, so that completion
    /// still knows the frames and slots being typed among.
    pub last_parsed: Option<Arc<Checked>>,
}

impl Document {
    pub fn new(text: String, version: i32) -> Document {
        let (program, checked) = check_source(&text);
        let index = Index::build(&program, &checked.kb);
        Document {
            lines: Lines::new(&text),
            text,
            version,
            program,
            checked: Arc::new(checked),
            index,
            last_parsed: None,
        }
    }

    /// The document after the client's changes, in order: each replaces a range, or the whole
    /// text when it gives none.
    pub fn changed(self, changes: Vec<TextDocumentContentChangeEvent>, version: i32, encoding: Encoding) -> Document {
        let last_parsed = if self.checked.parsed { Some(self.checked) } else { self.last_parsed };
        let mut text = self.text;
        let mut lines = self.lines;
        for change in changes {
            match change.range {
                Some(range) => {
                    let start = lines.offset(&text, range.start, encoding);
                    let end = lines.offset(&text, range.end, encoding).max(start);
                    text.replace_range(start..end, &change.text);
                }
                None => text = change.text,
            }
            lines = Lines::new(&text);
        }
        let mut doc = Document::new(text, version);
        if !doc.checked.parsed {
            doc.last_parsed = last_parsed;
        }
        doc
    }

    /// The knowledge base to offer names from: this text's, or while it does not parse, the
    /// last that did.
    pub fn names(&self) -> &framescript::kb::KnowledgeBase {
        match &self.last_parsed {
            Some(c) if !self.checked.parsed => &c.kb,
            _ => &self.checked.kb,
        }
    }

    pub fn range(&self, span: Span, encoding: Encoding) -> Range {
        self.lines.range(&self.text, span, encoding)
    }

    pub fn offset(&self, position: Position, encoding: Encoding) -> usize {
        self.lines.offset(&self.text, position, encoding)
    }
}
