//! Puts comments back on the tree: each comment becomes a leading comment of the first item,
//! slot, facet or rule that starts after it, so the formatter can print it there.

use super::ast::{Chain, Program};
use crate::span::Span;

struct Cursor {
    comments: std::vec::IntoIter<(String, Span)>,
    next: Option<(String, Span)>,
}

impl Cursor {
    fn take_before(&mut self, start: usize, into: &mut Vec<String>) {
        while let Some((text, span)) = &self.next {
            if span.end > start {
                break;
            }
            into.push(text.trim_end().to_string());
            let _ = span;
            self.next = self.comments.next();
        }
    }
}

pub(crate) fn attach(program: &mut Program, comments: Vec<(String, Span)>) {
    let mut comments = comments.into_iter();
    let next = comments.next();
    let mut cursor = Cursor { comments, next };
    for item in &mut program.items {
        match item {
            super::ast::Item::Frame(f) => {
                cursor.take_before(f.span.start, &mut f.comments);
                for slot in &mut f.slots {
                    cursor.take_before(slot.span.start, &mut slot.comments);
                    for facet in &mut slot.facets {
                        cursor.take_before(facet.span.start, &mut facet.comments);
                        if let super::ast::FacetKind::IfNeeded(chain) = &mut facet.kind {
                            chain_comments(chain, &mut cursor);
                        }
                    }
                }
            }
            super::ast::Item::Instance(i) => cursor.take_before(i.span.start, &mut i.comments),
        }
    }
    cursor.take_before(usize::MAX, &mut program.trailing_comments);
}

fn chain_comments(chain: &mut Chain, cursor: &mut Cursor) {
    for rule in &mut chain.rules {
        cursor.take_before(rule.span.start, &mut rule.comments);
        if let Some(except) = &mut rule.except {
            chain_comments(except, cursor);
        }
    }
}
