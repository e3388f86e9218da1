//! Rule evaluation per entity, compile times and scaling; figures are medians of repeated runs.
//! The interpreters are timed on the same rows: the plain tree-walker (the yardstick), the
//! reference interpreter's value-only path, and its explained path.

use framescript::check::check_source;
use framescript::ir::lower;
use framescript::jit::{Options, RuleSetVersion};
use framescript_benches::tree_walk;
use framescript_testkit::{generated_rule_base, interpreter_ns, interpreter_rows, long_chain, measure, scaling, time};

fn load(path: &str) -> framescript::kb::KnowledgeBase {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (_, checked) = check_source(&text);
    assert!(!checked.has_errors(), "{path} has errors");
    checked.kb
}

fn report(label: &str, kb: &framescript::kb::KnowledgeBase, frame: &str, slot: &str, entities: usize) {
    let f = kb.frame(frame).expect("frame");
    let r = measure(kb, f, slot, entities, 1).expect("measures");
    // The plain tree-walker, on the rows the interpreter was measured on.
    let rows = interpreter_rows(kb, f, slot, entities, 1).expect("measures");
    let walk_ns = interpreter_ns(&rows, |row| {
        std::hint::black_box(tree_walk::value(kb, row, slot, &[]));
    });
    println!(
        "{label:<28} {:>5} rules {:>9.3} ms compile {:>8.2} ns tree-walk {:>8.2} ns interp ({:.2}x tree-walk) {:>8.2} ns explained {:>7.3} ns jit batch ({:?}) {:>7.3} ns other form {:>7.3} ns per instance  jit/interp {:>6.0}x",
        r.rules, r.compile.as_secs_f64() * 1e3, walk_ns, r.interp_ns, r.interp_ns / walk_ns, r.interp_explained_ns, r.batch_ns, r.form, r.other_form_batch_ns, r.each_ns, r.interp_ns / r.batch_ns
    );
}

fn compile_time(label: &str, text: &str, frame: &str) {
    let (_, checked) = check_source(text);
    assert!(!checked.has_errors());
    let kb = &checked.kb;
    let d = lower(kb, kb.frame(frame).unwrap(), "goal").expect("lowers");
    let runs = if d.rules.len() > 10_000 { 3 } else { 15 };
    let t = |options: Options| {
        time(runs, || {
            RuleSetVersion::compile(vec![d.clone()], options).expect("compiles");
        })
        .as_secs_f64()
            * 1e3
    };
    let (optimized, quick) = (t(Options::default()), t(Options::quick()));
    println!("compile {label:<24} {:>7} rules {optimized:>10.3} ms optimised {quick:>10.3} ms quick", d.rules.len());
}

fn main() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden");
    let buildings = load(&format!("{root}/buildings.fs"));
    let roads = load(&format!("{root}/roads.fs"));
    report("9.3 buildings, 10^6", &buildings, "building", "goal", 1_000_000);
    report("9.4 roads, 10^6", &roads, "road", "goal", 1_000_000);
    let (_, generated) = check_source(&generated_rule_base(1000, true, 3));
    assert!(!generated.has_errors());
    report("generated 1000 rules, 10^5", &generated.kb, "thing", "goal", 100_000);
    let (_, fifty) = check_source(&generated_rule_base(50, true, 5));
    report("generated 50 rules, 10^6", &fifty.kb, "thing", "goal", 1_000_000);

    compile_time("9.3 buildings", &std::fs::read_to_string(format!("{root}/buildings.fs")).unwrap(), "building");
    compile_time("10 rules, names", &generated_rule_base(10, false, 5), "thing");
    compile_time("10 rules, names+numbers", &generated_rule_base(10, true, 5), "thing");
    compile_time("50 rules, names+numbers", &generated_rule_base(50, true, 5), "thing");
    compile_time("generated 1000 rules", &generated_rule_base(1000, true, 3), "thing");
    compile_time("chain of 100000 rules", &long_chain(100_000), "x");

    println!("scaling, 9.3 buildings, jit batch:");
    let f = buildings.frame("building").unwrap();
    for (n, ns) in scaling(&buildings, f, "goal", &[1_000, 10_000, 100_000, 1_000_000, 10_000_000], 1).unwrap() {
        println!("  {n:>10} entities {ns:>8.3} ns/entity");
    }
}
