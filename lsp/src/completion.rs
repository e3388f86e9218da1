//! Completion from what stands before the cursor on its line: slot names after `this`, a
//! slot's range values after `==`, `\=` (`!=`) and `in`, frame names after `ako`, facet names
//! where a facet goes, and a rule snippet laid out as the `else` rule needs it.

use crate::document::Document;
use framescript::kb::{FrameId, KnowledgeBase, Range as SlotRange};
use framescript::syntax::ast::Item;
use lsp_types::{CompletionItem, CompletionItemKind, InsertTextFormat};

/// The facet words, with what each is for.
const FACETS: [(&str, &str); 10] = [
    ("range", "what the slot may hold"),
    ("default", "the value when nothing is stored and no rule gives one"),
    ("if_needed", "the rules that decide the value on read"),
    ("cache", "store the value the rules computed"),
    ("multivalued", "the slot holds a set of values"),
    ("help", "shown when a value outside the range is put in"),
    ("if_new", "runs when an instance is made"),
    ("if_added", "runs when a value is added"),
    ("if_replaced", "runs when a value is replaced; `rdr_frame([...])` starts learning"),
    ("if_removed", "runs when a value is removed"),
];

pub fn complete(doc: &Document, offset: usize) -> Vec<CompletionItem> {
    let kb = doc.names();
    let text = &doc.text[..offset.min(doc.text.len())];
    let line = &text[text.rfind('\n').map_or(0, |i| i + 1)..];
    let before = trim_word(line);
    let words: Vec<&str> =
        before.split(|c: char| c.is_whitespace() || c == ',' || c == '[').filter(|w| !w.is_empty()).collect();
    let frame = enclosing_frame(doc, offset);
    let last = words.last().copied().unwrap_or("");

    if last == "this" {
        return frame.map_or_else(Vec::new, |f| slot_items(kb, f));
    }
    if let Some(slot) = compared_slot(&words) {
        return frame.and_then(|f| kb.slot(f, slot)).map_or_else(Vec::new, |(_, s)| match &s.range {
            SlotRange::Enum(values) => values
                .iter()
                .map(|v| item(v, CompletionItemKind::ENUM_MEMBER, Some(format!("a value of `{slot}`"))))
                .collect(),
            _ => Vec::new(),
        });
    }
    if words.contains(&"ako") && !words.contains(&"with") {
        return kb.frames.iter().map(|f| item(&f.name, CompletionItemKind::CLASS, Some("frame".into()))).collect();
    }
    if words.is_empty() && frame.is_some() && line.starts_with(char::is_whitespace) {
        let mut items: Vec<CompletionItem> =
            FACETS.iter().map(|(w, why)| item(w, CompletionItemKind::KEYWORD, Some(why.to_string()))).collect();
        items.push(rule_snippet(line.len() - line.trim_start().len()));
        return items;
    }
    if words.last().is_some_and(|w| w.ends_with("if_needed")) || before.trim_end().ends_with("else") {
        return vec![rule_snippet(line.len() - line.trim_start().len())];
    }
    Vec::new()
}

/// The line up to the start of the word being typed.
fn trim_word(line: &str) -> &str {
    line.trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_')
}

/// `this SLOT ==`, `this SLOT \=`, `this SLOT in`: the slot whose values come next.
fn compared_slot<'a>(words: &[&'a str]) -> Option<&'a str> {
    let [.., this, slot, op] = words else { return None };
    let compares = matches!(*op, "==" | "=" | "\\=" | "!=" | "in");
    (compares && *this == "this").then_some(*slot)
}

fn slot_items(kb: &KnowledgeBase, frame: FrameId) -> Vec<CompletionItem> {
    kb.visible_slots(frame)
        .into_iter()
        .map(|(from, s)| {
            let detail = format!("{} (from `{}`)", s.range.text(kb), kb.frames[from].name);
            item(&s.name, CompletionItemKind::FIELD, Some(detail))
        })
        .collect()
}

/// The frame whose declaration the cursor is in: the last one that starts before it, so that
/// a declaration half typed still counts.
fn enclosing_frame(doc: &Document, offset: usize) -> Option<FrameId> {
    doc.program
        .items
        .iter()
        .rev()
        .find_map(|i| match i {
            Item::Frame(f) if f.span.start <= offset => Some(f),
            _ => None,
        })
        .and_then(|f| doc.names().frame(&f.name.text))
}

fn item(label: &str, kind: CompletionItemKind, detail: Option<String>) -> CompletionItem {
    CompletionItem { label: label.to_string(), kind: Some(kind), detail, ..CompletionItem::default() }
}

/// A rule with an exception and an `else`: `except` one level deeper, the exception's rules at
/// its column, and `else` back at the rule's column, so the `else` belongs to the rule's chain.
fn rule_snippet(indent: usize) -> CompletionItem {
    let pad = " ".repeat(indent);
    let body = format!(
        "if ${{1:true}} then ${{2:conclusion}} because ${{3:case0}}\n{pad}    except\n{pad}    if ${{4:condition}} then ${{5:conclusion}}\n{pad}else ${{6:conclusion}}"
    );
    CompletionItem {
        label: "if … then … except … else".into(),
        kind: Some(CompletionItemKind::SNIPPET),
        detail: Some("a rule with an exception and an else, laid out for the else rule".into()),
        insert_text: Some(body),
        insert_text_format: Some(InsertTextFormat::SNIPPET),
        ..CompletionItem::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use framescript::syntax::ast::FacetKind;

    /// The snippet, its placeholders filled with their defaults, parses as a rule with an
    /// exception and an `else` of the rule's own chain.
    #[test]
    fn the_rule_snippet_lays_out_its_else_for_the_rules_chain() {
        let snippet = rule_snippet(12).insert_text.unwrap();
        let mut filled = String::new();
        let mut rest = snippet.as_str();
        while let Some(start) = rest.find("${") {
            filled.push_str(&rest[..start]);
            let end = start + rest[start..].find('}').unwrap();
            let inner = &rest[start + 2..end];
            filled.push_str(inner.split_once(':').map_or(inner, |(_, default)| default));
            rest = &rest[end + 1..];
        }
        filled.push_str(rest);
        let filled = filled.replace("conclusion", "a").replace("condition", "this s == a");
        let text =
            format!("x ako object with\n    s:\n        range [a, b]\n        if_needed\n            {filled}\n");
        let (program, diagnostics) = framescript::syntax::parse(&text);
        assert!(diagnostics.is_empty(), "{text}\n{diagnostics:?}");
        let Item::Frame(frame) = &program.items[0] else { panic!() };
        let FacetKind::IfNeeded(chain) = &frame.slots[0].facets[1].kind else { panic!() };
        assert_eq!(chain.rules.len(), 2, "the rule and its else:\n{text}");
        assert_eq!(chain.rules[0].except.as_ref().map(|e| e.rules.len()), Some(1));
    }
}
