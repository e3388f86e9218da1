//! The live knowledge base (`docs/language.md`, "The live knowledge base"): the knowledge
//! (frames, rules, cases) with the instances of a world in columnar tables. Values are put,
//! replaced and removed with range checks and daemons; rule-decided slots are read from
//! decided columns that only the rows whose inputs changed are decided again for; a trainer's
//! correction becomes a rule whose slot alone is recompiled and live at once.

mod decide;
pub mod table;

use crate::acquire::{help_line, AcquireError, Proposal, Target, Update};
use crate::explain::{explain, Explanation};
use crate::knowledge::Knowledge;
pub use decide::Serving;
use decide::{
    decide_native, decider, free_behind, input_column, reads, witness_rows, Building, Cache, Decider, Deciders,
    FrameSlot, Reads, TableSlot,
};
use framescript::interp::Interpreter;
use framescript::ir::{ColumnKind, Source, MISSING};
use framescript::jit::Column;
use framescript::kb::{FrameId, Instance, KnowledgeBase, Slot, Value};
use framescript::span::Span;
use framescript::syntax::ast::{DaemonKind, Term};
use std::borrow::Cow;
use std::collections::HashMap;
use table::{Data, Kind, Table};

/// How deep daemons may set off other daemons.
const MAX_DAEMON_DEPTH: usize = 16;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LiveError {
    #[error("no live instance `{0}`")]
    UnknownInstance(String),
    #[error("no generic frame `{0}`")]
    UnknownFrame(String),
    #[error("`{0}` already names an instance")]
    NameTaken(String),
    #[error("`{instance}` has no slot `{slot}`")]
    UnknownSlot { instance: String, slot: String },
    #[error("refused: `{value}` is outside the range of `{instance}`'s slot `{slot}`: {range}{}", help_line(.help))]
    OutOfRange { instance: String, slot: String, value: String, range: String, help: Option<String> },
    #[error("{0}")]
    Daemon(String),
    #[error("{0}")]
    Query(String),
    #[error("{0}")]
    Jit(String),
    /// The correction could not be journaled, so it was not kept.
    #[error("not kept: the journal could not be written: {0}")]
    Journal(String),
}

/// Why the interpreter, not native code, serves a slot.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Interpreted(pub String);

/// Which back end decides rule-decided slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// Compiled functions, with the interpreter for rule sets that have no native form.
    Jit,
    Interpreter,
}

pub struct LiveKb {
    knowledge: Knowledge,
    tables: Vec<Table>,
    by_frames: HashMap<Vec<FrameId>, usize>,
    /// Live instances by name: (table, row).
    index: HashMap<String, (usize, usize)>,
    next_seq: u64,
    backend: Backend,
    /// Whether a rebuilt slot is optimised on another thread (else it stays quick).
    optimise_in_background: bool,
    deciders: Deciders,
    caches: HashMap<TableSlot, Cache>,
    reads: HashMap<FrameSlot, Reads>,
    /// The knowledge with the live instances, for the interpreter; rebuilt when needed.
    mirror: Option<Knowledge>,
    /// What `print` daemons printed, in order.
    pub log: Vec<String>,
    /// Where kept rules are journaled and the knowledge saved, when it came from a file.
    store: Option<crate::store::Store>,
    /// How many row decisions were made since the last [`LiveKb::take_decided`] (to see that
    /// re-decision is incremental).
    decided: usize,
    /// What [`LiveKb::decide_changed`] showed last, per table and slot.
    watches: HashMap<TableSlot, Watch>,
}

/// The values of one slot over one table as [`LiveKb::decide_changed`] last showed them, and
/// the rows that may have changed since.
#[derive(Default)]
struct Watch {
    seen: Vec<Option<Value>>,
    rows: Vec<usize>,
}

impl LiveKb {
    /// The knowledge with its file's instances (if any) in tables. Loading runs no daemons.
    pub fn new(knowledge: Knowledge) -> Result<LiveKb, LiveError> {
        let instances = knowledge.kb().instances.to_vec();
        let mut live = LiveKb {
            knowledge,
            tables: Vec::new(),
            by_frames: HashMap::new(),
            index: HashMap::new(),
            next_seq: 0,
            backend: Backend::Jit,
            optimise_in_background: true,
            deciders: Deciders::default(),
            caches: HashMap::new(),
            reads: HashMap::new(),
            mirror: None,
            log: Vec::new(),
            store: None,
            decided: 0,
            watches: HashMap::new(),
        };
        for i in instances {
            let (t, row) = live.push(&i.name, i.frames.clone());
            for (slot, v) in &i.values {
                live.store(t, row, slot, Some(v));
            }
        }
        Ok(live)
    }

    /// Opens a knowledge base file with its journal: every committed correction is journaled
    /// before it is kept, and [`LiveKb::save`] writes the file.
    pub fn open(path: &std::path::Path) -> Result<LiveKb, crate::store::StoreError> {
        let (store, knowledge) = crate::store::Store::open(path)?;
        let mut live = LiveKb::new(knowledge).map_err(|e| crate::store::StoreError::Journal {
            path: path.to_path_buf(),
            line: 0,
            message: e.to_string(),
        })?;
        live.store = Some(store);
        Ok(live)
    }

    /// Saves the knowledge to the file it was opened from (atomically; the journal starts afresh).
    pub fn save(&mut self) -> Result<(), crate::store::StoreError> {
        match &mut self.store {
            Some(store) => store.save(&self.knowledge),
            None => Ok(()),
        }
    }

