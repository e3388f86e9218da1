//! Generates the Rust back end's corpus: random knowledge bases from the JIT's differential
//! generator, each turned into Rust by `framescript::rust`, compiled into the tests of this
//! crate and checked there against the interpreter.

#[path = "../compiler/tests/common/random_kb.rs"]
mod random_kb;

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::fmt::Write;

const KNOWLEDGE_BASES: usize = 40;

/// Knowledge bases whose rules look through the world: `exists` over another frame, its slots
/// read with `c1(X)`, `o1 of X` and through references (`o1 of this friend`, `o0 of peer of X`),
/// the instance found compared with a reference (`X == this friend`), conclusions naming the
/// instance found (`g1(X)`), and a slot whose value is the instance found (`then X`).
fn exists_corpus(corpus: &mut String) {
    let mut rng = splitmix::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut next = move |n: u64| rng.below_by_modulo(n);
    let mut table = Vec::new();
    for i in 0..EXISTS_KNOWLEDGE_BASES {
        let found = |next: &mut dyn FnMut(u64) -> u64| {
            let mut parts = vec![format!("c{}(X)", next(3))];
            for _ in 0..next(3) {
                parts.push(match next(5) {
                    0 => format!("o1 of X {} {}", [">", "<=", "==", "!="][next(4) as usize], next(5)),
                    1 => format!("this e0 {} a{}", ["==", "!="][next(2) as usize], next(3)),
                    2 => format!("o0 of peer of X {} c{}", ["==", "!="][next(2) as usize], next(3)),
                    3 => format!("X {} this friend", ["==", "!="][next(2) as usize]),
                    _ => "peer of X == this friend".to_string(),
                });
            }
            format!("exists other(X) and {}", parts.join(" and "))
        };
        let mut goal = String::new();
        let mut terms = false;
        for r in 0..1 + next(3) {
            let cond = match next(5) {
                0 => format!("o1 of this friend {} {}", [">", "<="][next(2) as usize], next(5)),
                1 => format!("o1 of peer of this friend > {}", next(5)),
                // Sets: the multivalued `tags` and `marks`.
                2 => match next(4) {
                    0 => format!("this tags {} t{}", ["==", "!="][next(2) as usize], next(3)),
                    1 => format!("this tags in [t{}, t{}]", next(3), next(3)),
                    2 => format!("this marks {} {}", [">", "<=", "==", "!="][next(4) as usize], next(4)),
                    _ => format!("this marks in {} .. {}", next(2), 2 + next(2)),
                },
                _ => found(&mut next),
            };
            let term = cond.starts_with("exists") && next(2) == 0;
            terms |= term;
            let concl = if term { format!("g{}(X)", 1 + next(2)) } else { format!("g{}", next(3)) };
            if r > 0 {
                goal.push_str("                else\n");
            }
            let _ = writeln!(goal, "                if {cond} then {concl}");
            if next(3) == 0 {
                let _ = writeln!(
                    goal,
                    "                    except\n                    if this e0 == a{} then g0",
                    next(3)
                );
            }
        }
        let mut pick = String::new();
        for r in 0..1 + next(2) {
            if r > 0 {
                pick.push_str("            else\n");
            }
            let _ = writeln!(pick, "            if {} then X", found(&mut next));
        }
        let text = format!(
            "other ako object with\n    o0:\n        range [c0, c1, c2]\n    o1:\n        range number\n    peer:\n        range other\nthing ako object with\n    e0:\n        range [a0, a1, a2]\n    friend:\n        range other\n    tags:\n        range [t0, t1, t2]\n        multivalued true\n    marks:\n        range number\n        multivalued true\n    pick:\n        range other\n        if_needed\n{pick}    goal:\n        range [g0, g1, g2]\n        if_needed\n            if true then g0\n                except\n{goal}"
        );
        let (_, checked) = framescript::check::check_source(&text);
        assert!(!checked.has_errors(), "the exists generator made a knowledge base with errors:\n{text}");
        let code = framescript::rust::emit(&checked.kb).unwrap_or_else(|e| panic!("no Rust form: {e}\n{text}"));
        // A slot whose conclusions name instances answers with them.
        let answer = if terms {
            "t.goal(&world).map(|d| match d.args.iter().flatten().next() {\n            Some(found) => format!(\"{}({})\", d.value, found.name),\n            None => d.value.to_string(),\n        })"
        } else {
            "t.goal(&world).map(|g| g.to_string())"
        };
        let _ = write!(
            corpus,
            "#[allow(clippy::all, unused_parens, unreachable_code)]\npub mod exists{i} {{\n{code}\n    pub const TEXT: &str = {text:?};\n\n    /// The goal and the pick of a `thing` in a world of `other`s, `o_K` the K-th.\n    pub fn answer(e0: Option<&str>, friend: Option<&str>, tags: &[&str], marks: &[f64], others: &[super::Other]) -> (Option<String>, Option<String>) {{\n        let world: Vec<Named> = others\n            .iter()\n            .enumerate()\n            .map(|(k, (o0, o1, peer))| Named::new(format!(\"o_{{k}}\"), Other {{ o0: o0.map(|v| v.parse().unwrap()), o1: *o1, peer: peer.map(String::from) }}))\n            .collect();\n        let t = Thing {{ e0: e0.map(|v| v.parse().unwrap()), friend: friend.map(String::from), tags: tags.iter().map(|v| v.parse().unwrap()).collect(), marks: marks.to_vec(), ..Thing::default() }};\n        let goal = {answer};\n        (goal, t.pick(&world).map(String::from))\n    }}\n}}\n\n"
        );
        table.push(format!("(exists{i}::TEXT, exists{i}::answer)"));
    }
    let _ = writeln!(
        corpus,
        "/// An `other`: its `o0`, `o1` and `peer`.\npub type Other = (Option<&'static str>, Option<f64>, Option<&'static str>);\n\npub type Answer = fn(Option<&str>, Option<&str>, &[&str], &[f64], &[Other]) -> (Option<String>, Option<String>);\n\npub const EXISTS: &[(&str, Answer)] = &[{}];",
        table.join(", ")
    );
}

