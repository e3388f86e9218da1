//! Go to definition, find references, rename, and the symbols of a file and of every open
//! file, all read off the [`Index`](crate::index::Index).

use crate::document::Document;
use crate::index::Symbol;
use crate::position::Encoding;
use framescript::syntax::ast::{Chain, FacetKind, InstanceKind, Item};
use lsp_types::{DocumentSymbol, Location, Range, SymbolKind, TextEdit, Uri, WorkspaceSymbol};
use std::collections::HashMap;

pub fn definition(uri: &Uri, doc: &Document, offset: usize, encoding: Encoding) -> Vec<Location> {
    let Some(at) = doc.index.at(offset) else { return Vec::new() };
    doc.index
        .of(&at.symbol)
        .filter(|o| o.declares)
        .map(|o| Location::new(uri.clone(), doc.range(o.span, encoding)))
        .collect()
}

pub fn references(
    uri: &Uri,
    doc: &Document,
    offset: usize,
    with_declaration: bool,
    encoding: Encoding,
) -> Vec<Location> {
    let Some(at) = doc.index.at(offset) else { return Vec::new() };
    doc.index
        .of(&at.symbol)
        .filter(|o| with_declaration || !o.declares)
        .map(|o| Location::new(uri.clone(), doc.range(o.span, encoding)))
        .collect()
}

/// The range a rename would replace, if the cursor is on a name that can be renamed.
pub fn prepare_rename(doc: &Document, offset: usize, encoding: Encoding) -> Option<Range> {
    doc.index.at(offset).map(|o| doc.range(o.span, encoding))
}

/// Why a new name is refused.
pub fn rename(doc: &Document, offset: usize, new_name: &str, encoding: Encoding) -> Result<Vec<TextEdit>, String> {
    let at = doc.index.at(offset).ok_or("no frame, slot, value, instance or case here to rename")?;
    if !is_atom(new_name) {
        return Err(format!(
            "`{new_name}` is not a name: names start with a lower-case letter, then letters, digits and `_`"
        ));
    }
    let clash = match &at.symbol {
        Symbol::Frame(_) => doc.checked.kb.frame(new_name).is_some(),
        Symbol::Instance(_) | Symbol::Case(_) => {
            doc.checked.kb.instance(new_name).is_some() || doc.checked.kb.case(new_name).is_some()
        }
        Symbol::Slot { frame, .. } => doc
            .checked
            .kb
            .frame(frame)
            .is_some_and(|f| doc.checked.kb.frames[f].slots.iter().any(|s| s.name == new_name)),
        Symbol::Value(_) => false,
    };
    if clash && new_name != at.symbol.name() {
        return Err(format!("`{new_name}` is taken already"));
    }
    Ok(doc.index.of(&at.symbol).map(|o| TextEdit::new(doc.range(o.span, encoding), new_name.to_string())).collect())
}

fn is_atom(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Frames with their slots and each slot's rules, then instances and cases.
#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written out; `tags` replaces it.
pub fn document_symbols(doc: &Document, encoding: Encoding) -> Vec<DocumentSymbol> {
    let symbol = |name: String, detail: Option<String>, kind, range: Range, selection: Range, children| {
        DocumentSymbol { name, detail, kind, tags: None, deprecated: None, range, selection_range: selection, children }
    };
    let texts = rule_texts(doc);
    let mut out = Vec::new();
    for item in &doc.program.items {
        match item {
            Item::Frame(f) => {
                let slots = f
                    .slots
                    .iter()
                    .map(|s| {
                        let mut rules = Vec::new();
                        for facet in &s.facets {
                            if let FacetKind::IfNeeded(chain) = &facet.kind {
                                let mut number = 0;
                                collect_rules(chain, &mut |rule| {
                                    number += 1;
                                    let detail =
                                        texts.get(&(f.name.text.clone(), s.name.text.clone(), number)).cloned();
                                    let range = doc.range(rule.span, encoding);
                                    rules.push(symbol(
                                        format!("rule {number}"),
                                        detail,
                                        SymbolKind::EVENT,
                                        range,
                                        range,
                                        None,
                                    ));
                                });
                            }
                        }
                        symbol(
                            s.name.text.clone(),
                            None,
                            SymbolKind::FIELD,
                            doc.range(s.span, encoding),
                            doc.range(s.name.span, encoding),
                            Some(rules),
                        )
                    })
                    .collect();
                let parents = f.parents.iter().map(|p| p.text.as_str()).collect::<Vec<_>>().join(", ");
                out.push(symbol(
                    f.name.text.clone(),
                    (!parents.is_empty()).then(|| format!("ako {parents}")),
                    SymbolKind::CLASS,
                    doc.range(f.span, encoding),
                    doc.range(f.name.span, encoding),
                    Some(slots),
                ));
            }
            Item::Instance(i) => {
                let kind = match i.kind {
                    InstanceKind::Frame => SymbolKind::OBJECT,
                    InstanceKind::Case => SymbolKind::CONSTANT,
                };
                let parents = i.parents.iter().map(|p| p.text.as_str()).collect::<Vec<_>>().join(", ");
                out.push(symbol(
                    i.id.text.clone(),
                    Some(format!("[{parents}]")),
                    kind,
                    doc.range(i.span, encoding),
                    doc.range(i.id.span, encoding),
                    None,
                ));
            }
        }
    }
    out
}

/// Every rule of a chain in source order, excepts before the rules after them, as the
/// checker numbers them.
pub fn collect_rules<'a>(chain: &'a Chain, f: &mut impl FnMut(&'a framescript::syntax::ast::Rule)) {
    for rule in &chain.rules {
        f(rule);
        if let Some(except) = &rule.except {
            collect_rules(except, f);
        }
    }
}

/// The checker's text of each rule, by frame, slot and number.
fn rule_texts(doc: &Document) -> HashMap<(String, String, usize), String> {
    let kb = &doc.checked.kb;
    let mut out = HashMap::new();
    for frame in kb.frames.iter() {
        for slot in &frame.slots {
            for rule in slot.rule.iter().flat_map(|r| &r.rules) {
                out.insert((frame.name.clone(), slot.name.clone(), rule.number), rule.text.clone());
            }
        }
    }
    out
}

/// The frames, slots, instances and cases of the open files whose names hold the query.
pub fn workspace_symbols<'a>(
    docs: impl Iterator<Item = (&'a Uri, &'a Document)>,
    query: &str,
    encoding: Encoding,
) -> Vec<WorkspaceSymbol> {
    let query = query.to_lowercase();
    let mut out = Vec::new();
    for (uri, doc) in docs {
        for o in doc.index.occurrences.iter().filter(|o| o.declares) {
            let (kind, container) = match &o.symbol {
                Symbol::Frame(_) => (SymbolKind::CLASS, None),
                Symbol::Slot { frame, .. } => (SymbolKind::FIELD, Some(frame.clone())),
                Symbol::Instance(_) => (SymbolKind::OBJECT, None),
                Symbol::Case(_) => (SymbolKind::CONSTANT, None),
                Symbol::Value(_) => continue,
            };
            if !o.symbol.name().to_lowercase().contains(&query) {
                continue;
            }
            out.push(WorkspaceSymbol {
                name: o.symbol.name().to_string(),
                kind,
                tags: None,
                container_name: container,
                location: lsp_types::OneOf::Left(Location::new(uri.clone(), doc.range(o.span, encoding))),
                data: None,
            });
        }
    }
    out
}
