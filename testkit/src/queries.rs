//! Every question a knowledge base can be asked of its own instances and cases: each slot
//! they see, a relation slot with every combination of frames its parameters admit. For
//! tests that check that two ways of deciding agree everywhere, on the golden knowledge bases.

use framescript::check::check_source;
use framescript::kb::{Instance, KnowledgeBase, Value};
use std::path::PathBuf;

/// A slot of an instance or case, with its arguments.
pub struct Query<'kb> {
    pub this: &'kb Instance,
    pub slot: &'kb str,
    pub args: Vec<Value>,
}

/// Every slot of every instance and case, with every argument combination for relations.
pub fn every_query(kb: &KnowledgeBase) -> Vec<Query<'_>> {
    let mut out = Vec::new();
    for this in kb.instances.iter().chain(kb.cases.iter()) {
        let mut seen: Vec<&str> = Vec::new();
        for (_, slot) in this.frames.iter().flat_map(|&f| kb.visible_slots(f)) {
            if seen.contains(&slot.name.as_str()) {
                continue;
            }
            seen.push(&slot.name);
            let mut combinations: Vec<Vec<Value>> = vec![Vec::new()];
            for (_, param) in &slot.params {
                let admitted: Vec<Value> = (0..kb.frames.len())
                    .filter(|&f| kb.is_a(f, *param))
                    .map(|f| Value::Frame(kb.frames[f].name.clone()))
                    .collect();
                combinations = combinations
                    .into_iter()
                    .flat_map(|args| {
                        admitted.iter().map(move |a| args.iter().cloned().chain([a.clone()]).collect::<Vec<_>>())
                    })
                    .collect();
            }
            out.extend(combinations.into_iter().map(|args| Query { this, slot: &slot.name, args }));
        }
    }
    out
}

/// The golden knowledge bases (`tests/golden/*.fs`, the language reference's examples), each
/// with its file, checked.
pub fn golden_knowledge_bases() -> Vec<(PathBuf, KnowledgeBase)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).expect("the golden files") {
        let path = entry.expect("a golden file").path();
        if path.extension().is_none_or(|e| e != "fs") {
            continue;
        }
        let (_, checked) = check_source(&std::fs::read_to_string(&path).expect("a golden file reads"));
        assert!(!checked.has_errors(), "{} has errors", path.display());
        out.push((path, checked.kb));
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}
