//! Formatting by `fsc fmt`'s formatter: the whole document, or the lines of a range, as the
//! edits that turn the text into the canonical layout.

use crate::document::Document;
use crate::position::Encoding;
use framescript::format::format_program;
use framescript::span::Span;
use lsp_types::{Range, TextEdit};
use similar::{DiffTag, TextDiff};

/// The edits to the canonical layout, only those touching `range` when one is given; an error
/// while the text does not parse, as `fsc fmt` gives.
pub fn format(doc: &Document, range: Option<Range>, encoding: Encoding) -> Result<Vec<TextEdit>, String> {
    if !doc.checked.parsed {
        return Err("the file cannot be formatted until it parses".into());
    }
    let formatted = format_program(&doc.program);
    let wanted = range.map(|r| (doc.offset(r.start, encoding), doc.offset(r.end, encoding)));
    let diff = TextDiff::from_lines(doc.text.as_str(), formatted.as_str());
    let old_lines: Vec<usize> = line_starts(&doc.text);
    let new_lines: Vec<usize> = line_starts(&formatted);
    let mut edits = Vec::new();
    for op in diff.ops() {
        if op.tag() == DiffTag::Equal {
            continue;
        }
        let old = op.old_range();
        let new = op.new_range();
        let span = Span::new(old_lines[old.start], old_lines[old.end]);
        if let Some((start, end)) = wanted {
            if span.end < start || span.start > end {
                continue;
            }
        }
        let text = &formatted[new_lines[new.start]..new_lines[new.end]];
        edits.push(TextEdit::new(doc.range(span, encoding), text.to_string()));
    }
    Ok(edits)
}

/// The byte offset of every line's start, and the text's end after the last line.
fn line_starts(text: &str) -> Vec<usize> {
    let mut starts = vec![0];
    starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    if *starts.last().unwrap_or(&0) != text.len() {
        starts.push(text.len());
    }
    starts
}
