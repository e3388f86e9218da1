//! Inlay hints: each rule's number within its slot, as explanations and `fsc query --explain`
//! count it, before its `if`.

use crate::document::Document;
use crate::position::Encoding;
use lsp_types::{InlayHint, InlayHintKind, InlayHintLabel, Range};

pub fn hints(doc: &Document, range: Range, encoding: Encoding) -> Vec<InlayHint> {
    let (from, to) = (doc.offset(range.start, encoding), doc.offset(range.end, encoding));
    doc.index
        .rules
        .iter()
        .filter(|r| r.span.start >= from && r.span.start <= to)
        .map(|r| InlayHint {
            position: doc.lines.position(&doc.text, r.span.start, encoding),
            label: InlayHintLabel::String(format!("{}:", r.index + 1)),
            kind: Some(InlayHintKind::PARAMETER),
            text_edits: None,
            tooltip: None,
            padding_left: None,
            padding_right: Some(true),
            data: None,
        })
        .collect()
}