    pub fn knowledge(&self) -> &Knowledge {
        &self.knowledge
    }

    /// Journals every committed update to `store` from now on; the store must hold this
    /// knowledge (opened from it, or just saved with it).
    pub fn keep_in(&mut self, store: crate::store::Store) {
        self.store = Some(store);
    }

    /// Stops journaling, giving the store back (to keep it with rebuilt instances).
    pub fn take_store(&mut self) -> Option<crate::store::Store> {
        self.store.take()
    }

    /// Where committed updates are journaled, if anywhere.
    pub fn kept_in(&self) -> Option<&crate::store::Store> {
        self.store.as_ref()
    }

    pub fn kept_in_mut(&mut self) -> Option<&mut crate::store::Store> {
        self.store.as_mut()
    }

    fn kb(&self) -> &KnowledgeBase {
        self.knowledge.kb()
    }

    pub fn backend(&self) -> Backend {
        self.backend
    }

    pub fn set_backend(&mut self, backend: Backend) {
        self.backend = backend;
        self.deciders = Deciders::default();
        self.mark_everything();
    }

    /// Whether rebuilt slots are optimised on another thread after the quick build.
    pub fn set_optimise_in_background(&mut self, on: bool) {
        self.optimise_in_background = on;
    }

    /// Waits for background builds and swaps them in.
    pub fn wait_for_optimised(&mut self) {
        for d in self.deciders.by_slot.values_mut() {
            if let Decider::Native(n) = d {
                n.poll(true);
            }
        }
    }

    /// The tier serving a slot seen from a frame, or why the interpreter serves it.
    pub fn serving(&self, frame: &str, slot: &str) -> Option<Result<Serving, Interpreted>> {
        let f = self.kb().frame(frame)?;
        match self.deciders.by_slot.get(&FrameSlot::new(f, slot))? {
            Decider::Native(n) => Some(Ok(n.serving)),
            Decider::Interpreted(why) => Some(Err(Interpreted(why.clone()))),
        }
    }

    /// Row decisions made since the last call.
    pub fn take_decided(&mut self) -> usize {
        std::mem::take(&mut self.decided)
    }

    fn frame_id(&self, name: &str) -> Result<FrameId, LiveError> {
        self.kb().frame(name).ok_or_else(|| LiveError::UnknownFrame(name.to_string()))
    }

    fn locate(&self, name: &str) -> Result<(usize, usize), LiveError> {
        self.index.get(name).copied().ok_or_else(|| LiveError::UnknownInstance(name.to_string()))
    }

    /// The declaration of a slot for the instances of a table, and the frame that sees it.
    fn declaration(&self, t: usize, slot: &str) -> Option<(FrameId, &Slot)> {
        let kb = self.kb();
        self.tables[t].frames.iter().find_map(|&f| kb.slot(f, slot).map(|(_, s)| (f, s)))
    }

    fn declared(&self, t: usize, name: &str, slot: &str) -> Result<(FrameId, Slot), LiveError> {
        self.declaration(t, slot)
            .map(|(f, s)| (f, s.clone()))
            .ok_or_else(|| LiveError::UnknownSlot { instance: name.to_string(), slot: slot.to_string() })
    }

    /// A row for a new instance, its table made if needed; every decided column grows.
    fn push(&mut self, name: &str, frames: Vec<FrameId>) -> (usize, usize) {
        let t = match self.by_frames.get(&frames) {
            Some(&t) => t,
            None => {
                let table = Table::new(self.knowledge.kb(), frames.clone());
                self.tables.push(table);
                self.by_frames.insert(frames, self.tables.len() - 1);
                self.tables.len() - 1
            }
        };
        let row = self.tables[t].push(name, self.next_seq);
        self.next_seq += 1;
        self.index.insert(name.to_string(), (t, row));
        for (TableSlot { table: ct, .. }, cache) in &mut self.caches {
            if *ct == t {
                cache.grow();
            }
        }
        self.touch_all_watches(t, row);
        self.changed_others();
        (t, row)
    }

    /// Stores a value without checks or daemons, and marks what must be decided again.
    fn store(&mut self, t: usize, row: usize, slot: &str, value: Option<&Value>) {
        if let Some(c) = self.tables[t].column(slot) {
            self.tables[t].columns[c].set(row, value);
        }
        if let Some(w) = self.watches.get_mut(&TableSlot::new(t, slot)) {
            w.rows.push(row);
        }
        self.changed(t, row, slot);
    }

    /// A row of table `t` came or went: every watch over the table looks at it again.
    fn touch_all_watches(&mut self, t: usize, row: usize) {
        for (TableSlot { table: wt, .. }, w) in &mut self.watches {
            if *wt == t {
                w.rows.push(row);
            }
        }
    }

    /// Marks the decided columns that read `slot` of this row, and those reading others.
    fn changed(&mut self, t: usize, row: usize, slot: &str) {
        self.mirror = None;
        let frames = self.tables[t].frames.clone();
        let kb = self.knowledge.kb();
        for (TableSlot { table: ct, slot: decided }, cache) in &mut self.caches {
            let (frame, _) = match frames.iter().find_map(|&f| kb.slot(f, decided).map(|d| (f, d))) {
                Some(found) if *ct == t => found,
                _ => continue,
            };
            let r = self.reads.entry(FrameSlot::new(frame, decided)).or_insert_with(|| reads(kb, frame, decided));
            if decided == slot || r.slots.iter().any(|s| s == slot) {
                cache.mark(row);
            }
        }
        self.changed_others();
    }

