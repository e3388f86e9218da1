//! The JIT gives exactly the interpreter's answers: random well-typed knowledge bases
//! (enumerated and numeric slots, missing values, except/else nested to depth 10, `and`/`or`/
//! `not`, a slot decided by rules feeding the decided slot, slots of the other cases that a
//! case's `link` reaches) with random cases, in both native forms; the lowered rules walked
//! over the same columns agree with the compiled code. The normal suite checks over 100,000 (rule set, case) pairs; with
//! `FRAMESCRIPT_LONG=1` it checks 10^7.

use framescript::batch::{Plan, Row};
use framescript::check::check_source;
use framescript::interp::Interpreter;
use framescript::jit::{Form, Options, Tier};
use framescript::kb::{Instance, Value};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

#[path = "common/random_kb.rs"]
mod random_kb;

use random_kb::{linked_knowledge_base, DECIDED, ENUMS, NUMBERS};

/// A random case: each slot stated or missing, and most linked to one of the `cases` cases.
fn case(rng: &mut proptest::test_runner::TestRng, cases: usize) -> Row {
    let mut row = Vec::new();
    if rng.random_range(0..4) > 0 {
        row.push(("link".to_string(), Value::Ref(format!("case{}", rng.random_range(0..cases)))));
    }
    for (name, values) in ENUMS.iter().chain(std::iter::once(&DECIDED)) {
        let k = rng.random_range(0..values.len() + 1 + usize::from(*name == "d0") * 3);
        if k < values.len() {
            row.push((name.to_string(), Value::Atom(values[k].to_string())));
        }
    }
    for name in NUMBERS {
        if rng.random_range(0..5) > 0 {
            row.push((name.to_string(), Value::Number(rng.random_range(-4i32..5) as f64 / 2.0)));
        }
    }
    Row { values: row, args: Vec::new() }
}

fn run(kbs: u32, cases_per_kb: usize) {
    let mut runner = TestRunner::new(Config { cases: kbs, failure_persistence: None, ..Config::default() });
    let total = std::cell::Cell::new(0usize);
    // Rule bases whose decision reads a slot of another case, natively.
    let linked = std::cell::Cell::new(0u32);
    runner
        .run(&(linked_knowledge_base(), any::<u64>()), |(text, seed)| {
            let (_, checked) = check_source(&text);
            let errors: Vec<_> = checked.diagnostics.iter().filter(|d| d.is_error()).collect();
            prop_assert!(errors.is_empty(), "generated knowledge base has errors: {errors:?}\n{text}");
            let kb = &checked.kb;
            let frame = kb.frame("thing").unwrap();
            let mut rng = proptest::test_runner::TestRng::from_seed(proptest::test_runner::RngAlgorithm::ChaCha, &{
                let mut s = [0u8; 32];
                s[..8].copy_from_slice(&seed.to_le_bytes());
                s
            });
            let rows: Vec<Row> = (0..cases_per_kb).map(|_| case(&mut rng, cases_per_kb)).collect();
            // The cases are the world's instances, which `link` refers to.
            let mut world = checked.kb.clone();
            let instances: Vec<Instance> = rows
                .iter()
                .enumerate()
                .map(|(i, row)| Instance {
                    name: format!("case{i}"),
                    frames: vec![frame],
                    values: row.values.clone(),
                    span: Default::default(),
                })
                .collect();
            world.instance_ids =
                std::sync::Arc::new(instances.iter().enumerate().map(|(i, x)| (x.name.clone(), i)).collect());
            world.instances = std::sync::Arc::new(instances);
            let kb = &world;
            let interp = Interpreter::new(kb);
            let expected: Vec<Option<Value>> =
                kb.instances.iter().map(|instance| interp.query(instance, "goal", &[]).unwrap().value).collect();
            // Both forms, and the quick tier on every other rule base (it shares the
            // translation; only the code generator's settings differ).
            let tier = if seed % 2 == 0 { Tier::Quick } else { Tier::Optimized };
            for form in [Form::Selecting, Form::Branching] {
                let plan = Plan::new(kb, frame, "goal", Options { form: Some(form), tier, batch_only: false }).unwrap();
                if form == Form::Selecting {
                    let goal = &plan.version().function("goal").unwrap().decision;
                    let reads_links =
                        goal.inputs.iter().any(|i| matches!(i.source, framescript::ir::Source::Of { .. }));
                    linked.set(linked.get() + u32::from(reads_links));
                }
                let got = plan.decide(kb, &rows).unwrap();
                for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
                    prop_assert_eq!(g, e, "{:?} form, {:?} tier, case {:?}\n{}", form, tier, rows[i], text);
                }
                // The lowered rules walked over the columns (what serves a new rule while it is
                // compiled) decide every function's rows as its compiled code does.
                for f in plan.version().functions() {
                    let columns = plan.columns_for(kb, &f.decision, &rows);
                    let refs: Vec<&framescript::jit::Column> = columns.iter().collect();
                    let (mut compiled, mut walked) = (vec![0u8; rows.len()], vec![0u8; rows.len()]);
                    f.decide_batch(&refs, rows.len(), &mut compiled).unwrap();
                    framescript::ir::decide_rows(&f.decision, &refs, &mut walked).unwrap();
                    prop_assert_eq!(&walked, &compiled, "`{}` walked, {:?} form\n{}", f.decision.slot, form, text);
                }
                // The per-instance entry point agrees with the batch.
                let single = plan.version().function("goal").unwrap();
                if single.decision.inputs.iter().all(|i| !i.decided) {
                    let columns = plan.columns_for(kb, &single.decision, &rows);
                    let refs: Vec<&framescript::jit::Column> = columns.iter().collect();
                    for (i, e) in expected.iter().enumerate().take(50) {
                        if rows[i].values.iter().any(|(s, _)| s == "goal") {
                            continue;
                        }
                        let code = single.decide_one(&refs, i).unwrap();
                        prop_assert_eq!(single.value_of(code).map(|s| Value::Atom(s.to_string())), e.clone());
                    }
                }
            }
            total.set(total.get() + rows.len());
            Ok(())
        })
        .unwrap();
    assert!(total.get() >= kbs as usize * cases_per_kb);
    assert!(linked.get() >= kbs / 4, "{} of {kbs} rule bases read through `link`", linked.get());
}

#[test]
fn jit_agrees_with_the_interpreter() {
    if std::env::var_os("FRAMESCRIPT_LONG").is_some() {
        run(5_000, 2_000);
    } else {
        run(250, 400);
    }
}
