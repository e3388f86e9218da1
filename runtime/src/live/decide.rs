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

/// One thread that builds optimised versions in turn, so that a new rule does not pay for
/// starting a thread.
static OPTIMISER: LazyLock<Mutex<Sender<Build>>> = LazyLock::new(|| {
    let (tx, rx) = channel::<Build>();
    std::thread::Builder::new()
        .name("framescript-optimiser".into())
        .spawn(move || {
            for (decisions, options, reply) in rx {
                let _ = reply.send(RuleSetVersion::compile(decisions, options));
            }
        })
        .expect("the optimiser thread starts");
    Mutex::new(tx)
});

/// Queues an optimised build; the receiver gets it when it is done.
fn optimise(decisions: Vec<Decision>, options: Options) -> Receiver<Result<RuleSetVersion, JitError>> {
    let (reply, result) = channel();
    let queued = OPTIMISER.lock().map(|tx| tx.send((decisions, options, reply)).is_ok()).unwrap_or(false);
    if !queued {
        // No optimiser thread: the quick build keeps serving.
        let (_, none) = channel();
        return none;
    }
    result
}

/// How a slot is decided.
pub enum Decider {
    Native(Box<Native>),
    /// The interpreter decides it, for this reason.
    Interpreted(String),
}

pub struct Native {
    pub decision: Decision,
    pub version: Arc<RuleSetVersion>,
    pub tier: Tier,
    /// The optimised build, while it runs.
    optimising: Option<Receiver<Result<RuleSetVersion, JitError>>>,
}

impl Native {
    /// Builds a slot's functions: quickly now, optimised in the background when `background`.
    pub fn build(decision: Decision, background: bool) -> Result<Native, JitError> {
        let all = with_witness_tests(decision.clone());
        // The live tables are always decided in batches. While an optimised build follows,
        // the quick one is built in the form that compiles fastest.
        let form = background.then_some(Form::Branching);
        let quick = RuleSetVersion::compile(all.clone(), Options { batch_only: true, form, ..Options::quick() })?;
        let optimised = Options { batch_only: true, ..Options::default() };
        let optimising = background.then(|| optimise(all, optimised));
        Ok(Native { decision, version: Arc::new(quick), tier: Tier::Quick, optimising })
    }

    /// Swaps in the optimised version if its build has finished; `wait` waits for it.
    pub fn poll(&mut self, wait: bool) {
        let Some(pending) = &self.optimising else { return };
        let outcome = if wait { pending.recv().ok() } else { pending.try_recv().ok() };
        match outcome {
            Some(Ok(v)) => {
                self.version = Arc::new(v);
                self.tier = Tier::Optimized;
                self.optimising = None;
            }
            // A failed optimised build leaves the quick one serving.
            Some(Err(_)) => self.optimising = None,
            None if wait => self.optimising = None,
            None => {}
        }
    }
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

/// Chooses and builds the decider of a slot seen from a frame.
pub fn decider(kb: &KnowledgeBase, frame: FrameId, slot: &str, native: bool, background: bool) -> Decider {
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
    match Native::build(decision, background) {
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
    let f = native.version.function(&native.decision.slot).expect("the version holds its slot");
    let d = &f.decision;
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
    f.decide_batch(&refs, rows.len(), &mut out)?;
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
    let test = native.version.function(&witness_name(&native.decision.slot, k)).expect("compiled with the slot");
    let columns: Vec<Column> = test.decision.inputs.iter().map(|i| column(i, rows)).collect();
    let refs: Vec<&Column> = columns.iter().collect();
    let mut out = vec![0u8; rows.len()];
    test.decide_batch(&refs, rows.len(), &mut out)?;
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
