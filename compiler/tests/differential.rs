//! The JIT gives exactly the interpreter's answers: random well-typed knowledge bases
//! (enumerated and numeric slots, missing values, except/else nested to depth 10, `and`/`or`/
//! `not`, a slot decided by rules feeding the decided slot) with random cases, in both native
//! forms. The normal suite checks over 100,000 (rule set, case) pairs; with
//! `FRAMESCRIPT_LONG=1` it checks 10^7.

use framescript::batch::{Plan, Row};
use framescript::check::check_source;
use framescript::interp::Interpreter;
use framescript::jit::{Form, Options, Tier};
use framescript::kb::{Instance, Value};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

const ENUMS: &[(&str, &[&str])] = &[("e0", &["a0", "a1", "a2"]), ("e1", &["a0", "a1", "a2"]), ("e2", &["b0", "b1"])];
const NUMBERS: &[&str] = &["n0", "n1"];
const DECIDED: (&str, &[&str]) = ("d0", &["x0", "x1", "x2"]);
const GOALS: &[&str] = &["g0", "g1", "g2", "g3"];

fn leaf(with_decided: bool) -> BoxedStrategy<String> {
    let enum_slot = if with_decided { 0..ENUMS.len() + 1 } else { 0..ENUMS.len() };
    let slot_values = move |i: usize| if i < ENUMS.len() { ENUMS[i] } else { DECIDED };
    prop_oneof![
        (enum_slot.clone(), 0..3usize, prop::bool::ANY).prop_map(move |(s, v, eq)| {
            let (name, values) = slot_values(s);
            format!("this {name} {} {}", if eq { "==" } else { "!=" }, values[v % values.len()])
        }),
        (enum_slot, prop::collection::vec(0..3usize, 1..3)).prop_map(move |(s, vs)| {
            let (name, values) = slot_values(s);
            let items: Vec<&str> = vs.iter().map(|v| values[v % values.len()]).collect();
            format!("this {name} in [{}]", items.join(", "))
        }),
        (0..NUMBERS.len(), 0..6usize, -3i32..4).prop_map(|(s, op, c)| {
            let op = ["==", "!=", "<", "<=", ">", ">="][op];
            format!("this {} {op} {}", NUMBERS[s], c as f64 / 2.0)
        }),
        (0..NUMBERS.len(), -2i32..2, 0i32..3).prop_map(|(s, lo, w)| format!(
            "this {} in {lo} .. {}",
            NUMBERS[s],
            lo + w
        )),
        (0..6usize).prop_map(|op| format!("this n0 {} this n1", ["==", "!=", "<", "<=", ">", ">="][op])),
        prop::bool::ANY.prop_map(|eq| format!("this e0 {} this e1", if eq { "==" } else { "!=" })),
        Just("true".to_string()),
        Just("false".to_string()),
    ]
    .boxed()
}

fn condition(with_decided: bool) -> BoxedStrategy<String> {
    leaf(with_decided)
        .prop_recursive(3, 12, 3, |inner| {
            prop_oneof![
                prop::collection::vec(inner.clone(), 2..4).prop_map(|cs| format!("({})", cs.join(" and "))),
                prop::collection::vec(inner.clone(), 2..4).prop_map(|cs| format!("({})", cs.join(" or "))),
                inner.prop_map(|c| format!("not ({c})")),
            ]
        })
        .boxed()
}

/// A chain as text at `indent`, with except chains up to `depth` deep.
fn chain(values: &'static [&'static str], with_decided: bool, depth: u32) -> BoxedStrategy<String> {
    let rule = (condition(with_decided), 0..values.len());
    let rules = prop::collection::vec((rule, prop::option::weighted(0.4, Just(()))), 1..4);
    rules
        .prop_flat_map(move |rules| {
            let excepts: Vec<BoxedStrategy<Option<String>>> = rules
                .iter()
                .map(|(_, e)| {
                    if e.is_some() && depth > 0 {
                        chain(values, with_decided, depth - 1).prop_map(Some).boxed()
                    } else {
                        Just(None).boxed()
                    }
                })
                .collect();
            (Just(rules), excepts).prop_map(move |(rules, excepts)| {
                let mut out = String::new();
                for (i, (((c, v), _), e)) in rules.into_iter().zip(excepts).enumerate() {
                    if i > 0 {
                        out.push_str("else\n");
                    }
                    out.push_str(&format!("if {c} then {} because k{i}\n", values[v]));
                    if let Some(e) = e {
                        out.push_str("    except\n");
                        for line in e.lines() {
                            out.push_str(&format!("    {line}\n"));
                        }
                    }
                }
                out
            })
        })
        .boxed()
}

