//! Semantic tokens: the compiler's lexer for keywords, numbers, strings, operators, variables
//! and comments, and the [`Index`](crate::index::Index) for what each name is (a frame, a
//! slot, a value, an instance or a case), so that an editor colours by meaning.

use crate::document::Document;
use crate::index::Symbol;
use crate::position::Encoding;
use framescript::span::Span;
use framescript::syntax::lexer::lex;
use framescript::syntax::token::Token;
use lsp_types::{SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokensLegend};

/// The token types, in the legend's order.
pub const TYPES: [SemanticTokenType; 10] = [
    SemanticTokenType::KEYWORD,
    SemanticTokenType::NUMBER,
    SemanticTokenType::STRING,
    SemanticTokenType::OPERATOR,
    SemanticTokenType::PARAMETER,
    SemanticTokenType::COMMENT,
    SemanticTokenType::CLASS,
    SemanticTokenType::PROPERTY,
    SemanticTokenType::ENUM_MEMBER,
    SemanticTokenType::VARIABLE,
];

/// `declaration` on a name's declaration; `readonly` on a cornerstone case, which is never
/// live.
pub const MODIFIERS: [SemanticTokenModifier; 2] = [SemanticTokenModifier::DECLARATION, SemanticTokenModifier::READONLY];

pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend { token_types: TYPES.to_vec(), token_modifiers: MODIFIERS.to_vec() }
}

fn kind(t: SemanticTokenType) -> u32 {
    TYPES.iter().position(|x| *x == t).unwrap_or(0) as u32
}

pub fn tokens(doc: &Document, encoding: Encoding) -> Vec<SemanticToken> {
    let lexed = lex(&doc.text);
    let mut spans: Vec<(Span, u32, u32)> = Vec::new();
    for (token, span) in &lexed.tokens {
        let span = Span::from(*span);
        let (t, modifiers) = match token {
            Token::Kw(_) | Token::Facet(_) => (SemanticTokenType::KEYWORD, 0),
            Token::Num(_) => (SemanticTokenType::NUMBER, 0),
            Token::Str(_) => (SemanticTokenType::STRING, 0),
            Token::Op(_) => (SemanticTokenType::OPERATOR, 0),
            Token::Var(_) => (SemanticTokenType::PARAMETER, 0),
            Token::Ctrl(_) => continue,
            Token::Atom(_) => {
                let Some(o) = doc.index.at(span.start).filter(|o| o.span == span) else { continue };
                let declaration = u32::from(o.declares);
                match &o.symbol {
                    Symbol::Frame(_) => (SemanticTokenType::CLASS, declaration),
                    Symbol::Slot { .. } => (SemanticTokenType::PROPERTY, declaration),
                    Symbol::Value(_) => (SemanticTokenType::ENUM_MEMBER, declaration),
                    Symbol::Instance(_) => (SemanticTokenType::VARIABLE, declaration),
                    Symbol::Case(_) => (SemanticTokenType::VARIABLE, declaration | 2),
                }
            }
        };
        spans.push((span, kind(t), modifiers));
    }
    for (_, span) in &lexed.comments {
        spans.push((*span, kind(SemanticTokenType::COMMENT), 0));
    }
    spans.sort_by_key(|(s, ..)| s.start);
    encode(doc, &spans, encoding)
}

/// The protocol's relative encoding, one token per line of a token that spans lines.
fn encode(doc: &Document, spans: &[(Span, u32, u32)], encoding: Encoding) -> Vec<SemanticToken> {
    let mut out = Vec::new();
    let (mut line, mut start) = (0, 0);
    for &(span, token_type, modifiers) in spans {
        let mut from = span.start;
        while from < span.end {
            let end = doc.text[from..span.end].find('\n').map_or(span.end, |i| from + i);
            let (a, b) = (doc.lines.position(&doc.text, from, encoding), doc.lines.position(&doc.text, end, encoding));
            if b.character > a.character {
                let delta_line = a.line - line;
                let delta_start = if delta_line == 0 { a.character - start } else { a.character };
                out.push(SemanticToken {
                    delta_line,
                    delta_start,
                    length: b.character - a.character,
                    token_type,
                    token_modifiers_bitset: modifiers,
                });
                (line, start) = (a.line, a.character);
            }
            from = end + 1;
        }
    }
    out
}
