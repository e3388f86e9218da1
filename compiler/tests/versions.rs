//! Compiled rule sets are versioned: building a new version leaves callers of the old one
//! undisturbed, versions can be used from other threads, and dropping one frees only it.

use framescript::batch::{Plan, Row};
use framescript::check::check_source;
use framescript::jit::Options;
use framescript::kb::KnowledgeBase;
use framescript::kb::Value;
use std::sync::Arc;

fn plan(text: &str) -> (KnowledgeBase, Plan) {
    let (_, checked) = check_source(text);
    assert!(!checked.has_errors());
    let kb = checked.kb;
    let plan = Plan::new(&kb, kb.frame("building").unwrap(), "goal", Options::default()).unwrap();
    (kb, plan)
}

fn rows() -> Vec<Row> {
    ["unburnt", "heating", "burning", "inferno", "extinguished"]
        .iter()
        .map(|f| Row {
            values: vec![
                ("scouted".to_string(), Value::Atom("yes".into())),
                ("fieryness".to_string(), Value::Atom(f.to_string())),
            ],
            args: Vec::new(),
        })
        .collect()
}

fn answers((kb, p): &(KnowledgeBase, Plan)) -> Vec<String> {
    p.decide(kb, &rows()).unwrap().into_iter().map(|v| v.map_or("-".into(), |v| v.to_string())).collect()
}

#[test]
fn a_new_version_leaves_the_old_one_alone() {
    let v1_text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/buildings.fs")).unwrap();
    // The trainer adds a rule: extinguished buildings are scouted again.
    let v2_text = v1_text.replace(
        "                then douse because case_building_3\n",
        "                then douse because case_building_3\n                else\n                if this fieryness == extinguished then scout because case_building_4\n",
    );
    assert_ne!(v1_text, v2_text);
    let v1 = Arc::new(plan(&v1_text));
    let before = answers(&v1);
    assert_eq!(before, ["none", "douse", "douse", "douse", "none"]);

    let reader = {
        let v1 = Arc::clone(&v1);
        std::thread::spawn(move || (0..200).all(|_| answers(&v1) == ["none", "douse", "douse", "douse", "none"]))
    };
    let v2 = plan(&v2_text);
    assert_eq!(answers(&v2), ["none", "douse", "douse", "douse", "scout"]);
    assert_eq!(answers(&v1), before, "the old version is undisturbed");
    assert!(reader.join().unwrap(), "a reader of the old version saw only its answers");

    drop(v2);
    assert_eq!(answers(&v1), before, "dropping the new version frees only it");
    drop(v1);
    // Many versions made and dropped in turn: memory goes with each one.
    for _ in 0..200 {
        let v = plan(&v2_text);
        assert_eq!(answers(&v)[4], "scout");
    }
}
