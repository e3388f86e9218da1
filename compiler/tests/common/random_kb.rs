//! Random well-typed knowledge bases for differential tests: a frame `thing` with enumerated
//! slots `e0`, `e1`, `e2`, numeric slots `n0`, `n1` (some with defaults), a slot `d0` decided by
//! rules, and `goal` decided by rules that read all of them, with except/else chains nested up
//! to 10 deep and `and`, `or`, `not`; with links, also a slot `link` referring to another
//! `thing`, a number `score` decided by rules, and `goal`'s rules read `score` and slots of
//! the things `link` reaches (`e0 of this link`, `e2 of link of this link`, the decided `d0 of
//! this link`). Shared by the JIT's differential test
//! and the build script of the Rust back end's corpus (which has no links: its `goal` takes
//! no world).

use proptest::prelude::*;

pub const ENUMS: &[(&str, &[&str])] =
    &[("e0", &["a0", "a1", "a2"]), ("e1", &["a0", "a1", "a2"]), ("e2", &["b0", "b1"])];
pub const NUMBERS: &[&str] = &["n0", "n1"];
pub const DECIDED: (&str, &[&str]) = ("d0", &["x0", "x1", "x2"]);
pub const GOALS: &[&str] = &["g0", "g1", "g2", "g3"];

/// A slot read through `link`, in the way a leaf names it.
/// The numbers `score`'s rules conclude.
pub const SCORES: &[&str] = &["0", "1.5", "-2", "3"];

const LINKED: &[&str] = &["e0 of this link", "d0 of this link", "e2 of link of this link", "e1 of this link"];

fn linked_leaf() -> BoxedStrategy<String> {
    prop_oneof![
        (0..LINKED.len(), 0..3usize, prop::bool::ANY).prop_map(|(s, v, eq)| {
            let values = [ENUMS[0].1, DECIDED.1, ENUMS[2].1, ENUMS[1].1][s];
            format!("{} {} {}", LINKED[s], if eq { "==" } else { "!=" }, values[v % values.len()])
        }),
        (0..2usize, 0..6usize, -3i32..4).prop_map(|(s, op, c)| {
            let op = ["==", "!=", "<", "<=", ">", ">="][op];
            format!("{} of this link {op} {}", NUMBERS[s], c as f64 / 2.0)
        }),
        (-2i32..2).prop_map(|lo| format!("n0 of link of this link in {lo} .. {}", lo + 1)),
        prop::bool::ANY.prop_map(|eq| format!("this e0 {} e1 of this link", if eq { "==" } else { "!=" })),
        (0..6usize).prop_map(|op| format!("this n1 {} n0 of this link", ["==", "!=", "<", "<=", ">", ">="][op])),
        (0..6usize, -2i32..3).prop_map(|(op, c)| format!("this score {} {c}", ["==", "!=", "<", "<=", ">", ">="][op])),
        (0..6usize).prop_map(|op| format!("this score {} this n0", ["==", "!=", "<", "<=", ">", ">="][op])),
    ]
    .boxed()
}

fn leaf(with_decided: bool, links: bool) -> BoxedStrategy<String> {
    let plain = plain_leaf(with_decided);
    if links && with_decided {
        prop_oneof![3 => plain, 1 => linked_leaf()].boxed()
    } else {
        plain
    }
}

fn plain_leaf(with_decided: bool) -> BoxedStrategy<String> {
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

fn condition(with_decided: bool, links: bool) -> BoxedStrategy<String> {
    leaf(with_decided, links)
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
fn chain(values: &'static [&'static str], with_decided: bool, links: bool, depth: u32) -> BoxedStrategy<String> {
    let rule = (condition(with_decided, links), 0..values.len());
    let rules = prop::collection::vec((rule, prop::option::weighted(0.4, Just(()))), 1..4);
    rules
        .prop_flat_map(move |rules| {
            let excepts: Vec<BoxedStrategy<Option<String>>> = rules
                .iter()
                .map(|(_, e)| {
                    if e.is_some() && depth > 0 {
                        chain(values, with_decided, links, depth - 1).prop_map(Some).boxed()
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

/// A knowledge base without links.
#[allow(dead_code)]
pub fn knowledge_base() -> impl Strategy<Value = String> {
    knowledge_base_with(false)
}

/// A knowledge base whose `goal` also reads slots of the things `link` reaches.
#[allow(dead_code)]
pub fn linked_knowledge_base() -> impl Strategy<Value = String> {
    knowledge_base_with(true)
}

fn knowledge_base_with(links: bool) -> impl Strategy<Value = String> {
    (
        (chain(DECIDED.1, false, false, 3), chain(SCORES, false, false, 2)),
        chain(GOALS, true, links, 10),
        prop::option::of(0..DECIDED.1.len()),
        prop::option::of(0..GOALS.len()),
        // Defaults of slots that no rules decide: a read gives them where nothing is stored.
        (prop::option::of(0..ENUMS[0].1.len()), prop::option::of(-2i32..3)),
    )
        .prop_map(move |((d, score), g, d_default, g_default, (e_default, n_default))| {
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
            if links {
                s.push_str("    link:\n        range thing\n");
                s.push_str("    score:\n        range number\n        if_needed\n");
                s.push_str(&indent(&score, 12));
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
