//! The plain tree-walker that the `decisions` benchmark measures against answers as the
//! reference interpreter does: on every question of the golden knowledge bases, and on
//! generated rule bases of many sizes with random instances.

use framescript::check::check_source;
use framescript::interp::Interpreter;
use framescript::ir::lower_with_dependencies;
use framescript::kb::KnowledgeBase;
use framescript_benches::tree_walk;
use framescript_testkit::{
    every_query, generated_rule_base, golden_knowledge_bases, instances, random_columns, SplitMix64,
};

fn checked(text: &str, at: &str) -> KnowledgeBase {
    let (_, checked) = check_source(text);
    assert!(!checked.has_errors(), "{at} has errors");
    checked.kb
}

#[test]
fn the_tree_walker_answers_every_golden_question_as_the_interpreter() {
    let mut asked = 0;
    for (path, kb) in golden_knowledge_bases() {
        for q in every_query(&kb) {
            let expected = Interpreter::new(&kb).query(q.this, q.slot, &q.args).unwrap().value;
            let got = tree_walk::value(&kb, q.this, q.slot, &q.args).map(|v| v.into_owned());
            assert_eq!(got, expected, "{} {}.{}{:?}", path.display(), q.this.name, q.slot, q.args);
            asked += 1;
        }
    }
    assert!(asked > 50, "the golden files ask {asked} questions");
}

#[test]
fn the_tree_walker_answers_generated_rule_bases_as_the_interpreter() {
    for seed in 0..40u64 {
        let rules = [2, 10, 50, 200][seed as usize % 4];
        let text = generated_rule_base(rules, seed % 3 != 0, seed);
        let kb = checked(&text, &format!("seed {seed}"));
        let frame = kb.frame("thing").unwrap();
        let target = lower_with_dependencies(&kb, frame, "goal").unwrap().pop().unwrap();
        let columns = random_columns(&target, 500, &mut SplitMix64::new(seed));
        let interp = Interpreter::new(&kb);
        for row in instances(&target, &columns, frame, 0..500) {
            let expected = interp.query(&row, "goal", &[]).unwrap().value;
            let got = tree_walk::value(&kb, &row, "goal", &[]).map(|v| v.into_owned());
            assert_eq!(got, expected, "seed {seed}, {:?}", row.values);
        }
    }
}