const EXISTS_KNOWLEDGE_BASES: usize = 20;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../compiler/tests/common/random_kb.rs");
    println!("cargo:rerun-if-changed=../compiler/src/rust.rs");
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let strategy = random_kb::knowledge_base();
    let mut corpus = String::from("// The Rust back end's corpus, generated by build.rs.\n\n");
    let mut table = Vec::new();
    for i in 0..KNOWLEDGE_BASES {
        let text = strategy.new_tree(&mut runner).expect("a knowledge base").current();
        let (_, checked) = framescript::check::check_source(&text);
        assert!(!checked.has_errors(), "the generator made a knowledge base with errors:\n{text}");
        let code = framescript::rust::emit(&checked.kb).unwrap_or_else(|e| panic!("no Rust form: {e}\n{text}"));
        let mut fields = String::new();
        for (slot, _) in random_kb::ENUMS.iter().chain(std::iter::once(&random_kb::DECIDED)) {
            let _ = writeln!(
                fields,
                "            {slot:?} => t.{slot} = Some(v.parse().expect(\"a value of the range\")),"
            );
        }
        for slot in random_kb::NUMBERS {
            let _ = writeln!(fields, "            {slot:?} => t.{slot} = Some(v.parse().expect(\"a number\")),");
        }
        let _ = write!(
            corpus,
            "#[allow(clippy::all, unused_parens, unreachable_code)]\npub mod kb{i} {{\n{code}\n    pub const TEXT: &str = {text:?};\n\n    /// The goal of a `thing` with these stated values.\n    pub fn goal(values: &[(&str, &str)]) -> Option<String> {{\n        let mut t = Thing::default();\n        for (k, v) in values {{\n            match *k {{\n{fields}            other => panic!(\"no slot {{other}}\"),\n            }}\n        }}\n        t.goal().map(|g| g.to_string())\n    }}\n}}\n\n"
        );
        table.push(format!("(kb{i}::TEXT, kb{i}::goal)"));
    }
    let _ = writeln!(
        corpus,
        "pub type Goal = fn(&[(&str, &str)]) -> Option<String>;\n\npub const ALL: &[(&str, Goal)] = &[{}];",
        table.join(", ")
    );
    exists_corpus(&mut corpus);
    let out = std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("corpus.rs");
    std::fs::write(out, corpus).expect("the corpus is written");
}
