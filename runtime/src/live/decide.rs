//! Decided values of the live tables: per table and rule-decided slot, a column of decided
//! values and the rows that must be decided again. A slot is decided by its compiled function
//! (with the tests of its `exists`), or by the interpreter where it has no native form or the
//! interpreter is chosen. Compiled functions are built per slot, so a new rule rebuilds one
//! slot's function only: first quickly, while an optimised build runs on another thread and
//! is swapped in when it is ready.

use framescript::ir::{self, value_of, with_witness_tests, witness_name, ColumnKind, Decision, Source, MISSING};
use framescript::jit::{Column, Form, JitError, Options, RuleSetVersion, Tier};
use framescript::kb::{FrameId, KnowledgeBase, Value};
use std::collections::HashMap;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::sync::{LazyLock, Mutex};

type Build = (Vec<Decision>, Options, Sender<Result<RuleSetVersion, JitError>>);

/// Work for the optimiser thread.
enum Job {
    Build(Build),
    /// Something whose freeing would only delay the caller (a replaced version's code, the
    /// knowledge a correction replaced).
    Free(Box<dyn Send>),
}

/// One thread that builds optimised versions in turn, so that a new rule does not pay for
/// starting a thread.
static OPTIMISER: LazyLock<Mutex<Sender<Job>>> = LazyLock::new(|| {
    let (tx, rx) = channel::<Job>();
    std::thread::Builder::new()
        .name("framescript-optimiser".into())
        .spawn(move || {
            for job in rx {
                match job {
                    Job::Build((decisions, options, reply)) => {
                        let _ = reply.send(RuleSetVersion::compile(decisions, options));
                    }
                    Job::Free(value) => drop(value),
                }
            }
        })
        .expect("the optimiser thread starts");
    Mutex::new(tx)
});

/// Queues a build; the receiver gets it when it is done.
fn optimise(decisions: Vec<Decision>, options: Options) -> Receiver<Result<RuleSetVersion, JitError>> {
    let (reply, result) = channel();
    let queued = OPTIMISER.lock().map(|tx| tx.send(Job::Build((decisions, options, reply))).is_ok()).unwrap_or(false);
    if !queued {
        // No optimiser thread: the quick build keeps serving.
        let (_, none) = channel();
        return none;
    }
    result
}

/// Frees a value on the optimiser thread, or here if there is none.
pub fn free_behind<T: Send + 'static>(value: T) {
    let job = Job::Free(Box::new(value));
    if let Ok(tx) = OPTIMISER.lock() {
        // A send that fails hands the job back, and it is freed here.
        let _ = tx.send(job);
    }
}

/// How a slot is decided.
pub enum Decider {
    Native(Box<Native>),
    /// The interpreter decides it, for this reason.
    Interpreted(String),
}

/// What serves a slot with a native form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Serving {
    /// Its lowered rules, walked over the columns: a new rule serves at once this way while its
    /// code is built on the optimiser thread.
    Walked,
    /// Compiled code of this tier.
    Compiled(Tier),
}

type Pending = Receiver<Result<RuleSetVersion, JitError>>;

pub struct Native {
    pub decision: Decision,
    /// The decisions compiled for it: its own and the tests of its `exists`.
    decisions: Vec<Decision>,
    /// The compiled code serving, if any is ready.
    version: Option<Arc<RuleSetVersion>>,
    pub serving: Serving,
    /// The quick build, while it runs.
    quick: Option<Pending>,
    /// The optimised build, while it runs.
    optimising: Option<Pending>,
}

impl Native {
    /// Builds a slot's functions: quickly now, optimised in the background when `background`.
    pub fn build(decision: Decision, background: bool) -> Result<Native, JitError> {
        let all = with_witness_tests(decision.clone());
        // The live tables are always decided in batches. While an optimised build follows,
        // the quick one is built in the form that compiles fastest.
        let form = background.then_some(Form::Branching);
        let quick = RuleSetVersion::compile(all.clone(), quick_options(form))?;
        let optimising = background.then(|| optimise(all.clone(), optimised_options()));
        let serving = Serving::Compiled(Tier::Quick);
        Ok(Native { decision, decisions: all, version: Some(Arc::new(quick)), serving, quick: None, optimising })
    }