fn indent(text: &str, by: usize) -> String {
    text.lines().map(|l| format!("{:by$}{l}\n", "")).collect()
}

fn knowledge_base() -> impl Strategy<Value = String> {
    (
        chain(DECIDED.1, false, 3),
        chain(GOALS, true, 10),
        prop::option::of(0..DECIDED.1.len()),
        prop::option::of(0..GOALS.len()),
        // Defaults of slots that no rules decide: a read gives them where nothing is stored.
        (prop::option::of(0..ENUMS[0].1.len()), prop::option::of(-2i32..3)),
    )
        .prop_map(|(d, g, d_default, g_default, (e_default, n_default))| {
            let mut s = String::from("thing ako object with\n");
            for (i, (name, values)) in ENUMS.iter().enumerate() {
                s.push_str(&format!("    {name}:\n        range [{}]\n", values.join(", ")));
                if let (0, Some(v)) = (i, e_default) {
                    s.push_str(&format!("        default {}\n", values[v]));
                }
            }
            for (i, name) in NUMBERS.iter().enumerate() {
                s.push_str(&format!("    {name}:\n        range number\n"));
                if let (0, Some(v)) = (i, n_default) {
                    s.push_str(&format!("        default {}\n", v as f64 / 2.0));
                }
            }
            s.push_str(&format!("    d0:\n        range [{}]\n", DECIDED.1.join(", ")));
            if let Some(v) = d_default {
                s.push_str(&format!("        default {}\n", DECIDED.1[v]));
            }
            s.push_str("        if_needed\n");
            s.push_str(&indent(&d, 12));
            s.push_str(&format!("    goal:\n        range [{}]\n", GOALS.join(", ")));
            if let Some(v) = g_default {
                s.push_str(&format!("        default {}\n", GOALS[v]));
            }
            s.push_str("        if_needed\n");
            s.push_str(&indent(&g, 12));
            s
        })
}

/// A random case: each slot stated or missing.
fn case(rng: &mut proptest::test_runner::TestRng) -> Row {
    let mut row = Vec::new();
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
    runner
        .run(&(knowledge_base(), any::<u64>()), |(text, seed)| {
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
            let rows: Vec<Row> = (0..cases_per_kb).map(|_| case(&mut rng)).collect();
            let interp = Interpreter::new(kb);
            let expected: Vec<Option<Value>> = rows
                .iter()
                .map(|row| {
                    let instance = Instance {
                        name: "case".into(),
                        frames: vec![frame],
                        values: row.values.clone(),
                        span: Default::default(),
                    };
                    interp.query(&instance, "goal", &[]).unwrap().value
                })
                .collect();
            // Both forms, and the quick tier on every other rule base (it shares the
            // translation; only the code generator's settings differ).
            let tier = if seed % 2 == 0 { Tier::Quick } else { Tier::Optimized };
            for form in [Form::Selecting, Form::Branching] {
                let plan = Plan::new(kb, frame, "goal", Options { form: Some(form), tier, batch_only: false }).unwrap();
                let got = plan.decide(kb, &rows).unwrap();
                for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
                    prop_assert_eq!(g, e, "{:?} form, {:?} tier, case {:?}\n{}", form, tier, rows[i], text);
                }
                // The per-instance entry point agrees with the batch.
                let single = plan.version().function("goal").unwrap();
                if single.decision.inputs.iter().all(|i| !i.decided) {
                    let columns = plan.columns_for(&single.decision, &rows);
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
}

#[test]
fn jit_agrees_with_the_interpreter() {
    if std::env::var_os("FRAMESCRIPT_LONG").is_some() {
        run(5_000, 2_000);
    } else {
        run(250, 400);
    }
}
