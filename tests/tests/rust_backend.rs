//! The Rust back end gives exactly the interpreter's answers, on the random knowledge bases of
//! the JIT's differential generator (compiled into this test by build.rs) with random cases.

// The generated code is a library; this test uses only part of it.
#[allow(dead_code)]
mod corpus {
    include!(concat!(env!("OUT_DIR"), "/corpus.rs"));
}

use framescript::interp::Interpreter;
use framescript::kb::{Instance, Value};

const ENUMS: &[(&str, &[&str])] =
    &[("e0", &["a0", "a1", "a2"]), ("e1", &["a0", "a1", "a2"]), ("e2", &["b0", "b1"]), ("d0", &["x0", "x1", "x2"])];

#[test]
fn generated_rust_agrees_with_the_interpreter() {
    let mut rng = splitmix::SplitMix64::new(0x2545_f491_4f6c_dd1d);
    let mut next = move |n: u64| rng.below_by_modulo(n);
    let mut pairs = 0;
    for (text, goal) in corpus::ALL {
        let (_, checked) = framescript::check::check_source(text);
        let kb = &checked.kb;
        let interp = Interpreter::new(kb);
        for _ in 0..500 {
            let mut values: Vec<(String, String)> = Vec::new();
            for (slot, range) in ENUMS {
                let k = next(range.len() as u64 + 1) as usize;
                if k < range.len() {
                    values.push((slot.to_string(), range[k].to_string()));
                }
            }
            for slot in ["n0", "n1"] {
                if next(5) > 0 {
                    values.push((slot.to_string(), format!("{}", (next(9) as f64 - 4.0) / 2.0)));
                }
            }
            let instance = Instance {
                name: "case".into(),
                frames: vec![kb.frame("thing").unwrap()],
                values: values
                    .iter()
                    .map(|(s, v)| {
                        let value = v.parse::<f64>().map_or_else(|_| Value::Atom(v.clone()), Value::Number);
                        (s.clone(), value)
                    })
                    .collect(),
                span: Default::default(),
            };
            let expected = interp.query(&instance, "goal", &[]).unwrap().value.map(|v| v.to_string());
            let stated: Vec<(&str, &str)> = values.iter().map(|(s, v)| (s.as_str(), v.as_str())).collect();
            assert_eq!(goal(&stated), expected, "case {values:?}\n{text}");
            pairs += 1;
        }
    }
    assert_eq!(pairs, corpus::ALL.len() * 500);
}

#[test]
fn generated_rust_looks_through_the_world_as_the_interpreter_does() {
    let mut rng = splitmix::SplitMix64::new(0x1234_5678_9abc_def1);
    let mut next = move |n: u64| rng.below_by_modulo(n);
    let mut pairs = 0;
    let (mut picked, mut named) = (0, 0);
    const NAMES: [&str; 6] = ["o_0", "o_1", "o_2", "o_3", "o_4", "o_5"];
    for (text, answer) in corpus::EXISTS {
        for _ in 0..40 {
            let e0 = (next(4) < 3).then(|| ["a0", "a1", "a2"][next(3) as usize]);
            let n = next(5) as usize;
            // A reference names an instance of the world (the checker wants it declared), or
            // none; `friend` may name one that is not in the world at all.
            let others: Vec<corpus::Other> = (0..n)
                .map(|_| {
                    let o0 = (next(4) < 3).then(|| ["c0", "c1", "c2"][next(3) as usize]);
                    let o1 = (next(4) < 3).then(|| next(6) as f64);
                    let peer = (next(3) > 0).then(|| NAMES[next(n as u64) as usize]);
                    (o0, o1, peer)
                })
                .collect();
            let friend = (next(4) > 0).then(|| NAMES[next(6) as usize]);
            // Sets of zero to two values, repeats allowed.
            let tags: Vec<&str> = (0..next(3)).map(|_| ["t0", "t1", "t2"][next(3) as usize]).collect();
            let marks: Vec<f64> = (0..next(3)).map(|_| next(5) as f64).collect();
            // The same world as instance frames for the interpreter.
            let mut program = text.to_string();
            for (k, (o0, o1, peer)) in others.iter().enumerate() {
                let mut values = Vec::new();
                if let Some(v) = o0 {
                    values.push(format!("o0: {v}"));
                }
                if let Some(v) = o1 {
                    values.push(format!("o1: {v}"));
                }
                if let Some(v) = peer {
                    values.push(format!("peer: {v}"));
                }
                program.push_str(&format!("frame({}, [other], [{}]);\n", NAMES[k], values.join(", ")));
            }
            let (_, checked) = framescript::check::check_source(&program);
            assert!(!checked.has_errors(), "{program}");
            let kb = &checked.kb;
            let mut values = Vec::new();
            if let Some(v) = e0 {
                values.push(("e0".to_string(), Value::Atom(v.to_string())));
            }
            if let Some(v) = friend {
                values.push(("friend".to_string(), Value::Ref(v.to_string())));
            }
            if !tags.is_empty() {
                let atoms = tags.iter().map(|t| Value::Atom(t.to_string())).collect();
                values.push(("tags".to_string(), Value::List(atoms)));
            }
            if !marks.is_empty() {
                values.push(("marks".to_string(), Value::List(marks.iter().map(|&m| Value::Number(m)).collect())));
            }
            let this = Instance {
                name: "t".into(),
                frames: vec![kb.frame("thing").unwrap()],
                values,
                span: Default::default(),
            };
            let interp = Interpreter::new(kb);
            let ask = |slot| interp.query(&this, slot, &[]).unwrap().value.map(|v| v.to_string());
            let expected = (ask("goal"), ask("pick"));
            picked += usize::from(expected.1.is_some());
            named += usize::from(expected.0.as_deref().is_some_and(|g| g.contains('(')));
            assert_eq!(
                answer(e0, friend, &tags, &marks, &others),
                expected,
                "e0 {e0:?}, friend {friend:?}, tags {tags:?}, marks {marks:?}, world {others:?}\n{program}"
            );
            pairs += 1;
        }
    }
    assert_eq!(pairs, corpus::EXISTS.len() * 40);
    // Not a vacuous agreement: instances are found, named and given as values.
    assert!(picked > pairs / 10 && named > pairs / 60, "picked {picked}, named {named} of {pairs}");
}
