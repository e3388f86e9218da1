//! The parser (chumsky over tokens), one file per syntax area. Errors are recovered at the level
//! of a rule, a facet and an item, so one broken rule gives one error and the rest is checked.

mod conditions;
mod frames;
mod primitives;
mod rules;
mod terms;

use super::ast::Program;
use super::lexer::{self, Spanned};
use super::token::Token;
use crate::diagnostic::Diagnostic;
use crate::span::{LineIndex, Span};
use chumsky::input::Input;
use chumsky::prelude::*;
use primitives::Context;
use std::cell::RefCell;

/// Parses a whole file. Always gives a tree (possibly partial) and every diagnostic found.
pub fn parse(src: &str) -> (Program, Vec<Diagnostic>) {
    let lexed = lexer::lex(src);
    let mut diagnostics = lexed.errors;
    let ctx = Context { src, lines: LineIndex::new(src), diagnostics: RefCell::new(Vec::new()) };
    let tokens: &[Spanned<Token<'_>>] = &lexed.tokens;
    let eoi = SimpleSpan::from(src.len()..src.len());
    let (program, errors) = frames::program(&ctx).parse(tokens.map(eoi, |(t, s)| (t, s))).into_output_errors();
    diagnostics.extend(errors.iter().map(syntax_error));
    diagnostics.extend(ctx.diagnostics.into_inner());
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
    diagnostics.dedup();
    let mut program = program.unwrap_or_default();
    super::comments::attach(&mut program, lexed.comments);
    (program, diagnostics)
}

fn syntax_error(e: &Rich<'_, Token<'_>, SimpleSpan>) -> Diagnostic {
    let span = Span::from(*e.span());
    match e.reason() {
        chumsky::error::RichReason::Custom(msg) => {
            let (message, help) = match msg.split_once("\nhelp: ") {
                Some((m, h)) => (m.to_string(), Some(h.to_string())),
                None => (msg.clone(), None),
            };
            Diagnostic::error("E0101", message, span).with_help_opt(help)
        }
        _ => {
            let mut expected: Vec<String> = e.expected().map(pattern).collect();
            expected.sort();
            expected.dedup();
            let expected = match expected.len() {
                0 => "something else".to_string(),
                1 => expected.remove(0),
                n if n > 8 => format!("{}, or another token", expected[..8].join(", ")),
                _ => {
                    let last = expected.pop().unwrap_or_default();
                    format!("{} or {}", expected.join(", "), last)
                }
            };
            let (message, label) = match e.found() {
                Some(t) => (format!("expected {expected}, found {t}"), format!("unexpected {t}")),
                None => (format!("expected {expected}, found the end of the file"), "the file ends here".to_string()),
            };
            Diagnostic::error("E0100", message, span).with_label(label)
        }
    }
}

fn pattern(p: &chumsky::error::RichPattern<'_, Token<'_>>) -> String {
    use chumsky::error::RichPattern;
    match p {
        RichPattern::Token(t) => format!("{}", **t),
        RichPattern::Label(l) => l.to_string(),
        RichPattern::Identifier(i) => format!("`{i}`"),
        RichPattern::Any => "any token".to_string(),
        RichPattern::SomethingElse => "something else".to_string(),
        RichPattern::EndOfInput => "the end of the file".to_string(),
        other => other.to_string(),
    }
}