    /// Some instance changed: decisions that look at other instances are all stale.
    fn changed_others(&mut self) {
        self.mirror = None;
        let kb = self.knowledge.kb();
        for (TableSlot { table: t, slot: decided }, cache) in &mut self.caches {
            let frame = self.tables[*t].frames.iter().copied().find(|&f| kb.slot(f, decided).is_some());
            let Some(frame) = frame else { continue };
            let r = self.reads.entry(FrameSlot::new(frame, decided)).or_insert_with(|| reads(kb, frame, decided));
            if r.others {
                cache.mark_all();
            }
        }
    }

    /// Forgets every decided value, so that the next reads decide every instance again, as an
    /// engine that keeps nothing between queries would.
    pub fn forget_decisions(&mut self) {
        self.mark_everything();
    }

    fn mark_everything(&mut self) {
        self.mirror = None;
        self.reads.clear();
        for cache in self.caches.values_mut() {
            cache.mark_all();
        }
    }

    /// Checks a value against a slot's range.
    fn check_value(&self, name: &str, slot: &str, decl: &Slot, v: &Value) -> Result<(), LiveError> {
        let single = match (v, decl.multivalued) {
            (Value::List(_), true) => None,
            _ => Some(v),
        };
        let items: Vec<&Value> = match (single, v) {
            (Some(v), _) => vec![v],
            (None, Value::List(items)) => items.iter().collect(),
            _ => unreachable!(),
        };
        for item in items {
            // A reference names a live instance, which the knowledge's own instances need not hold.
            let admitted = match (&decl.range, item) {
                (framescript::kb::Range::Frame(f), Value::Ref(to)) => self
                    .index
                    .get(to)
                    .is_some_and(|&(t, _)| self.tables[t].frames.iter().any(|&g| self.kb().is_a(g, *f))),
                _ => decl.range.admits(self.kb(), item),
            };
            if !admitted {
                return Err(LiveError::OutOfRange {
                    instance: name.to_string(),
                    slot: slot.to_string(),
                    value: item.to_string(),
                    range: decl.range.text(self.kb()),
                    help: decl.help.clone(),
                });
            }
        }
        Ok(())
    }

    /// Creates an instance of the given frames with values; runs the `if_new` daemons.
    pub fn create(&mut self, name: &str, frames: &[&str], values: &[(&str, Value)]) -> Result<(), LiveError> {
        self.create_at(name, frames, values, 0)
    }

    fn create_at(
        &mut self,
        name: &str,
        frames: &[&str],
        values: &[(&str, Value)],
        depth: usize,
    ) -> Result<(), LiveError> {
        if self.index.contains_key(name) {
            return Err(LiveError::NameTaken(name.to_string()));
        }
        let ids = frames.iter().map(|f| self.frame_id(f)).collect::<Result<Vec<_>, _>>()?;
        if ids.is_empty() {
            return Err(LiveError::UnknownFrame("(none given)".into()));
        }
        // Check everything before changing anything.
        let probe = Instance { name: name.into(), frames: ids.clone(), values: Vec::new(), span: Span::default() };
        for (slot, v) in values {
            let (_, decl) = self
                .kb()
                .instance_slot(&probe, slot)
                .ok_or_else(|| LiveError::UnknownSlot { instance: name.to_string(), slot: slot.to_string() })?;
            let decl = decl.clone();
            self.check_value(name, slot, &decl, v)?;
        }
        let (t, row) = self.push(name, ids);
        for (slot, v) in values {
            self.store(t, row, slot, Some(v));
        }
        let with_daemons: Vec<(String, Option<Value>)> = self.tables[t]
            .columns
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>()
            .into_iter()
            .filter(|s| {
                self.declaration(t, s).is_some_and(|(_, d)| d.daemons.iter().any(|(k, _)| *k == DaemonKind::IfNew))
            })
            .map(|s| {
                let v = self.tables[t].get(row, &s);
                (s, v)
            })
            .collect();
        for (slot, v) in with_daemons {
            self.daemons(name, &slot, DaemonKind::IfNew, None, v, depth)?;
        }
        Ok(())
    }

    /// Removes an instance.
    pub fn delete(&mut self, name: &str) -> Result<(), LiveError> {
        let (t, row) = self.locate(name)?;
        self.tables[t].alive[row] = false;
        self.index.remove(name);
        self.touch_all_watches(t, row);
        self.changed_others();
        Ok(())
    }

    /// Adds a value: to the set of a multivalued slot, else as the slot's value (replacing
    /// one already stored, which runs `if_replaced`; otherwise `if_added` runs).
    pub fn put(&mut self, name: &str, slot: &str, value: Value) -> Result<(), LiveError> {
        self.put_at(name, slot, value, 0)
    }

    /// Where a value goes, checked against the range, and what the slot holds now.
    fn checked(&self, name: &str, slot: &str, value: &Value) -> Result<(usize, usize, Slot, Option<Value>), LiveError> {
        let (t, row) = self.locate(name)?;
        let (_, decl) = self.declared(t, name, slot)?;
        self.check_value(name, slot, &decl, value)?;
        let old = self.tables[t].get(row, slot);
        Ok((t, row, decl, old))
    }

