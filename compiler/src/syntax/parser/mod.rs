//! The parser (chumsky over tokens), one file per syntax area. Errors are recovered at the level
//! of a rule, a facet and an item, so one broken rule gives one error and the rest is checked.

mod conditions;
mod frames;
mod rules;
mod terms;

use super::ast::{Name, Program};
use super::lexer::{self, Spanned};
use super::token::{FacetWord, Keyword, Token};
use crate::diagnostic::Diagnostic;
use crate::span::{LineIndex, Span};
use chumsky::input::{Input, ValueInput};
use chumsky::prelude::*;
use std::cell::RefCell;

pub(crate) use rules::{ChainItem, RuleHead};

pub(crate) type Error<'src> = extra::Err<Rich<'src, Token<'src>, SimpleSpan>>;

pub(crate) trait TokenInput<'src>: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan> {}
impl<'src, I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>> TokenInput<'src> for I {}

/// What the grammar needs beyond the tokens: the text, for the layout rule of `else`, and a
/// place to put diagnostics that are not chumsky's own.
pub(crate) struct Context<'a> {
    pub src: &'a str,
    pub lines: LineIndex,
    pub diagnostics: RefCell<Vec<Diagnostic>>,
}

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

// Small parsers shared by every syntax area.

pub(crate) fn kw<'src, I: TokenInput<'src>>(k: Keyword) -> impl Parser<'src, I, Token<'src>, Error<'src>> + Clone {
    just(Token::Kw(k))
}

pub(crate) fn facet_kw<'src, I: TokenInput<'src>>(
    k: FacetWord,
) -> impl Parser<'src, I, Token<'src>, Error<'src>> + Clone {
    just(Token::Facet(k))
}

pub(crate) fn ctrl<'src, I: TokenInput<'src>>(c: char) -> impl Parser<'src, I, Token<'src>, Error<'src>> + Clone {
    just(Token::Ctrl(c))
}

pub(crate) fn atom<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Name, Error<'src>> + Clone {
    select! { Token::Atom(s) = e => Name::new(s, Span::from(e.span())) }.labelled("a name")
}

/// An atom, or `true`/`false` where a value is expected (`range [true, false]`).
pub(crate) fn value_atom<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Name, Error<'src>> + Clone {
    select! {
        Token::Atom(s) = e => Name::new(s, Span::from(e.span())),
        Token::Kw(Keyword::True) = e => Name::new("true", Span::from(e.span())),
        Token::Kw(Keyword::False) = e => Name::new("false", Span::from(e.span())),
    }
    .labelled("a name")
}

pub(crate) fn var<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Name, Error<'src>> + Clone {
    select! { Token::Var(s) = e => Name::new(s, Span::from(e.span())) }.labelled("a variable")
}

pub(crate) fn number<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (f64, Span), Error<'src>> + Clone {
    select! { Token::Num(n) = e => (n, Span::from(e.span())) }.labelled("a number")
}

/// The start of a slot declaration: `NAME:` or `NAME(Var: ...`.
pub(crate) fn slot_head_ahead<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (), Error<'src>> + Clone {
    atom().then(ctrl(':').or(ctrl('(').then(var()).then(ctrl(':')).to(Token::Ctrl(':')))).ignored()
}

/// The start of a top-level item: `NAME ako`, `frame(`, `case(`.
pub(crate) fn item_head_ahead<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (), Error<'src>> + Clone {
    choice((atom().then(kw(Keyword::Ako)).ignored(), kw(Keyword::Frame).ignored(), kw(Keyword::Case).ignored()))
}

/// Where a broken facet's tokens stop being skipped.
pub(crate) fn facet_stop<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (), Error<'src>> + Clone {
    choice((select! { Token::Facet(_) => () }, ctrl(';').ignored(), slot_head_ahead(), item_head_ahead()))
}

/// Skips tokens up to (not including) the next `stop`, and reports the skipped span.
pub(crate) fn skip_until_ahead<'src, I: TokenInput<'src>>(
    stop: impl Parser<'src, I, (), Error<'src>> + Clone,
) -> impl Parser<'src, I, (), Error<'src>> + Clone {
    any().and_is(stop.not()).repeated().ignored()
}
