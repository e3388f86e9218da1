//! Byte offsets, which the compiler's spans use, to LSP positions and back. A position's
//! character counts UTF-16 code units unless the client and the server agreed on UTF-8.

use framescript::span::{LineIndex, Span};
use lsp_types::{Position, Range};

/// How a position's `character` counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    Utf8,
    Utf16,
}

/// One text's lines, for converting in both directions.
#[derive(Debug, Clone)]
pub struct Lines {
    index: LineIndex,
    len: usize,
    line_count: usize,
}

impl Lines {
    pub fn new(text: &str) -> Lines {
        Lines { index: LineIndex::new(text), len: text.len(), line_count: text.matches('\n').count() + 1 }
    }

    pub fn position(&self, text: &str, offset: usize, encoding: Encoding) -> Position {
        let mut offset = offset.min(self.len);
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.index.line(offset);
        let start = self.index.line_start(line);
        let before = &text[start..offset];
        let character = match encoding {
            Encoding::Utf8 => before.len(),
            Encoding::Utf16 => before.encode_utf16().count(),
        };
        Position::new(line as u32, character as u32)
    }

    pub fn range(&self, text: &str, span: Span, encoding: Encoding) -> Range {
        Range::new(self.position(text, span.start, encoding), self.position(text, span.end, encoding))
    }

    /// The byte offset of a position; a position past the end of its line or of the text is
    /// taken to that end, as the protocol asks.
    pub fn offset(&self, text: &str, position: Position, encoding: Encoding) -> usize {
        let line = position.line as usize;
        if line >= self.line_count {
            return self.len;
        }
        let start = self.index.line_start(line);
        let end = if line + 1 < self.line_count { self.index.line_start(line + 1) - 1 } else { self.len };
        let line_text = &text[start..end];
        let wanted = position.character as usize;
        let mut units = 0;
        for (i, c) in line_text.char_indices() {
            if units >= wanted {
                return start + i;
            }
            units += match encoding {
                Encoding::Utf8 => c.len_utf8(),
                Encoding::Utf16 => c.len_utf16(),
            };
        }
        end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_counts_code_units_and_utf8_bytes() {
        let text = "a\n% é𝄞x\nlast";
        let lines = Lines::new(text);
        let x = text.find('x').unwrap();
        assert_eq!(lines.position(text, x, Encoding::Utf16), Position::new(1, 5));
        assert_eq!(lines.position(text, x, Encoding::Utf8), Position::new(1, 8));
        assert_eq!(lines.offset(text, Position::new(1, 5), Encoding::Utf16), x);
        assert_eq!(lines.offset(text, Position::new(1, 8), Encoding::Utf8), x);
        assert_eq!(lines.offset(text, Position::new(1, 99), Encoding::Utf16), text.find("\nlast").unwrap());
        assert_eq!(lines.offset(text, Position::new(9, 0), Encoding::Utf16), text.len());
        assert_eq!(lines.position(text, text.len(), Encoding::Utf16), Position::new(2, 4));
    }
}
