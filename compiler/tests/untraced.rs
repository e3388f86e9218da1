//! The interpreter's value-only path (`query_value`, `value`) gives exactly the answers of its
//! explained path (`query`): on every question of the golden knowledge bases (relations,
//! `exists`, `of`, defaults, `cache true`), and on random knowledge bases with random cases.

use framescript::check::check_source;
use framescript::interp::Interpreter;
use framescript::kb::{Instance, KnowledgeBase, Value};
use framescript_testkit::{every_query, golden_knowledge_bases};
use proptest::prelude::*;

#[path = "common/random_kb.rs"]
mod random_kb;

use random_kb::{knowledge_base, DECIDED, ENUMS, NUMBERS};

/// The explained answer and the value-only answers, each from an interpreter of its own so
/// that no `cache true` value passes from one to the other.
fn answers(kb: &KnowledgeBase, this: &Instance, slot: &str, args: &[Value]) -> [Option<Value>; 3] {
    let explained = Interpreter::new(kb).query(this, slot, args).expect("a slot it has").value;
    let interp = Interpreter::new(kb);
    let value_only = interp.query_value(this, slot, args).expect("a slot it has").map(|v| v.into_owned());
    let read = if args.is_empty() { Interpreter::new(kb).value(this, slot) } else { value_only.clone() };
    [explained, value_only, read]
}

#[test]
fn golden_knowledge_bases_answer_the_same_without_traces() {
    let mut asked = 0;
    for (path, kb) in golden_knowledge_bases() {
        let kb = &kb;
        for q in every_query(kb) {
            let [explained, value_only, read] = answers(kb, q.this, q.slot, &q.args);
            let at = format!("{} {}.{}{:?}", path.display(), q.this.name, q.slot, q.args);
            assert_eq!(value_only, explained, "{at}");
            assert_eq!(read, explained, "{at}");
            asked += 1;
        }
    }
    assert!(asked > 50, "the golden files ask {asked} questions");
}

/// A random case: each slot stated or missing (`d0`, decided by rules, mostly missing).
fn case() -> impl Strategy<Value = Vec<(String, Value)>> {
    let enums = ENUMS.iter().chain(std::iter::once(&DECIDED)).map(|&(name, values)| {
        let missing = if name == DECIDED.0 { 4 } else { 1 };
        (0..values.len() + missing)
            .prop_map(move |k| values.get(k).map(|v| (name.to_string(), Value::Atom(v.to_string()))))
    });
    let numbers = NUMBERS.iter().map(|&name| {
        prop::option::weighted(0.8, -4i32..5)
            .prop_map(move |n| n.map(|n| (name.to_string(), Value::Number(n as f64 / 2.0))))
    });
    (enums.collect::<Vec<_>>(), numbers.collect::<Vec<_>>())
        .prop_map(|(a, b)| a.into_iter().chain(b).flatten().collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_knowledge_bases_answer_the_same_without_traces(
        text in knowledge_base(),
        cases in prop::collection::vec(case(), 1..40),
    ) {
        let (_, checked) = check_source(&text);
        prop_assert!(!checked.has_errors(), "{}", text);
        let kb = &checked.kb;
        let frame = kb.frame("thing").unwrap();
        for values in cases {
            let this = Instance { name: "case".into(), frames: vec![frame], values, span: Default::default() };
            for slot in ["goal", DECIDED.0] {
                let [explained, value_only, read] = answers(kb, &this, slot, &[]);
                prop_assert_eq!(&value_only, &explained, "{} of {:?}\n{}", slot, this.values, text);
                prop_assert_eq!(&read, &explained, "{} of {:?}\n{}", slot, this.values, text);
            }
        }
    }
}
