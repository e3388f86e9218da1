//! PDDL's surface: s-expressions. The tokens (parentheses, symbols, `;` comments) come from a
//! chumsky lexer; the trees are built with an explicit stack, so that no nesting can exhaust
//! the stack here, and deeper nesting than the later recursive phases take is refused.
//! PDDL is case-insensitive: symbols are kept in lower case.

use chumsky::prelude::*;
use diagnostics::{Diagnostic, Span};

/// Lists may nest this deep; the phases after this one recurse over formulas.
pub const MAX_NESTING: usize = 100;

/// A symbol or a list, with where it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sexp {
    pub kind: SexpKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SexpKind {
    Symbol(String),
    List(Vec<Sexp>),
}

impl Sexp {
    pub fn symbol(&self) -> Option<&str> {
        match &self.kind {
            SexpKind::Symbol(s) => Some(s),
            SexpKind::List(_) => None,
        }
    }

    pub fn list(&self) -> Option<&[Sexp]> {
        match &self.kind {
            SexpKind::List(items) => Some(items),
            SexpKind::Symbol(_) => None,
        }
    }

    /// A list's first element, when it is a symbol: the keyword of `(and ...)`, `(:action ...)`.
    pub fn head(&self) -> Option<&str> {
        self.list()?.first()?.symbol()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Token<'src> {
    Open,
    Close,
    Symbol(&'src str),
}

fn lexer<'src>() -> impl Parser<'src, &'src str, Vec<(Token<'src>, SimpleSpan)>, extra::Err<Rich<'src, char>>> {
    let comment = just(';').then(none_of('\n').repeated()).ignored();
    let gap = choice((text::whitespace().at_least(1), comment)).repeated();
    let token = choice((
        just('(').to(Token::Open),
        just(')').to(Token::Close),
        none_of("() \t\r\n;").repeated().at_least(1).to_slice().map(Token::Symbol),
    ))
    .map_with(|t, e| (t, e.span()));
    gap.ignore_then(token.then_ignore(gap).repeated().collect()).then_ignore(end())
}

/// The trees of a whole text, or what is wrong with it.
pub fn read(src: &str) -> Result<Vec<Sexp>, Vec<Diagnostic>> {
    let (tokens, errors) = lexer().parse(src).into_output_errors();
    if !errors.is_empty() || tokens.is_none() {
        return Err(errors
            .iter()
            .map(|e| Diagnostic::error("P0001", format!("unexpected {:?}", e.found()), Span::from(*e.span())))
            .collect());
    }
    let mut open: Vec<(usize, Vec<Sexp>)> = Vec::new();
    let mut top = Vec::new();
    for (token, span) in tokens.unwrap_or_default() {
        match token {
            Token::Open => {
                if open.len() == MAX_NESTING {
                    let message = format!("lists nest more than {MAX_NESTING} deep");
                    return Err(
                        vec![Diagnostic::error("P0003", message, Span::from(span)).with_label("too deep here")],
                    );
                }
                open.push((span.start, Vec::new()));
            }
            Token::Close => {
                let Some((start, items)) = open.pop() else {
                    return Err(vec![Diagnostic::error("P0002", "a `)` that closes nothing", Span::from(span))
                        .with_label("no `(` before it is open")]);
                };
                let list = Sexp { kind: SexpKind::List(items), span: Span::new(start, span.end) };
                match open.last_mut() {
                    Some((_, parent)) => parent.push(list),
                    None => top.push(list),
                }
            }
            Token::Symbol(s) => {
                let symbol = Sexp { kind: SexpKind::Symbol(s.to_lowercase()), span: Span::from(span) };
                match open.last_mut() {
                    Some((_, parent)) => parent.push(symbol),
                    None => top.push(symbol),
                }
            }
        }
    }
    if let Some((start, _)) = open.last() {
        let end = src.len();
        return Err(vec![Diagnostic::error("P0002", "a `(` is never closed", Span::new(*start, *start + 1))
            .with_label("opened here")
            .with_secondary(Span::new(end, end), "the text ends here")]);
    }
    Ok(top)
}
