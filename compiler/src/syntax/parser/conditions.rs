//! Conditions (`docs/language.md`, "Rules"): `or` below `and` below `not`; `exists F(X) and ...` takes the
//! rest of its conjunction as its body.

use super::primitives::{atom, ctrl, kw, number, value_atom, var, Error, TokenInput};
use crate::span::Span;
use crate::syntax::ast::{CmpOp, Cond, InSet, Operand};
use crate::syntax::lexer::MAX_NESTING;
use crate::syntax::token::{Keyword, Op, Token};
use chumsky::prelude::*;

use super::terms::term;

fn operand<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Operand, Error<'src>> + Clone {
    let this = kw(Keyword::This).ignore_then(atom()).map_with(|slot, e| Operand::This(slot, Span::from(e.span())));
    let slot_of = atom()
        .then(var().delimited_by(ctrl('('), ctrl(')')))
        .map_with(|(slot, x), e| Operand::SlotOf(slot, x, Span::from(e.span())));
    let base = choice((
        this,
        slot_of,
        var().map(Operand::Var),
        value_atom().map(Operand::Atom),
        number().map(|(n, s)| Operand::Number(n, s)),
    ));
    // `a of b of X` is read right to left; a loop, not recursion, so long chains are safe.
    atom().then_ignore(kw(Keyword::Of)).repeated().collect::<Vec<_>>().then(base).validate(
        |(mut slots, base), e, emitter| {
            if slots.len() > MAX_NESTING {
                emitter.emit(Rich::custom(e.span(), format!("more than {MAX_NESTING} `of` in a row")));
                // Reported; keep the tree shallow so later phases cannot exhaust the stack.
                slots.truncate(MAX_NESTING);
            }
            slots.into_iter().rev().fold(base, |inner, slot| {
                let span = slot.span.to(inner.span());
                Operand::Of(slot, Box::new(inner), span)
            })
        },
    )
}

#[derive(Clone)]
enum Tail {
    Cmp(CmpOp, Operand),
    In(InSet),
}

fn comparison<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Cond, Error<'src>> + Clone {
    let op = select! {
        Token::Op(Op::Eq) => CmpOp::Eq,
        Token::Op(Op::Ne) => CmpOp::Ne,
        Token::Op(Op::Lt) => CmpOp::Lt,
        Token::Op(Op::Le) => CmpOp::Le,
        Token::Op(Op::Gt) => CmpOp::Gt,
        Token::Op(Op::Ge) => CmpOp::Ge,
    }
    .labelled("a comparison");
    let set = choice((
        term()
            .separated_by(ctrl(','))
            .allow_trailing()
            .collect::<Vec<_>>()
            .delimited_by(ctrl('['), ctrl(']'))
            .map(InSet::List),
        number()
            .then_ignore(just(Token::Op(Op::DotDot)))
            .then(number())
            .map(|((lo, _), (hi, _))| InSet::Interval { lo, hi }),
    ));
    let tail = choice((
        op.then(operand()).map(|(op, rhs)| Tail::Cmp(op, rhs)),
        kw(Keyword::In).ignore_then(set).map(Tail::In),
    ));
    let compared = operand().then(tail).map_with(|(lhs, tail), e| {
        let span = Span::from(e.span());
        match tail {
            Tail::Cmp(op, rhs) => Cond::Cmp { lhs, op, rhs, span },
            Tail::In(set) => Cond::In { operand: lhs, set, span },
        }
    });
    // `F(X)` / `V(X)` alone: a frame test or a slot-value test, resolved by the checker.
    let test = atom().then(var().delimited_by(ctrl('('), ctrl(')'))).map_with(|(functor, arg), e| Cond::Test {
        functor,
        arg,
        span: Span::from(e.span()),
    });
    compared.or(test)
}

pub(crate) fn condition<'src, I: TokenInput<'src>>() -> impl Parser<'src, I, Cond, Error<'src>> + Clone {
    recursive(|cond| {
        let conjunction = recursive(|conjunction| {
            let exists = kw(Keyword::Exists)
                .ignore_then(atom())
                .then(var().delimited_by(ctrl('('), ctrl(')')))
                .then(kw(Keyword::And).ignore_then(conjunction).or_not())
                .map_with(|((frame, var), body), e| Cond::Exists {
                    frame,
                    var,
                    body: body.map(Box::new),
                    span: Span::from(e.span()),
                });
            let primary = choice((
                kw(Keyword::True).map_with(|_, e| Cond::True(Span::from(e.span()))),
                kw(Keyword::False).map_with(|_, e| Cond::False(Span::from(e.span()))),
                exists,
                cond.delimited_by(ctrl('('), ctrl(')')),
                comparison(),
            ));
            let unary = kw(Keyword::Not)
                .map_with(|_, e| Span::from(e.span()))
                .repeated()
                .collect::<Vec<_>>()
                .then(primary)
                .validate(|(mut nots, c), e, emitter| {
                    if nots.len() > MAX_NESTING {
                        emitter.emit(Rich::custom(e.span(), format!("more than {MAX_NESTING} `not` in a row")));
                        // Reported; keep the tree shallow so later phases cannot exhaust the stack.
                        nots.truncate(MAX_NESTING);
                    }
                    nots.into_iter().rev().fold(c, |inner, s| {
                        let span = s.to(inner.span());
                        Cond::Not(Box::new(inner), span)
                    })
                });
            unary.separated_by(kw(Keyword::And)).at_least(1).collect::<Vec<_>>().map(|mut cs| {
                if cs.len() == 1 {
                    cs.remove(0)
                } else {
                    Cond::And(cs)
                }
            })
        });
        conjunction.separated_by(kw(Keyword::Or)).at_least(1).collect::<Vec<_>>().map(|mut cs| {
            if cs.len() == 1 {
                cs.remove(0)
            } else {
                Cond::Or(cs)
            }
        })
    })
    .validate(|c, e, emitter| {
        let depth = depth(&c);
        if depth <= MAX_CONDITION_DEPTH {
            return c;
        }
        emitter.emit(Rich::custom(
            e.span(),
            format!(
                "condition nested too deeply: {depth} levels, at most {MAX_CONDITION_DEPTH}\nhelp: split it into several rules, or into slots decided by rules of their own"
            ),
        ));
        // Reported; a shallow stand-in keeps every later phase within its stack.
        Cond::False(Span::from(e.span()))
    })
}

/// Conditions may nest this deep (`not`, `and`, `or`, `exists` and brackets together), so the
/// recursive phases after the parser have a known bound.
pub const MAX_CONDITION_DEPTH: usize = 128;

/// How deep a condition nests, measured without recursion.
fn depth(c: &Cond) -> usize {
    let mut deepest = 0;
    let mut stack = vec![(c, 1)];
    while let Some((c, d)) = stack.pop() {
        deepest = deepest.max(d);
        match c {
            Cond::And(cs) | Cond::Or(cs) => stack.extend(cs.iter().map(|c| (c, d + 1))),
            Cond::Not(inner, _) => stack.push((inner, d + 1)),
            Cond::Exists { body: Some(b), .. } => stack.push((b, d + 1)),
            _ => {}
        }
    }
    deepest
}
