//! Rule chains, read as a flat list of rules, `except` and `else` marks and groups; the layout
//! pass ([`crate::syntax::layout`]) then decides which chain each `else` belongs to.

use super::conditions::condition;
use super::primitives::{ctrl, facet_stop, kw, Context, Error, TokenInput};
use super::terms::term;
use crate::span::Span;
use crate::syntax::ast::{Chain, Cond};
use crate::syntax::layout::{self, ChainItem, RuleHead};
use crate::syntax::token::Keyword;
use chumsky::prelude::*;

fn rule_head<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, RuleHead, Error<'src>> + Clone {
    kw(Keyword::If)
        .ignore_then(condition())
        .then_ignore(kw(Keyword::Then))
        .then(term().labelled("a conclusion"))
        .then(kw(Keyword::Because).ignore_then(term()).or_not())
        .map_with(|((cond, concl), because), e| RuleHead { cond, concl, because, span: Span::from(e.span()) })
}

/// `else CONCL because TERM` is short for `else if true then CONCL because TERM`.
fn short_rule<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, RuleHead, Error<'src>> + Clone {
    term().labelled("a conclusion").then(kw(Keyword::Because).ignore_then(term()).or_not()).map_with(
        |(concl, because), e| RuleHead { cond: Cond::True(concl.span()), concl, because, span: Span::from(e.span()) },
    )
}

/// Tokens that end a broken rule: the next `else`/`except`, or the end of the facet.
fn rule_stop<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, (), Error<'src>> + Clone {
    choice((kw(Keyword::Else).ignored(), kw(Keyword::Except).ignored(), facet_stop()))
}

fn chain_items<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Vec<ChainItem>, Error<'src>> + Clone {
    recursive(|items| {
        let group = items.delimited_by(ctrl('('), ctrl(')')).map_with(|v, e| ChainItem::Group(v, Span::from(e.span())));
        let rule = rule_head().map(ChainItem::Rule);
        let else_part = kw(Keyword::Else)
            .map_with(|_, e| Span::from(e.span()))
            .then(rule_head().or(short_rule()))
            .map(|(s, r)| ChainItem::Else(s, r));
        let broken = choice((kw(Keyword::If), kw(Keyword::Else)))
            .then(super::primitives::skip_until_ahead(rule_stop()))
            .map_with(|_, e| ChainItem::Broken(Span::from(e.span())));
        let except = kw(Keyword::Except).map_with(|_, e| ChainItem::Except(Span::from(e.span())));
        choice((rule.or(else_part).recover_with(via_parser(broken)), except, group))
            .repeated()
            .at_least(1)
            .collect::<Vec<_>>()
    })
}

/// A whole chain, with the layout rule applied.
pub(crate) fn chain<'src, 'a: 'src, I: TokenInput<'src>>(
    ctx: &'a Context<'a>,
) -> impl Parser<'src, I, Chain, Error<'src>> + Clone + 'src {
    chain_items().map(move |items| {
        let (chain, diagnostics) = layout::resolve(items, ctx.src, &ctx.lines);
        ctx.diagnostics.borrow_mut().extend(diagnostics);
        chain
    })
}