    fn put_at(&mut self, name: &str, slot: &str, value: Value, depth: usize) -> Result<(), LiveError> {
        let (t, row, decl, old) = self.checked(name, slot, &value)?;
        if decl.multivalued {
            let mut set = match &old {
                Some(Value::List(items)) => items.clone(),
                _ => Vec::new(),
            };
            let added: Vec<Value> = match value {
                Value::List(items) => items,
                v => vec![v],
            };
            for v in added {
                if !set.contains(&v) {
                    set.push(v.clone());
                    self.store(t, row, slot, Some(&Value::List(set.clone())));
                    self.daemons(name, slot, DaemonKind::IfAdded, None, Some(v), depth)?;
                }
            }
            return Ok(());
        }
        self.store(t, row, slot, Some(&value));
        let kind = if old.is_some() { DaemonKind::IfReplaced } else { DaemonKind::IfAdded };
        self.daemons(name, slot, kind, old, Some(value), depth)
    }

    /// Replaces the slot's value; runs `if_replaced`.
    pub fn replace(&mut self, name: &str, slot: &str, value: Value) -> Result<(), LiveError> {
        self.replace_at(name, slot, value, 0)
    }

    fn replace_at(&mut self, name: &str, slot: &str, value: Value, depth: usize) -> Result<(), LiveError> {
        let (t, row, _, old) = self.checked(name, slot, &value)?;
        self.store(t, row, slot, Some(&value));
        self.daemons(name, slot, DaemonKind::IfReplaced, old, Some(value), depth)
    }

    /// Removes the slot's value (one value of a multivalued slot when given); runs `if_removed`.
    pub fn remove(&mut self, name: &str, slot: &str, value: Option<&Value>) -> Result<(), LiveError> {
        self.remove_at(name, slot, value, 0)
    }

    fn remove_at(&mut self, name: &str, slot: &str, value: Option<&Value>, depth: usize) -> Result<(), LiveError> {
        let (t, row) = self.locate(name)?;
        let (_, decl) = self.declared(t, name, slot)?;
        let old = self.tables[t].get(row, slot);
        let (kept, removed) = match (&old, value, decl.multivalued) {
            (Some(Value::List(items)), Some(v), true) => {
                let kept: Vec<Value> = items.iter().filter(|x| *x != v).cloned().collect();
                let removed = (kept.len() != items.len()).then(|| v.clone());
                (Some(Value::List(kept)).filter(|l| !matches!(l, Value::List(v) if v.is_empty())), removed)
            }
            (Some(v), Some(w), false) if v != w => (Some(v.clone()), None),
            _ => (None, old.clone()),
        };
        if removed.is_none() {
            return Ok(());
        }
        self.store(t, row, slot, kept.as_ref());
        self.daemons(name, slot, DaemonKind::IfRemoved, removed, None, depth)
    }

