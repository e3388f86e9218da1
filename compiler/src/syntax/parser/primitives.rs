//! What every syntax area of the parser shares: the token input and error types, the
//! context beyond the tokens, and small parsers of single tokens and lookaheads.

use crate::diagnostic::Diagnostic;
use crate::span::{LineIndex, Span};
use crate::syntax::ast::Name;
use crate::syntax::token::{FacetWord, Keyword, Token};
use chumsky::input::ValueInput;
use chumsky::prelude::*;
use std::cell::RefCell;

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
