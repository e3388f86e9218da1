//! Measuring decision speed: random instances of a frame, decided by each back end, with
//! nanoseconds per entity and compile times. `fsc bench` prints these; `benches/` runs them on
//! the rule sets of the language reference.

use crate::inputs::{instances, random_columns};
use framescript::interp::Interpreter;
use framescript::ir::lower_with_dependencies;
use framescript::ir::Decision;
use framescript::ir::Unsupported;
use framescript::jit::{Column, Form, JitError, Options, RuleSetVersion};
use framescript::kb::{FrameId, Instance, KnowledgeBase};
use splitmix::SplitMix64;
use std::time::{Duration, Instant};

/// Why a slot's rule set could not be measured: it has no native form, or did not compile.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    #[error(transparent)]
    Unsupported(#[from] Unsupported),
    #[error(transparent)]
    Jit(#[from] JitError),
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
    /// The reference interpreter asked for an explanation (`query`: every rule tried is
    /// recorded), and for the value only (`value`).
    pub interp_explained_ns: f64,
    pub interp_ns: f64,
    pub batch_ns: f64,
    pub each_ns: f64,
    pub other_form_batch_ns: f64,
}

/// Measures one slot's rule set over `entities` random instances.
pub fn measure(
    kb: &KnowledgeBase,
    frame: FrameId,
    slot: &str,
    entities: usize,
    seed: u64,
) -> Result<Report, MeasureError> {
    let decisions = lower_with_dependencies(kb, frame, slot)?;
    let target = decisions.last().expect("the slot itself").clone();
    let form = Form::choose(&target);
    let version = RuleSetVersion::compile(vec![target.clone()], Options::default())?;
    let compile_time = |options: Options| {
        time(15, || {
            RuleSetVersion::compile(vec![target.clone()], options).expect("compiles");
        })
    };
    let (compile, compile_quick) = (compile_time(Options::default()), compile_time(Options::quick()));
    let other_form = if form == Form::Selecting { Form::Branching } else { Form::Selecting };
    let other = RuleSetVersion::compile(vec![target.clone()], Options::form(other_form))?;
    let f = version.function(slot).expect("compiled");
    let g = other.function(slot).expect("compiled");
    let mut rng = SplitMix64::new(seed);
    let columns = random_columns(&target, entities, &mut rng);
    let refs: Vec<&Column> = columns.iter().collect();
    let mut out = vec![0u8; entities];
    let runs = if entities >= 1_000_000 { 5 } else { 11 };
    let batch = time(runs, || f.decide_batch(&refs, entities, &mut out).expect("columns fit"));
    let other_batch = time(runs, || g.decide_batch(&refs, entities, &mut out).expect("columns fit"));
    let each = time(runs, || f.decide_each(&refs, entities, &mut out).expect("columns fit"));
    let rows = interpreter_sample(&target, &columns, frame, entities);
    let interp = Interpreter::new(kb);
    let interp_explained = interpreter_ns(&rows, |r| {
        std::hint::black_box(interp.query(r, slot, &[]).expect("the slot is asked rightly"));
    });
    let interp_time = interpreter_ns(&rows, |r| {
        std::hint::black_box(interp.value(r, slot));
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
        interp_explained_ns: interp_explained,
        interp_ns: interp_time,
        batch_ns: per(batch, entities),
        each_ns: per(each, entities),
        other_form_batch_ns: per(other_batch, entities),
    })
}

/// The rows an interpreter is measured on: the first of the random rows, as instances. An
/// interpreter is thousands of times slower than the batch, so a sample suffices.
pub fn interpreter_sample(target: &Decision, columns: &[Column], frame: FrameId, entities: usize) -> Vec<Instance> {
    instances(target, columns, frame, 0..entities.min(20_000))
}

/// The same sample as [`measure`] takes for the interpreter, for other interpreters to be
/// measured on.
pub fn interpreter_rows(
    kb: &KnowledgeBase,
    frame: FrameId,
    slot: &str,
    entities: usize,
    seed: u64,
) -> Result<Vec<Instance>, MeasureError> {
    let target = lower_with_dependencies(kb, frame, slot)?.pop().expect("the slot itself");
    let columns = random_columns(&target, entities, &mut SplitMix64::new(seed));
    Ok(interpreter_sample(&target, &columns, frame, entities))
}

/// Nanoseconds per row of deciding every row with `decide`, the median of three runs.
pub fn interpreter_ns(rows: &[Instance], mut decide: impl FnMut(&Instance)) -> f64 {
    let t = time(3, || rows.iter().for_each(&mut decide));
    t.as_secs_f64() * 1e9 / rows.len().max(1) as f64
}

/// Nanoseconds per entity of the JIT batch at each size, for the linearity table.
pub fn scaling(
    kb: &KnowledgeBase,
    frame: FrameId,
    slot: &str,
    sizes: &[usize],
    seed: u64,
) -> Result<Vec<(usize, f64)>, MeasureError> {
    let decisions = lower_with_dependencies(kb, frame, slot)?;
    let target = decisions.last().expect("the slot itself").clone();
    let version = RuleSetVersion::compile(vec![target.clone()], Options::default())?;
    let f = version.function(slot).expect("compiled");
    let mut out = Vec::new();
    for &n in sizes {
        let mut rng = SplitMix64::new(seed);
        let columns = random_columns(&target, n, &mut rng);
        let refs: Vec<&Column> = columns.iter().collect();
        let mut result = vec![0u8; n];
        let runs = (10_000_000 / n.max(1)).clamp(3, 101);
        let t = time(runs, || f.decide_batch(&refs, n, &mut result).expect("columns fit"));
        out.push((n, t.as_secs_f64() * 1e9 / n as f64));
    }
    Ok(out)
}
