//! Terms: conclusions, `because` reasons, daemon actions and instance values.

use super::primitives::{ctrl, number, value_atom, var, Error, TokenInput};
use crate::span::Span;
use crate::syntax::ast::Term;
use crate::syntax::token::Token;
use chumsky::prelude::*;

/// Resolves the escapes of a string's text.
pub(crate) fn unescape(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('n') => out.push('\n'),
            Some('t') => out.push('\t'),
            Some(other) => out.push(other),
            None => out.push('\\'),
        }
    }
    out
}

pub(crate) fn string<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (String, Span), Error<'src>> + Clone {
    select! { Token::Str(s) = e => (unescape(s), Span::from(e.span())) }.labelled("a string")
}

pub(crate) fn term<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Term, Error<'src>> + Clone {
    recursive(|term| {
        let items = term.separated_by(ctrl(',')).allow_trailing().collect::<Vec<_>>();
        let compound = value_atom().then(items.clone().delimited_by(ctrl('('), ctrl(')')).or_not()).map_with(
            |(functor, args), e| match args {
                Some(args) => Term::Compound { functor, args, span: Span::from(e.span()) },
                None => Term::Atom(functor),
            },
        );
        let list = items.delimited_by(ctrl('['), ctrl(']')).map_with(|v, e| Term::List(v, Span::from(e.span())));
        choice((
            compound,
            var().map(Term::Var),
            number().map(|(n, s)| Term::Number(n, s)),
            string().map(|(s, span)| Term::Str(s, span)),
            list,
        ))
    })
    .labelled("a term")
}