    /// A slot's functions built behind it: its rules are walked until the quick build, then
    /// the optimised one, come from the optimiser thread. Nothing is compiled on the caller's
    /// thread, so a new rule serves at once.
    pub fn build_behind(decision: Decision) -> Native {
        let all = with_witness_tests(decision.clone());
        let quick = Some(optimise(all.clone(), quick_options(Some(Form::Branching))));
        let optimising = Some(optimise(all.clone(), optimised_options()));
        Native { decision, decisions: all, version: None, serving: Serving::Walked, quick, optimising }
    }

    /// Swaps in a build that has finished, the optimised one first; `wait` waits for the
    /// optimised one.
    pub fn poll(&mut self, wait: bool) {
        if let Some(v) = finished(&mut self.optimising, wait) {
            self.version = Some(Arc::new(v));
            self.serving = Serving::Compiled(Tier::Optimized);
            self.quick = None;
        } else if let Some(v) = finished(&mut self.quick, wait) {
            self.version = Some(Arc::new(v));
            self.serving = Serving::Compiled(Tier::Quick);
        }
    }

    /// Decides `out.len()` rows of the decision named `name` (the slot, or one of its
    /// `exists` tests) from its input columns, by whatever serves it now.
    fn decide_rows(&self, name: &str, columns: &[&Column], out: &mut [u8]) -> Result<(), JitError> {
        match &self.version {
            Some(v) => v.function(name).expect("the version holds its decisions").decide_batch(columns, out.len(), out),
            None => {
                let d = self.named(name);
                ir::decide_rows(d, columns, out).map_err(JitError::Columns)
            }
        }
    }

    /// The decision named `name`, as its functions read their columns.
    fn named(&self, name: &str) -> &Decision {
        self.decisions.iter().find(|d| d.slot == name).expect("built with the slot")
    }
}

/// A build that has come back (`wait`: waited for), once. A failed build, or one that will
/// never come, is forgotten, and what served before goes on serving.
fn finished(pending: &mut Option<Pending>, wait: bool) -> Option<RuleSetVersion> {
    let p = pending.as_ref()?;
    let outcome = if wait { p.recv().ok() } else { p.try_recv().ok() };
    if outcome.is_some() || wait {
        *pending = None;
    }
    outcome.and_then(Result::ok)
}

fn quick_options(form: Option<Form>) -> Options {
    Options { batch_only: true, form, ..Options::quick() }
}

fn optimised_options() -> Options {
    Options { batch_only: true, ..Options::default() }
}

/// The decided values of one slot over one table.
pub struct Cache {
    pub values: Vec<Option<Value>>,
    pub dirty: Vec<bool>,
    /// Any dirty row at all.
    pub stale: bool,
}

impl Cache {
    pub fn new(rows: usize) -> Cache {
        Cache { values: vec![None; rows], dirty: vec![true; rows], stale: true }
    }

    pub fn grow(&mut self) {
        self.values.push(None);
        self.dirty.push(true);
        self.stale = true;
    }

    pub fn mark(&mut self, row: usize) {
        self.dirty[row] = true;
        self.stale = true;
    }

    pub fn mark_all(&mut self) {
        self.dirty.iter_mut().for_each(|d| *d = true);
        self.stale = true;
    }
}

/// What a slot's decision depends on, for marking rows to decide again.
#[derive(Debug, Clone, Default)]
pub struct Reads {
    /// Slots of the same instance read, directly or through other decided slots.
    pub slots: Vec<String>,
    /// It reads other instances (`exists`, `of`): any change anywhere may change it.
    pub others: bool,
}

/// The slots a rule set reads from its own instance, through the slots those rules read, and
/// whether it looks at other instances.
pub fn reads(kb: &KnowledgeBase, frame: FrameId, slot: &str) -> Reads {
    let mut out = Reads::default();
    let mut work = vec![slot.to_string()];
    while let Some(s) = work.pop() {
        let Some((_, decl)) = kb.slot(frame, &s) else { continue };
        let Some(rules) = &decl.rule else { continue };
        for read in rules.reads.iter().map(|r| &r.slot) {
            if !out.slots.contains(read) {
                out.slots.push(read.clone());
                work.push(read.clone());
            }
        }
        out.others |= ir::reads_other_instances(&rules.chain);
    }
    out
}

/// How a slot's native code is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Building {
    /// A quick build now, which serves from then on.
    Quick,
    /// A quick build now, and an optimised one on the optimiser thread.
    QuickThenOptimised,
    /// Both on the optimiser thread, the rules walked meanwhile ([`Native::build_behind`]).
    Behind,
}