    /// Runs the daemons of one kind of an instance's slot.
    fn daemons(
        &mut self,
        name: &str,
        slot: &str,
        kind: DaemonKind,
        old: Option<Value>,
        new: Option<Value>,
        depth: usize,
    ) -> Result<(), LiveError> {
        let (t, _) = self.locate(name)?;
        let actions: Vec<Term> = match self.declaration(t, slot) {
            Some((_, decl)) => decl.daemons.iter().filter(|(k, _)| *k == kind).map(|(_, a)| a.clone()).collect(),
            None => return Ok(()),
        };
        if actions.is_empty() {
            return Ok(());
        }
        if depth >= MAX_DAEMON_DEPTH {
            return Err(LiveError::Daemon(format!(
                "daemons set off more than {MAX_DAEMON_DEPTH} other daemons in a row (at `{}` of `{name}`)",
                kind.keyword()
            )));
        }
        let value = |t: &Term| -> Option<Value> {
            Some(match t {
                Term::Atom(n) if n.text == "new_value" => new.clone()?,
                Term::Atom(n) if n.text == "old_value" => old.clone()?,
                Term::Atom(n) if n.text == "this" => Value::Ref(name.to_string()),
                Term::Atom(n) => Value::Atom(n.text.clone()),
                Term::Var(n) => Value::Atom(n.text.clone()),
                Term::Number(x, _) => Value::Number(*x),
                Term::Str(s, _) => Value::Str(s.clone()),
                Term::Compound { functor, args, .. } => Value::Term(
                    functor.text.clone(),
                    args.iter().map(|a| Value::Atom(framescript::format::term(a))).collect(),
                ),
                Term::List(items, _) => {
                    Value::Atom(framescript::format::term(&Term::List(items.clone(), Span::default())))
                }
            })
        };
        for action in actions {
            let (functor, args): (&str, Vec<Term>) = match &action {
                Term::Atom(n) => (n.text.as_str(), Vec::new()),
                Term::Compound { functor, args, .. } => (functor.text.as_str(), args.clone()),
                _ => continue,
            };
            let text = |t: &Term| {
                value(t).map_or("none".to_string(), |v| match v {
                    Value::Str(s) => s,
                    v => v.to_string(),
                })
            };
            // `put(SLOT, V)` acts on this instance, `put(I, SLOT, V)` on instance I.
            let target = |args: &[Term], n: usize| -> (String, Vec<Term>) {
                if args.len() == n + 1 {
                    (text(&args[0]), args[1..].to_vec())
                } else {
                    (name.to_string(), args.to_vec())
                }
            };
            match functor {
                "rdr_frame" => {} // knowledge acquisition starts from a trainer's correction
                "print" => {
                    let line: Vec<String> = args.iter().map(text).collect();
                    self.log.push(line.join(" "));
                }
                "put" | "replace" => {
                    let (who, rest) = target(&args, 2);
                    let (Some(s), Some(v)) = (rest.first().map(text), rest.get(1).and_then(value)) else { continue };
                    if functor == "put" {
                        self.put_at(&who, &s, v, depth + 1)?;
                    } else {
                        self.replace_at(&who, &s, v, depth + 1)?;
                    }
                }
                "remove" => {
                    let (who, rest) = if args.len() == 3 { target(&args, 2) } else { (name.to_string(), args.clone()) };
                    let Some(s) = rest.first().map(text) else { continue };
                    let v = rest.get(1).and_then(value);
                    self.remove_at(&who, &s, v.as_ref(), depth + 1)?;
                }
                "new" => {
                    let Some(frame) = args.first().map(text) else { continue };
                    let fresh =
                        (1..).map(|n| format!("{frame}_{n}")).find(|n| !self.index.contains_key(n)).expect("free");
                    self.create_at(&fresh, &[frame.as_str()], &[], depth + 1)?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// A slot's value: stored, else decided by its rules, else its default.
    pub fn get(&mut self, name: &str, slot: &str) -> Result<Option<Value>, LiveError> {
        let (t, row) = self.locate(name)?;
        let (_, decl) = self.declared(t, name, slot)?;
        if !decl.params.is_empty() {
            return Err(LiveError::Query(format!("`{slot}` is a relation: ask it with its arguments")));
        }
        if decl.rule.is_some() && self.tables[t].get(row, slot).is_none() {
            // That row alone: after a correction, the instance the trainer looks at is
            // decided at once, and the others when they are read.
            self.refresh_rows(t, slot, Some(row))?;
        }
        Ok(self.value_at(t, row, slot))
    }

    /// A slot's value as its decided column holds it now: stored, else decided (when its
    /// column is fresh), else its default.
    fn value_at(&self, t: usize, row: usize, slot: &str) -> Option<Value> {
        self.tables[t].get(row, slot).or_else(|| {
            let (_, decl) = self.declaration(t, slot)?;
            match &decl.rule {
                Some(_) => self.caches.get(&TableSlot::new(t, slot)).and_then(|c| c.values[row].clone()),
                None => decl.default.clone(),
            }
        })
    }

    /// The live instance (table, row) that a row's references `via` lead to, one after another.
    fn follow(&self, t: usize, row: usize, via: &[String]) -> Option<(usize, usize)> {
        via.iter().try_fold((t, row), |(t, row), r| match self.tables[t].get(row, r) {
            Some(Value::Ref(name)) => self.index.get(&name).copied(),
            _ => None,
        })
    }

    /// The values stored in a live instance, slot by slot: what was put there, never what
    /// its rules decide.
    pub fn stored(&self, name: &str) -> Result<Vec<(String, Value)>, LiveError> {
        let (t, row) = self.locate(name)?;
        Ok(self.tables[t].values(row))
    }

    /// Decides a slot for every live instance of a frame: (instance, value) in creation order.
    pub fn decide(&mut self, frame: &str, slot: &str) -> Result<Vec<(String, Option<Value>)>, LiveError> {
        let mut out: Vec<(u64, String, Option<Value>)> = Vec::new();
        self.decide_each(frame, slot, |seq, name, v| out.push((seq, name.to_string(), v.cloned())))?;
        out.sort_by_key(|(seq, _, _)| *seq);
        Ok(out.into_iter().map(|(_, n, v)| (n, v)).collect())
    }

    /// Decides a slot for every live instance of a frame and shows each its value, with the
    /// instance's creation number, without copying either: for callers that look at every
    /// instance each step and keep few.
    pub fn decide_each(
        &mut self,
        frame: &str,
        slot: &str,
        visit: impl FnMut(u64, &str, Option<&Value>),
    ) -> Result<(), LiveError> {
        self.show_decided(frame, slot, false, visit)
    }

    /// Decides a slot for the live instances of a frame, as [`LiveKb::decide_each`] does, but
    /// shows only the instances whose value changed since the last call for the same frame and
    /// slot (the first call shows every instance with a value): new instances, values stored
    /// or removed, and decided values that came out otherwise. A deleted instance is shown
    /// once, with no value. The work is in proportion to the rows decided again and stored.
    pub fn decide_changed(
        &mut self,
        frame: &str,
        slot: &str,
        visit: impl FnMut(u64, &str, Option<&Value>),
    ) -> Result<(), LiveError> {
        self.show_decided(frame, slot, true, visit)
    }

    /// Shows each live instance of `frame` its value of `slot` (stored, else decided, else
    /// the default), or `only_changed` those whose value changed since this was last asked.
    fn show_decided(
        &mut self,
        frame: &str,
        slot: &str,
        only_changed: bool,
        mut visit: impl FnMut(u64, &str, Option<&Value>),
    ) -> Result<(), LiveError> {
        let f = self.frame_id(frame)?;
        let kb = self.knowledge.kb();
        let tables: Vec<usize> =
            (0..self.tables.len()).filter(|&t| self.tables[t].frames.iter().any(|&g| kb.is_a(g, f))).collect();
        for t in tables {
            let (_, decl) = self.declared(t, frame, slot)?;
            let key = TableSlot::new(t, slot);
            if only_changed && !self.watches.contains_key(&key) {
                let rows = (0..self.tables[t].len()).collect();
                self.watches.insert(key.clone(), Watch { seen: Vec::new(), rows });
            }
            if decl.rule.is_some() && decl.params.is_empty() {
                self.refresh(t, slot)?;
            }
            let decided = if decl.rule.is_some() { self.caches.get(&key) } else { None };
            let table = &self.tables[t];
            let column = table.column(slot).map(|c| &table.columns[c]);
            let value = |row: usize| match (column.and_then(|c| c.get(row)), decided) {
                _ if !table.alive[row] => None,
                (Some(v), _) => Some(std::borrow::Cow::Owned(v)),
                (None, Some(cache)) => cache.values[row].as_ref().map(std::borrow::Cow::Borrowed),
                (None, None) => decl.default.as_ref().map(std::borrow::Cow::Borrowed),
            };
            if !only_changed {
                for row in (0..table.len()).filter(|&r| table.alive[r]) {
                    visit(table.seq[row], &table.names[row], value(row).as_deref());
                }
                continue;
            }
            let watch = self.watches.get_mut(&key).expect("made above");
            let mut rows = std::mem::take(&mut watch.rows);
            rows.sort_unstable();
            rows.dedup();
            watch.seen.resize(table.len(), None);
            for row in rows {
                let now = value(row);
                if watch.seen[row].as_ref() != now.as_deref() {
                    watch.seen[row] = now.as_deref().cloned();
                    visit(table.seq[row], &table.names[row], now.as_deref());
                }
            }
        }
        Ok(())
    }

    /// The live instances of a frame (its descendants' included), in creation order.
    pub fn instances_of(&self, frame: &str) -> Result<Vec<String>, LiveError> {
        let f = self.frame_id(frame)?;
        let kb = self.kb();
        let mut out: Vec<(u64, String)> = Vec::new();
        for table in self.tables.iter().filter(|t| t.frames.iter().any(|&g| kb.is_a(g, f))) {
            for row in (0..table.len()).filter(|&r| table.alive[r]) {
                out.push((table.seq[row], table.names[row].clone()));
            }
        }
        out.sort();
        Ok(out.into_iter().map(|(_, n)| n).collect())
    }

    /// Whether some live instance of a frame satisfies a test of its values; the first found.
    pub fn exists(&self, frame: &str, test: impl Fn(&[(String, Value)]) -> bool) -> Result<Option<String>, LiveError> {
        for name in self.instances_of(frame)? {
            let (t, row) = self.index[&name];
            if test(&self.tables[t].values(row)) {
                return Ok(Some(name));
            }
        }
        Ok(None)
    }

    /// The knowledge with the live instances in it, for the interpreter.
    fn mirror(&mut self) -> &Knowledge {
        if self.mirror.is_none() {
            let mut rows: Vec<(u64, Instance)> = Vec::new();
            for table in &self.tables {
                for row in (0..table.len()).filter(|&r| table.alive[r]) {
                    let instance = Instance {
                        name: table.names[row].clone(),
                        frames: table.frames.clone(),
                        values: table.values(row),
                        span: Span::default(),
                    };
                    rows.push((table.seq[row], instance));
                }
            }
            rows.sort_by_key(|(s, _)| *s);
            self.mirror = Some(self.knowledge.with_instances(rows.into_iter().map(|(_, i)| i).collect()));
        }
        self.mirror.as_ref().expect("built above")
    }

    fn argument(&mut self, a: &str) -> Result<Value, LiveError> {
        let m = self.mirror();
        Interpreter::new(m.kb()).argument(a).map_err(|e| LiveError::Query(e.to_string()))
    }

    /// Asks a slot with arguments (a relation such as the goal order), by the interpreter.
    pub fn ask(&mut self, name: &str, slot: &str, args: &[&str]) -> Result<Option<Value>, LiveError> {
        let args = args.iter().map(|a| self.argument(a)).collect::<Result<Vec<_>, _>>()?;
        let m = self.mirror();
        let this = m.kb().instance(name).ok_or_else(|| LiveError::UnknownInstance(name.to_string()))?;
        let interp = Interpreter::new(m.kb());
        let value = interp.query_value(this, slot, &args).map_err(|e| LiveError::Query(e.to_string()))?;
        Ok(value.map(Cow::into_owned))
    }

    /// Why a slot has its value: the rules tried, the rule that fired, its cornerstone case.
    pub fn explain(&mut self, name: &str, slot: &str, args: &[&str]) -> Result<Explanation, LiveError> {
        let args = args.iter().map(|a| self.argument(a)).collect::<Result<Vec<_>, _>>()?;
        let m = self.mirror();
        let this = m.kb().instance(name).ok_or_else(|| LiveError::UnknownInstance(name.to_string()))?;
        explain(m.kb(), this, slot, &args).map_err(|e| LiveError::Query(e.to_string()))
    }

    /// Starts a correction of a live instance's slot: the proposal the trainer picks from.
    pub fn correct(&mut self, name: &str, slot: &str, args: &[&str], new: Value) -> Result<Proposal, AcquireError> {
        let args = args
            .iter()
            .map(|a| self.argument(a).map_err(|e| AcquireError::UnknownSlot(e.to_string())))
            .collect::<Result<Vec<_>, _>>()?;
        let m = self.mirror();
        let instance = m
            .kb()
            .instance(name)
            .cloned()
            .ok_or_else(|| AcquireError::UnknownSlot(format!("no live instance `{name}`")))?;
        m.propose(Target { instance, slot: slot.to_string(), args }, new)
    }

    /// Builds the new rule from picked differences (step 3 to 5); nothing changes until
    /// [`LiveKb::commit`].
    pub fn apply(&mut self, proposal: &Proposal, picks: &[usize], case: Option<&str>) -> Result<Update, AcquireError> {
        proposal.apply(self.mirror(), picks, case)
    }

    /// Keeps an update: the knowledge changes, the slot's function alone is rebuilt, and every
    /// decided column is stale. The next read uses the new rule.
    pub fn commit(&mut self, update: Update) -> Result<(), LiveError> {
        if let Some(store) = &mut self.store {
            // Journaled first: once kept, a crash cannot lose it.
            store.record(&update.edit).map_err(|e| LiveError::Journal(e.to_string()))?;
        }
        let slot = update.edit.slot.clone();
        let replaced = std::mem::replace(&mut self.knowledge, update.knowledge);
        let keys: Vec<FrameSlot> = self.deciders.by_slot.keys().filter(|k| k.slot == slot).cloned().collect();
        for key in keys {
            // A new rule serves at once, walked, while its code is built behind it.
            let building = if self.optimise_in_background { Building::Behind } else { Building::Quick };
            let d = decider(self.knowledge.kb(), key.frame, &key.slot, self.backend == Backend::Jit, building);
            if let Some(old) = self.deciders.by_slot.insert(key, d) {
                free_behind(old);
            }
        }
        // Other slots keep their functions: they read this slot's column, not its rules.
        // The world is the same: the interpreter's view keeps its instances.
        let old_mirror = self.mirror.take();
        let mirror = old_mirror.as_ref().map(|m| self.knowledge.in_world_of(m));
        self.mark_everything();
        self.mirror = mirror;
        free_behind((replaced, old_mirror));
        Ok(())
    }

    /// Decides the stale rows of one decided column, after the columns it reads.
    fn refresh(&mut self, t: usize, slot: &str) -> Result<(), LiveError> {
        self.refresh_rows(t, slot, None)
    }

    /// Decides the stale rows of one decided column, or only `only` of them if it is stale.
    fn refresh_rows(&mut self, t: usize, slot: &str, only: Option<usize>) -> Result<(), LiveError> {
        let key = TableSlot::new(t, slot);
        let rows = self.tables[t].len();
        let cache = self.caches.entry(key.clone()).or_insert_with(|| Cache::new(rows));
        if !cache.stale || only.is_some_and(|r| !cache.dirty[r]) {
            return Ok(());
        }
        let Some((frame, decl)) = self.declaration(t, slot) else { return Ok(()) };
        let cache_values = decl.cache;
        let dkey = FrameSlot::new(frame, slot);
        if !self.deciders.by_slot.contains_key(&dkey) {
            let building = if self.optimise_in_background { Building::QuickThenOptimised } else { Building::Quick };
            let d = decider(self.knowledge.kb(), frame, slot, self.backend == Backend::Jit, building);
            self.deciders.by_slot.insert(dkey.clone(), d);
        }
        // Taken out while deciding, so that the columns it reads can be refreshed first.
        let mut d = self.deciders.by_slot.remove(&dkey).expect("inserted above");
        let dirty: Vec<usize> = match only {
            Some(r) => vec![r],
            None => {
                let c = &self.caches[&key];
                (0..c.dirty.len()).filter(|&r| c.dirty[r] && self.tables[t].alive[r]).collect()
            }
        };
        if dirty.is_empty() {
            // Rows read one at a time since it was marked: nothing is left to decide.
            let cache = self.caches.get_mut(&key).expect("made above");
            cache.dirty.iter_mut().for_each(|d| *d = false);
            cache.stale = false;
            return Ok(());
        }
        let result = self.refresh_with(t, slot, &dirty, &mut d);
        self.deciders.by_slot.insert(dkey, d);
        let values = result?;
        debug_assert_eq!(dirty.len(), values.len());
        if let Some(w) = self.watches.get_mut(&key) {
            w.rows.extend_from_slice(&dirty);
        }
        let cache = self.caches.get_mut(&key).expect("made above");
        for (&r, v) in dirty.iter().zip(values) {
            cache.values[r] = v;
        }
        match only {
            // The column stays stale: the next read of every row finds what is left, so
            // that reading rows one by one costs no scan each.
            Some(r) => cache.dirty[r] = false,
            None => {
                cache.dirty.iter_mut().for_each(|d| *d = false);
                cache.stale = false;
            }
        }
        self.decided += dirty.len();
        if cache_values {
            // `cache true`: a decided value is stored, and stays.
            for r in dirty {
                if let Some(v) = self.caches[&key].values[r].clone() {
                    if self.tables[t].get(r, slot).is_none() {
                        if let Some(c) = self.tables[t].column(slot) {
                            self.tables[t].columns[c].set(r, Some(&v));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The values of (t, slot) at some rows, in their order.
    fn refresh_with(
        &mut self,
        t: usize,
        slot: &str,
        rows: &[usize],
        d: &mut Decider,
    ) -> Result<Vec<Option<Value>>, LiveError> {
        match d {
            Decider::Interpreted(_) => {
                let names: Vec<String> = rows.iter().map(|&r| self.tables[t].names[r].clone()).collect();
                let m = self.mirror();
                let interp = Interpreter::new(m.kb());
                Ok(names
                    .iter()
                    .map(|n| {
                        let i = m.kb().instance(n).expect("the mirror holds every live instance");
                        interp.query_value(i, slot, &[]).ok().flatten().map(Cow::into_owned)
                    })
                    .collect())
            }
            Decider::Native(n) => {
                n.poll(false);
                let decided_inputs: Vec<String> =
                    n.decision.inputs.iter().filter(|i| i.decided).map(|i| i.slot.clone()).collect();
                for s in &decided_inputs {
                    self.refresh(t, s)?;
                }
                // A slot of other instances is decided first where the rows' references lead.
                for input in &n.decision.inputs {
                    let Source::Of { via } = &input.source else { continue };
                    let mut reached: Vec<usize> =
                        rows.iter().filter_map(|&r| self.follow(t, r, via)).map(|(to, _)| to).collect();
                    reached.sort_unstable();
                    reached.dedup();
                    for to in reached {
                        if self.declaration(to, &input.slot).is_some_and(|(_, d)| d.rule.is_some()) {
                            self.refresh(to, &input.slot)?;
                        }
                    }
                }
                let mut found = Vec::new();
                for k in 0..n.decision.witnesses.len() {
                    found.push(self.witness(n, k)?);
                }
                let column = |input: &framescript::ir::Input, rows: &[usize]| self.gather(t, rows, input);
                decide_native(n, rows, column, &found).map_err(|e| LiveError::Jit(e.to_string()))
            }
        }
    }

    /// An input column over some rows: the stored codes or numbers copied as they are, and
    /// where none is stored the decided value or the default.
    fn gather(&self, t: usize, rows: &[usize], input: &framescript::ir::Input) -> Column {
        if let Source::Of { via } = &input.source {
            let at = |r: usize| self.follow(t, r, via).and_then(|(to, row)| self.value_at(to, row, &input.slot));
            return input_column(&input.kind, rows, at);
        }
        let table = &self.tables[t];
        let stored = table.column(input.slot.as_str()).map(|c| &table.columns[c]);
        let fill = |r: usize| -> Option<Value> {
            if input.decided {
                self.caches.get(&TableSlot::new(t, &input.slot)).and_then(|c| c.values[r].clone())
            } else {
                input.default.clone()
            }
        };
        match (stored.map(|c| (&c.kind, &c.data)), &input.kind) {
            (Some((Kind::Codes(values), Data::Native(Column::Codes(codes)))), ColumnKind::Code(wanted))
                if values == wanted =>
            {
                let default = input_column(&input.kind, &[0], |_| input.default.clone());
                let default = match default {
                    Column::Codes(c) => c[0],
                    Column::Numbers(_) => MISSING,
                };
                Column::Codes(
                    rows.iter()
                        .map(|&r| match codes[r] {
                            MISSING if input.decided => match input_column(&input.kind, &[r], fill) {
                                Column::Codes(c) => c[0],
                                Column::Numbers(_) => MISSING,
                            },
                            MISSING => default,
                            c => c,
                        })
                        .collect(),
                )
            }
            (Some((Kind::Numbers, Data::Native(Column::Numbers(xs)))), ColumnKind::Number) => {
                let default = match &input.default {
                    Some(Value::Number(x)) => *x,
                    _ => f64::NAN,
                };
                let decided = input.decided.then(|| self.caches.get(&TableSlot::new(t, &input.slot))).flatten();
                let fill = |r: usize| match decided.and_then(|c| c.values[r].as_ref()) {
                    Some(Value::Number(x)) => *x,
                    _ => default,
                };
                Column::Numbers(rows.iter().map(|&r| if xs[r].is_nan() { fill(r) } else { xs[r] }).collect())
            }
            _ => input_column(&input.kind, rows, |r| self.read_input(t, r, input)),
        }
    }

    /// What a decision reads for an input of `this`: stored, else decided, else the default.
    fn read_input(&self, t: usize, row: usize, input: &framescript::ir::Input) -> Option<Value> {
        self.tables[t].get(row, &input.slot).or_else(|| {
            if input.decided {
                self.caches.get(&TableSlot::new(t, &input.slot)).and_then(|c| c.values[row].clone())
            } else {
                input.default.clone()
            }
        })
    }

    /// The first live instance (in creation order) that `exists` number `k` finds.
    fn witness(&mut self, n: &decide::Native, k: usize) -> Result<Option<String>, LiveError> {
        let w = &n.decision.witnesses[k];
        let kb = self.knowledge.kb();
        let tables: Vec<usize> =
            (0..self.tables.len()).filter(|&t| self.tables[t].frames.iter().any(|&g| kb.is_a(g, w.frame))).collect();
        let decided: Vec<String> = w.test.inputs.iter().filter(|i| i.decided).map(|i| i.slot.clone()).collect();
        let mut best: Option<(u64, String)> = None;
        for t in tables {
            for s in &decided {
                self.refresh(t, s)?;
            }
            let table = &self.tables[t];
            let rows: Vec<usize> = (0..table.len()).filter(|&r| table.alive[r]).collect();
            let column = |input: &framescript::ir::Input, rows: &[usize]| self.gather(t, rows, input);
            let pass = witness_rows(n, k, &rows, column).map_err(|e| LiveError::Jit(e.to_string()))?;
            if let Some(i) = pass.iter().position(|&p| p) {
                let seq = table.seq[rows[i]];
                if best.as_ref().is_none_or(|(s, _)| seq < *s) {
                    best = Some((seq, table.names[rows[i]].clone()));
                }
            }
        }
        Ok(best.map(|(_, name)| name))
    }
}
