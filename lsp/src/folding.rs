//! Folding ranges: frames, slots, the except chains of rules, instances and block comments.

use crate::document::Document;
use crate::position::Encoding;
use framescript::span::Span;
use framescript::syntax::ast::{Chain, FacetKind, Item};
use lsp_types::{FoldingRange, FoldingRangeKind};

pub fn ranges(doc: &Document, encoding: Encoding) -> Vec<FoldingRange> {
    let mut spans = Vec::new();
    for item in &doc.program.items {
        match item {
            Item::Frame(f) => {
                spans.push((f.span, None));
                for s in &f.slots {
                    spans.push((s.span, None));
                    for facet in &s.facets {
                        if let FacetKind::IfNeeded(chain) = &facet.kind {
                            excepts(chain, &mut spans);
                        }
                    }
                }
            }
            Item::Instance(i) => spans.push((i.span, None)),
        }
    }
    for (text, span) in framescript::syntax::lexer::lex(&doc.text).comments {
        if text.contains('\n') {
            spans.push((span, Some(FoldingRangeKind::Comment)));
        }
    }
    let mut out: Vec<FoldingRange> = spans
        .into_iter()
        .filter_map(|(span, kind)| {
            let range = doc.range(span, encoding);
            (range.end.line > range.start.line).then_some(FoldingRange {
                start_line: range.start.line,
                end_line: range.end.line,
                kind,
                ..FoldingRange::default()
            })
        })
        .collect();
    out.sort_by_key(|r| (r.start_line, std::cmp::Reverse(r.end_line)));
    out.dedup_by_key(|r| (r.start_line, r.end_line));
    out
}

/// A rule with an except chain folds from the rule to the chain's last rule.
fn excepts(chain: &Chain, out: &mut Vec<(Span, Option<FoldingRangeKind>)>) {
    for rule in &chain.rules {
        if let Some(except) = &rule.except {
            if let Some(last) = except.rules.last() {
                out.push((rule.span.to(last.span), None));
            }
            excepts(except, out);
        }
    }
}
