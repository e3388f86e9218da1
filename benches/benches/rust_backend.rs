//! Generated Rust (rustc-optimised, from `framescript::rust`) against the JIT and the
//! interpreter, per entity, batch and per instance, on the same rule sets and random
//! instances. The generated code is the yardstick for the JIT.

mod sets {
    include!(concat!(env!("OUT_DIR"), "/rust_rule_sets.rs"));
}

use framescript::interp::Interpreter;
use framescript::ir::lower;
use framescript::jit::{Column, Options, RuleSetVersion};
use framescript_testkit::{instances, random_columns, time, SplitMix64};
use std::hint::black_box;

macro_rules! compare {
    ($m:ident, $n:expr) => {{
        let n: usize = $n;
        let (_, checked) = framescript::check::check_source(sets::$m::TEXT);
        let kb = &checked.kb;
        let frame = kb.frame(sets::$m::FRAME).unwrap();
        let d = lower(kb, frame, "goal").unwrap();
        let mut rng = SplitMix64::new(1);
        let columns = random_columns(&d, n, &mut rng);
        // The same rows as structs.
        let mut items = vec![sets::$m::Subject::default(); n];
        for (input, column) in d.inputs.iter().zip(&columns) {
            for (row, item) in items.iter_mut().enumerate() {
                let x = match column {
                    Column::Codes(c) => c[row] as f64,
                    Column::Numbers(c) => c[row],
                };
                sets::$m::set(item, &input.slot, x);
            }
        }
        let version = RuleSetVersion::compile(vec![d.clone()], Options::default()).unwrap();
        let f = version.function("goal").unwrap();
        let refs: Vec<&Column> = columns.iter().collect();
        let mut out = vec![0u8; n];
        let runs = if n >= 1_000_000 { 7 } else { 21 };
        let jit_batch = time(runs, || f.decide_batch(&refs, n, &mut out).unwrap());
        let jit_each = time(runs, || f.decide_each(&refs, n, &mut out).unwrap());
        let mut values = vec![None; n];
        let rust_batch = time(runs, || sets::$m::batch(black_box(&items), &mut values));
        let rust_each = time(runs, || {
            for (o, item) in out.iter_mut().zip(&items) {
                *o = sets::$m::one(black_box(item));
            }
        });
        // Both back ends agree on every row.
        let mut jit = vec![0u8; n];
        f.decide_batch(&refs, n, &mut jit).unwrap();
        for (row, item) in items.iter().enumerate() {
            let code = sets::$m::one(item);
            let from_jit = f.value_of(jit[row]);
            let from_rust = (code != 255).then(|| d.outputs[code as usize].as_str());
            assert_eq!(from_jit, from_rust, "row {row}");
        }
        let sample = n.min(20_000);
        let rows = instances(&d, &columns, frame, 0..sample);
        let interp = Interpreter::new(kb);
        let interp_time = time(3, || {
            for r in &rows {
                black_box(interp.value(r, "goal"));
            }
        });
        let ns = |t: std::time::Duration, k: usize| t.as_secs_f64() * 1e9 / k as f64;
        let (jb, rb, je, re) = (ns(jit_batch, n), ns(rust_batch, n), ns(jit_each, n), ns(rust_each, n));
        println!(
            "{:<16} {:>9} | batch: rust {rb:>7.3} jit {jb:>7.3} ns (jit/rust {:>5.2}) | per instance: rust {re:>7.3} jit {je:>7.3} ns (jit/rust {:>5.2}) | interpreter {:>8.1} ns",
            stringify!($m),
            n,
            jb / rb,
            je / re,
            ns(interp_time, sample)
        );
    }};
}

fn main() {
    println!("per entity, medians of repeated runs, random instances (about 5% of values missing):");
    compare!(buildings, 1_000_000);
    compare!(roads, 1_000_000);
    compare!(generated_50, 1_000_000);
    compare!(generated_1000, 100_000);
}
