//! Measuring decision speed: random instances of a frame, decided by each back end, with
//! nanoseconds per entity and compile times. `fsc bench` prints these; `benches/` runs them on
//! the rule sets of the language reference.

use crate::batch::lower_with_dependencies;
use crate::interp::Interpreter;
use crate::ir::{ColumnKind, Decision, MISSING};
use crate::jit::{Column, Form, Options, RuleSetVersion};
use crate::kb::{FrameId, Instance, KnowledgeBase, Value};
use std::time::{Duration, Instant};

/// A small fast generator (SplitMix64), so runs repeat exactly for a seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
}

/// Random input columns for a decision: about 5% of values missing.
pub fn random_columns(d: &Decision, rows: usize, rng: &mut Rng) -> Vec<Column> {
    d.inputs
        .iter()
        .map(|input| match &input.kind {
            ColumnKind::Code(values) => Column::Codes(
                (0..rows)
                    .map(|_| if rng.below(20) == 0 { MISSING } else { rng.below(values.len() as u64) as u8 })
                    .collect(),
            ),
            ColumnKind::Number => Column::Numbers(
                (0..rows)
                    .map(|_| if rng.below(20) == 0 { f64::NAN } else { (rng.below(4001) as f64 - 2000.0) / 100.0 })
                    .collect(),
            ),
        })
        .collect()
}

/// The same rows as instances, for the interpreter.
pub fn instances(d: &Decision, columns: &[Column], frame: FrameId, rows: std::ops::Range<usize>) -> Vec<Instance> {
    rows.map(|i| {
        let mut values = Vec::new();
        for (input, column) in d.inputs.iter().zip(columns) {
            match (column, &input.kind) {
                (Column::Codes(c), ColumnKind::Code(names)) if c[i] != MISSING => {
                    values.push((input.slot.clone(), Value::Atom(names[c[i] as usize].clone())))
                }
                (Column::Numbers(c), _) if !c[i].is_nan() => values.push((input.slot.clone(), Value::Number(c[i]))),
                _ => {}
            }
        }
        Instance { name: format!("e{i}"), frames: vec![frame], values, span: Default::default() }
    })
    .collect()
}

fn median(mut xs: Vec<Duration>) -> Duration {
    xs.sort();
    xs[xs.len() / 2]
}

/// Times `f` `runs` times and gives the median.
pub fn time(runs: usize, mut f: impl FnMut()) -> Duration {
    median(
        (0..runs.max(1))
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed()
            })
            .collect(),
    )
}

#[derive(Debug, Clone)]
pub struct Report {
    pub slot: String,
    pub rules: usize,
    pub tests: usize,
    pub entities: usize,
    pub form: Form,
    /// The cost model's estimates, ns per entity: `(selecting, branching)`.
    pub estimates: (f64, f64),
    /// Compile time of the optimised version, and of the quick one.
    pub compile: Duration,
    pub compile_quick: Duration,
    pub interp_ns: f64,
    pub batch_ns: f64,
    pub each_ns: f64,
    pub other_form_batch_ns: f64,
}

/// Measures one slot's rule set over `entities` random instances.
pub fn measure(kb: &KnowledgeBase, frame: FrameId, slot: &str, entities: usize, seed: u64) -> Result<Report, String> {
    let decisions = lower_with_dependencies(kb, frame, slot).map_err(|e| e.to_string())?;
    let target = decisions.last().expect("the slot itself").clone();
    let form = Form::choose(&target);
    let version = RuleSetVersion::compile(vec![target.clone()], Options::default()).map_err(|e| e.to_string())?;
    let compile_time = |options: Options| {
        time(15, || {
            RuleSetVersion::compile(vec![target.clone()], options).expect("compiles");
        })
    };
    let (compile, compile_quick) = (compile_time(Options::default()), compile_time(Options::quick()));
    let other_form = if form == Form::Selecting { Form::Branching } else { Form::Selecting };
    let other = RuleSetVersion::compile(vec![target.clone()], Options::form(other_form)).map_err(|e| e.to_string())?;
    let f = version.function(slot).expect("compiled");
    let g = other.function(slot).expect("compiled");
    let mut rng = Rng::new(seed);
    let columns = random_columns(&target, entities, &mut rng);
    let refs: Vec<&Column> = columns.iter().collect();
    let mut out = vec![0u8; entities];
    let runs = if entities >= 1_000_000 { 5 } else { 11 };
    let batch = time(runs, || f.decide_batch(&refs, entities, &mut out).expect("columns fit"));
    let other_batch = time(runs, || g.decide_batch(&refs, entities, &mut out).expect("columns fit"));
    let each = time(runs, || f.decide_each(&refs, entities, &mut out).expect("columns fit"));
    // The interpreter is measured on a sample: it is thousands of times slower.
    let sample = entities.min(20_000);
    let rows = instances(&target, &columns, frame, 0..sample);
    let interp = Interpreter::new(kb);
    let interp_time = time(3, || {
        for r in &rows {
            std::hint::black_box(interp.value(r, slot));
        }
    });
    let per = |d: Duration, n: usize| d.as_secs_f64() * 1e9 / n as f64;
    Ok(Report {
        slot: slot.to_string(),
        rules: target.rules.len(),
        tests: target.tests,
        entities,
        form,
        estimates: Form::estimates(&target),
        compile,
        compile_quick,
        interp_ns: per(interp_time, sample),
        batch_ns: per(batch, entities),
        each_ns: per(each, entities),
        other_form_batch_ns: per(other_batch, entities),
    })
}

