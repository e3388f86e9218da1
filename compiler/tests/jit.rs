//! The JIT's choices on generated rule bases: the form the cost model picks, and which
//! per-instance entry points are leaves without a frame.

use framescript::check::check_source;
use framescript::ir::lower;
use framescript::jit::{Form, Options, RuleSetVersion};
use framescript_testkit::generated_rule_base;

fn forms(rules: usize) -> (Form, Form) {
    let (_, checked) = check_source(&generated_rule_base(rules, true, 5));
    let kb = &checked.kb;
    let d = lower(kb, kb.frame("thing").unwrap(), "goal").unwrap();
    (Form::choose(&d), Form::choose_single(&d))
}

/// The choices the benchmarks bear out: SIMD selection wins batches up to about a hundred
/// rules on random instances, branching wins beyond, and sooner for single instances.
#[test]
fn the_cost_model_follows_the_measurements() {
    assert_eq!(forms(10), (Form::Selecting, Form::Selecting));
    assert_eq!(forms(50), (Form::Selecting, Form::Branching));
    assert_eq!(forms(1000), (Form::Branching, Form::Branching));
}

/// Whether a rule set's per-instance entry point opens without a frame.
#[cfg(target_arch = "x86_64")]
fn leaf(text: &str, frame: &str, form: Form) -> Option<bool> {
    let (_, checked) = check_source(text);
    let kb = &checked.kb;
    let d = lower(kb, kb.frame(frame).unwrap(), "goal").unwrap();
    let version = RuleSetVersion::compile(vec![d], Options::form(form)).unwrap();
    version.function("goal").unwrap().single_entry_is_leaf()
}

/// Small per-instance entry points are leaves without a frame, with constants after the
/// code (the number) or without (the packed table), in either form; larger ones keep it.
#[cfg(target_arch = "x86_64")]
#[test]
fn small_per_instance_entry_points_have_no_frame() {
    let buildings = include_str!("../../tests/golden/buildings.fs");
    assert_eq!(leaf(buildings, "building", Form::Selecting), Some(true));
    let numbers = "thing ako object with\n    x:\n        range number\n    goal:\n        range [low, high]\n        \
                   if_needed\n            if this x > 2.5 then high because r1\n";
    assert_eq!(leaf(numbers, "thing", Form::Selecting), Some(true));
    assert_eq!(leaf(numbers, "thing", Form::Branching), Some(true));
    // Fifty rules keep values in callee-saved registers: the frame stays.
    let fifty = generated_rule_base(50, true, 5);
    assert_eq!(leaf(&fifty, "thing", Form::Branching), Some(false));
}
