//! Span erasure: sets every [`Span`] of a tree to `Span::default()`, so that two trees parsed
//! from differently laid out texts can be compared for equality of content alone (the formatter's
//! round-trip tests do this).
//!
//! The walk uses an explicit work list instead of recursion, along `else` chains, `except`
//! chains, conditions, operands and terms alike: a partial tree of a broken input (say ten
//! thousand `not` in a row, which the parser reports but still builds) cannot exhaust the stack.

use super::ast::*;
use crate::span::Span;

/// A node still to be visited.
enum Node<'a> {
    Chain(&'a mut Chain),
    Cond(&'a mut Cond),
    Operand(&'a mut Operand),
    Term(&'a mut Term),
}

/// Sets every span in `program` to `Span::default()`.
pub fn erase_spans(program: &mut Program) {
    let mut work: Vec<Node<'_>> = Vec::new();
    for item in &mut program.items {
        match item {
            Item::Frame(f) => {
                erase(&mut f.span);
                name(&mut f.name);
                f.parents.iter_mut().for_each(name);
                for slot in &mut f.slots {
                    erase(&mut slot.span);
                    name(&mut slot.name);
                    for p in &mut slot.params {
                        name(&mut p.var);
                        name(&mut p.frame);
                    }
                    for facet in &mut slot.facets {
                        erase(&mut facet.span);
                        erase(&mut facet.keyword);
                        match &mut facet.kind {
                            FacetKind::Range(r) => range(r),
                            FacetKind::Default(t) | FacetKind::Daemon(_, t) => work.push(Node::Term(t)),
                            FacetKind::IfNeeded(chain) => work.push(Node::Chain(chain)),
                            FacetKind::Unknown(n) => name(n),
                            FacetKind::Cache(_) | FacetKind::Multivalued(_) | FacetKind::Help(_) | FacetKind::Error => {
                            }
                        }
                        drain(&mut work);
                    }
                }
            }
            Item::Instance(i) => {
                erase(&mut i.span);
                name(&mut i.id);
                i.parents.iter_mut().for_each(name);
                for (key, value) in &mut i.values {
                    name(key);
                    work.push(Node::Term(value));
                }
                drain(&mut work);
            }
        }
    }
}

fn erase(span: &mut Span) {
    *span = Span::default();
}

fn name(n: &mut Name) {
    erase(&mut n.span);
}

fn range(r: &mut RangeSpec) {
    match r {
        RangeSpec::Enum(values, span) => {
            values.iter_mut().for_each(name);
            erase(span);
        }
        RangeSpec::Number(span) | RangeSpec::Integer(span) | RangeSpec::Interval { span, .. } => erase(span),
        RangeSpec::Frame(n) => name(n),
    }
}

/// Visits every node on the work list and everything below it.
fn drain<'a>(work: &mut Vec<Node<'a>>) {
    while let Some(node) = work.pop() {
        match node {
            Node::Chain(chain) => {
                for rule in &mut chain.rules {
                    erase(&mut rule.span);
                    work.push(Node::Cond(&mut rule.cond));
                    work.push(Node::Term(&mut rule.concl));
                    if let Some(b) = &mut rule.because {
                        work.push(Node::Term(b));
                    }
                    if let Some(except) = &mut rule.except {
                        work.push(Node::Chain(except));
                    }
                }
            }
            Node::Cond(cond) => match cond {
                Cond::True(span) | Cond::False(span) => erase(span),
                Cond::And(cs) | Cond::Or(cs) => work.extend(cs.iter_mut().map(Node::Cond)),
                Cond::Not(inner, span) => {
                    erase(span);
                    work.push(Node::Cond(inner));
                }
                Cond::Cmp { lhs, rhs, span, .. } => {
                    erase(span);
                    work.push(Node::Operand(lhs));
                    work.push(Node::Operand(rhs));
                }
                Cond::In { operand, set, span } => {
                    erase(span);
                    work.push(Node::Operand(operand));
                    if let InSet::List(items) = set {
                        work.extend(items.iter_mut().map(Node::Term));
                    }
                }
                Cond::Exists { frame, var, body, span } => {
                    erase(span);
                    name(frame);
                    name(var);
                    if let Some(body) = body {
                        work.push(Node::Cond(body));
                    }
                }
                Cond::Test { functor, arg, span } => {
                    erase(span);
                    name(functor);
                    name(arg);
                }
            },
            Node::Operand(operand) => match operand {
                Operand::This(n, span) => {
                    name(n);
                    erase(span);
                }
                Operand::Of(n, inner, span) => {
                    name(n);
                    erase(span);
                    work.push(Node::Operand(inner));
                }
                Operand::SlotOf(slot, var, span) => {
                    name(slot);
                    name(var);
                    erase(span);
                }
                Operand::Var(n) | Operand::Atom(n) => name(n),
                Operand::Number(_, span) => erase(span),
            },
            Node::Term(term) => match term {
                Term::Atom(n) | Term::Var(n) => name(n),
                Term::Number(_, span) | Term::Str(_, span) => erase(span),
                Term::Compound { functor, args, span } => {
                    name(functor);
                    erase(span);
                    work.extend(args.iter_mut().map(Node::Term));
                }
                Term::List(items, span) => {
                    erase(span);
                    work.extend(items.iter_mut().map(Node::Term));
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::parser::parse;

    #[test]
    fn layout_does_not_matter_after_erasure() {
        let a = "h ako object with\n    s:\n        range [a, b]\n        if_needed\n            if this s == a and not exists f(X) and g(X) then b(X, [1, \"q\"]) because c\n                except\n                if x of this s in [a] then a\n            else b\n";
        let b = "h ako object with s: range [a,b] if_needed if this s == a and not exists f(X) and g(X)\n then b(X,[1,\"q\"]) because c except if x of this s in [a] then a\nelse b";
        let (mut pa, da) = parse(a);
        let (mut pb, db) = parse(b);
        assert!(da.is_empty() && db.is_empty(), "{da:?} {db:?}");
        assert_ne!(pa, pb);
        erase_spans(&mut pa);
        erase_spans(&mut pb);
        assert_eq!(pa, pb);
    }
}