/// Nanoseconds per entity of the JIT batch at each size, for the linearity table.
pub fn scaling(
    kb: &KnowledgeBase,
    frame: FrameId,
    slot: &str,
    sizes: &[usize],
    seed: u64,
) -> Result<Vec<(usize, f64)>, String> {
    let decisions = lower_with_dependencies(kb, frame, slot).map_err(|e| e.to_string())?;
    let target = decisions.last().expect("the slot itself").clone();
    let version = RuleSetVersion::compile(vec![target.clone()], Options::default()).map_err(|e| e.to_string())?;
    let f = version.function(slot).expect("compiled");
    let mut out = Vec::new();
    for &n in sizes {
        let mut rng = Rng::new(seed);
        let columns = random_columns(&target, n, &mut rng);
        let refs: Vec<&Column> = columns.iter().collect();
        let mut result = vec![0u8; n];
        let runs = (10_000_000 / n.max(1)).clamp(3, 101);
        let t = time(runs, || f.decide_batch(&refs, n, &mut result).expect("columns fit"));
        out.push((n, t.as_secs_f64() * 1e9 / n as f64));
    }
    Ok(out)
}

/// The source of a knowledge base whose slot `thing.goal` has about `rules` rules: exceptions
/// and alternatives over six enumerated and (with `numeric`) two numeric slots, as a
/// trainer's corrections would grow them.
pub fn generated_rule_base(rules: usize, numeric: bool, seed: u64) -> String {
    let mut rng = Rng::new(seed);
    let mut s = String::from("thing ako object with\n");
    for k in 0..6 {
        s.push_str(&format!("    e{k}:\n        range [v0, v1, v2, v3]\n"));
    }
    s.push_str("    n0:\n        range number\n    n1:\n        range number\n");
    s.push_str("    goal:\n        range [g0, g1, g2, g3, g4, g5, g6, g7]\n        if_needed\n");
    s.push_str("            if true then g0 because c0\n");
    // Open chains as (indent); each new rule goes into a random open chain, or opens one
    // under the previous rule.
    let mut depth = 1usize;
    let mut first = true;
    for i in 1..rules {
        let test = |rng: &mut Rng| {
            if numeric && rng.below(4) == 0 {
                let op = [">", "<=", ">=", "<"][rng.below(4) as usize];
                format!("this n{} {op} {}", rng.below(2), rng.below(20) as i64 - 10)
            } else {
                format!("this e{} == v{}", rng.below(6), rng.below(4))
            }
        };
        let cond =
            if rng.below(2) == 0 { test(&mut rng) } else { format!("{} and {}", test(&mut rng), test(&mut rng)) };
        let indent = 12 + 4 * depth;
        if first {
            s.push_str(&format!("{:indent$}except\n", "", indent = indent));
            first = false;
        } else {
            s.push_str(&format!("{:indent$}else\n", "", indent = indent));
        }
        s.push_str(&format!("{:indent$}if {cond} then g{} because c{i}\n", "", rng.below(8), indent = indent));
        match rng.below(10) {
            0 if depth < 12 => {
                depth += 1;
                first = true;
            }
            1 if depth > 1 => depth -= 1,
            _ => {}
        }
    }
    s
}

/// A knowledge base whose slot `x.goal` is one chain of `n` rules.
pub fn long_chain(n: usize) -> String {
    let mut s = String::from(
        "x ako object with\n    v:\n        range number\n    goal:\n        range [none, hit]\n        if_needed\n            if true then none because c0\n                except\n",
    );
    for i in 0..n {
        if i > 0 {
            s.push_str("                else\n");
        }
        s.push_str(&format!("                if this v == {i} then hit because c{}\n", i + 1));
    }
    s
}
