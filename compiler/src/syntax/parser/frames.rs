//! Items of a file: generic frames with their slots and facets, instance frames and cases.

use super::primitives::{
    atom, ctrl, facet_kw, facet_stop, item_head_ahead, kw, number, slot_head_ahead, value_atom, var, Context, Error,
    TokenInput,
};
use super::rules::chain;
use super::terms::{string, term};
use crate::span::Span;
use crate::syntax::ast::*;
use crate::syntax::token::{FacetWord, Keyword, Op, Token};
use chumsky::prelude::*;

fn range_spec<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, RangeSpec, Error<'src>> + Clone {
    let list = value_atom()
        .separated_by(ctrl(','))
        .allow_trailing()
        .collect::<Vec<_>>()
        .delimited_by(ctrl('['), ctrl(']'))
        .map_with(|v, e| RangeSpec::Enum(v, Span::from(e.span())));
    let interval = number()
        .then_ignore(just(Token::Op(Op::DotDot)))
        .then(number())
        .map_with(|((lo, _), (hi, _)), e| RangeSpec::Interval { lo, hi, span: Span::from(e.span()) });
    let named = atom().map(|n| match n.text.as_str() {
        "number" => RangeSpec::Number(n.span),
        "integer" => RangeSpec::Integer(n.span),
        _ => RangeSpec::Frame(n),
    });
    choice((list, interval, named)).labelled("a range: `[v1, v2, ...]`, `number`, `integer`, `LO .. HI` or a frame")
}

fn boolean<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, bool, Error<'src>> + Clone {
    choice((kw(Keyword::True).to(true), kw(Keyword::False).to(false))).labelled("`true` or `false`")
}

fn facet<'src, 'a: 'src, I: TokenInput<'src>>(
    ctx: &'a Context<'a>,
) -> impl Parser<'src, I, Facet, Error<'src>> + Clone + 'src {
    let daemon = |word, kind| facet_kw(word).ignore_then(term()).map(move |t| FacetKind::Daemon(kind, t));
    let known = choice((
        facet_kw(FacetWord::Range).ignore_then(range_spec()).map(FacetKind::Range),
        facet_kw(FacetWord::Default).ignore_then(term()).map(FacetKind::Default),
        facet_kw(FacetWord::IfNeeded).ignore_then(chain(ctx)).map(FacetKind::IfNeeded),
        facet_kw(FacetWord::Cache).ignore_then(boolean()).map(FacetKind::Cache),
        facet_kw(FacetWord::Multivalued).ignore_then(boolean()).map(FacetKind::Multivalued),
        facet_kw(FacetWord::Help).ignore_then(string()).map(|(s, _)| FacetKind::Help(s)),
        daemon(FacetWord::IfNew, DaemonKind::IfNew),
        daemon(FacetWord::IfAdded, DaemonKind::IfAdded),
        daemon(FacetWord::IfReplaced, DaemonKind::IfReplaced),
        daemon(FacetWord::IfRemoved, DaemonKind::IfRemoved),
    ));
    let broken =
        select! { Token::Facet(_) => () }.then(super::primitives::skip_until_ahead(facet_stop())).to(FacetKind::Error);
    // A word that is not a facet, a slot or a frame: kept so the checker can name it.
    let unknown = atom()
        .and_is(slot_head_ahead().not())
        .and_is(item_head_ahead().not())
        .then_ignore(super::primitives::skip_until_ahead(facet_stop()))
        .map(FacetKind::Unknown);
    let keyword = any().map_with(|_, e| Span::from(e.span())).rewind();
    keyword.then(known.recover_with(via_parser(broken)).or(unknown)).map_with(|(keyword, kind), e| Facet {
        comments: Vec::new(),
        kind,
        keyword,
        span: Span::from(e.span()),
    })
}

fn slot_decl<'src, 'a: 'src, I: TokenInput<'src>>(
    ctx: &'a Context<'a>,
) -> impl Parser<'src, I, SlotDecl, Error<'src>> + Clone + 'src {
    let param = var().then_ignore(ctrl(':')).then(atom()).map(|(var, frame)| Param { var, frame });
    let params = param.separated_by(ctrl(',')).allow_trailing().collect::<Vec<_>>().delimited_by(ctrl('('), ctrl(')'));
    atom()
        .then(params.or_not())
        .then_ignore(ctrl(':'))
        .then(facet(ctx).repeated().collect::<Vec<_>>())
        .then_ignore(ctrl(';').or_not())
        .map_with(|((name, params), facets), e| SlotDecl {
            comments: Vec::new(),
            name,
            params: params.unwrap_or_default(),
            facets,
            span: Span::from(e.span()),
        })
        .labelled("a slot declaration")
}

fn name_list<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Vec<Name>, Error<'src>> + Clone {
    let names = atom().separated_by(ctrl(',')).at_least(1).allow_trailing().collect::<Vec<_>>();
    names.clone().delimited_by(ctrl('['), ctrl(']')).or(names)
}

fn frame_decl<'src, 'a: 'src, I: TokenInput<'src>>(
    ctx: &'a Context<'a>,
) -> impl Parser<'src, I, FrameDecl, Error<'src>> + Clone + 'src {
    atom()
        .then_ignore(kw(Keyword::Ako))
        .then(name_list())
        .then(kw(Keyword::With).ignore_then(slot_decl(ctx).repeated().collect::<Vec<_>>()).or_not())
        .then_ignore(ctrl(';').or_not())
        .map_with(|((name, parents), slots), e| FrameDecl {
            comments: Vec::new(),
            name,
            parents,
            slots: slots.unwrap_or_default(),
            span: Span::from(e.span()),
        })
}

fn instance_decl<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, InstanceDecl, Error<'src>> + Clone {
    let kind = choice((kw(Keyword::Frame).to(InstanceKind::Frame), kw(Keyword::Case).to(InstanceKind::Case)));
    let key = atom().or(var());
    let pair = key.then_ignore(ctrl(':')).then(term());
    let values = pair.separated_by(ctrl(',')).allow_trailing().collect::<Vec<_>>().delimited_by(ctrl('['), ctrl(']'));
    kind.then(
        atom()
            .labelled("an instance name")
            .then_ignore(ctrl(','))
            .then(name_list())
            .then(ctrl(',').ignore_then(values).or_not())
            .delimited_by(ctrl('('), ctrl(')')),
    )
    .then_ignore(ctrl(';').or_not())
    .map_with(|(kind, ((id, parents), values)), e| InstanceDecl {
        comments: Vec::new(),
        kind,
        id,
        parents,
        values: values.unwrap_or_default(),
        span: Span::from(e.span()),
    })
}

pub(crate) fn program<'src, 'a: 'src, I: TokenInput<'src>>(
    ctx: &'a Context<'a>,
) -> impl Parser<'src, I, Program, Error<'src>> + 'src {
    let item = choice((frame_decl(ctx).map(Item::Frame), instance_decl().map(Item::Instance)))
        .labelled("a frame declaration, `frame(...)` or `case(...)`");
    let item = item.map(Some).recover_with(skip_then_retry_until(any().ignored(), item_head_ahead().or(end())));
    ctrl(';')
        .repeated()
        .ignore_then(item.then_ignore(ctrl(';').repeated()).repeated().collect::<Vec<_>>())
        .then_ignore(end())
        .map(|items| Program { items: items.into_iter().flatten().collect(), trailing_comments: Vec::new() })
}