/// Chooses and builds the decider of a slot seen from a frame.
pub fn decider(kb: &KnowledgeBase, frame: FrameId, slot: &str, native: bool, building: Building) -> Decider {
    if !native {
        return Decider::Interpreted("the interpreter was chosen".into());
    }
    let decision = match ir::lower(kb, frame, slot) {
        Ok(d) => d,
        Err(u) => return Decider::Interpreted(u.0),
    };
    // A multivalued slot is no code column; its readers are interpreted.
    if let Some(i) = decision
        .inputs
        .iter()
        .find(|i| i.source == Source::Slot && kb.slot(frame, &i.slot).is_some_and(|(_, s)| s.multivalued))
    {
        return Decider::Interpreted(format!("it reads the multivalued slot `{}`", i.slot));
    }
    let built = match building {
        Building::Quick => Native::build(decision, false),
        Building::QuickThenOptimised => Native::build(decision, true),
        Building::Behind => Ok(Native::build_behind(decision)),
    };
    match built {
        Ok(n) => Decider::Native(Box::new(n)),
        Err(e) => Decider::Interpreted(e.to_string()),
    }
}

/// An input column over some rows of a table, built from the values a closure reads.
pub fn input_column(kind: &ColumnKind, rows: &[usize], value: impl Fn(usize) -> Option<Value>) -> Column {
    match kind {
        ColumnKind::Code(values) => Column::Codes(
            rows.iter()
                .map(|&r| match value(r) {
                    Some(Value::Atom(a)) => values.iter().position(|v| *v == a).map_or(MISSING, |p| p as u8),
                    _ => MISSING,
                })
                .collect(),
        ),
        ColumnKind::Number => Column::Numbers(
            rows.iter()
                .map(|&r| match value(r) {
                    Some(Value::Number(n)) => n,
                    _ => f64::NAN,
                })
                .collect(),
        ),
    }
}

/// Decides the given rows with a native decision; `column(input, rows)` builds each input read
/// from a slot (of `this`, or of the instance a reference reaches) over the rows, `found` names what each `exists` found.
pub fn decide_native(
    native: &Native,
    rows: &[usize],
    column: impl Fn(&ir::Input, &[usize]) -> Column,
    found: &[Option<String>],
) -> Result<Vec<Option<Value>>, JitError> {
    let d = native.named(&native.decision.slot);
    let columns: Vec<Column> = d
        .inputs
        .iter()
        .map(|input| match &input.source {
            Source::Slot | Source::Of { .. } => column(input, rows),
            Source::Exists(k) => Column::Codes(vec![u8::from(found[*k].is_some()); rows.len()]),
            // Relation slots are asked one pair at a time, by the interpreter.
            Source::IsA { .. } => Column::Codes(vec![0; rows.len()]),
        })
        .collect();
    let refs: Vec<&Column> = columns.iter().collect();
    let mut out = vec![MISSING; rows.len()];
    native.decide_rows(&d.slot, &refs, &mut out)?;
    let names: Vec<Option<&str>> = found.iter().map(|f| f.as_deref()).collect();
    Ok(out.iter().map(|&c| value_of(d, c, &names)).collect())
}

/// The test of `exists` number `k` of a native decision, over some rows of another table:
/// which rows pass.
pub fn witness_rows(
    native: &Native,
    k: usize,
    rows: &[usize],
    column: impl Fn(&ir::Input, &[usize]) -> Column,
) -> Result<Vec<bool>, JitError> {
    let name = witness_name(&native.decision.slot, k);
    let columns: Vec<Column> = native.named(&name).inputs.iter().map(|i| column(i, rows)).collect();
    let refs: Vec<&Column> = columns.iter().collect();
    let mut out = vec![0u8; rows.len()];
    native.decide_rows(&name, &refs, &mut out)?;
    Ok(out.into_iter().map(|c| c == 1).collect())
}

/// Deciders by the slot as a frame's instances see it, shared by the tables of that frame.
#[derive(Default)]
pub struct Deciders {
    pub by_slot: HashMap<FrameSlot, Decider>,
}

/// A slot as the instances of a frame see it (declared there or inherited).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct FrameSlot {
    pub frame: FrameId,
    pub slot: String,
}

impl FrameSlot {
    pub fn new(frame: FrameId, slot: &str) -> FrameSlot {
        FrameSlot { frame, slot: slot.to_string() }
    }
}

/// The column of one slot in one table.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct TableSlot {
    pub table: usize,
    pub slot: String,
}

impl TableSlot {
    pub fn new(table: usize, slot: &str) -> TableSlot {
        TableSlot { table, slot: slot.to_string() }
    }
}
