//! The reference interpreter (`docs/language.md`, "Rules"): reads a slot of an instance — its stored value,
//! else what its `if_needed` rules decide, else its `default` — and explains the answer. The
//! rules of a chain are tried in a loop, so else chains of any length cost no stack; only except
//! chains recurse, and the layout rule bounds their depth. One evaluator serves both the
//! explained reads, which record every rule tried, and the reads that want the value only,
//! which record nothing and copy no value they can borrow.

use crate::kb::{Chain, Concl, Cond, FrameId, Instance, KnowledgeBase, Operand, RuleSet, Value};
use crate::syntax::ast::CmpOp;
use serde::Serialize;
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashMap;

/// One rule whose condition was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Step {
    /// Index into [`RuleSet::rules`].
    pub rule: usize,
    pub held: bool,
}

/// How a decision was reached, for explanations and knowledge acquisition.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    /// Every rule tried, in order.
    pub tried: Vec<Step>,
    /// The rule that gave the answer.
    pub fired: Option<usize>,
    /// The cornerstone case of the rule that fired (its `because`, when that is an atom).
    pub cornerstone: Option<String>,
}

impl Trace {
    /// The last rule evaluated and whether its condition held.
    pub fn last(&self) -> Option<Step> {
        self.tried.last().copied()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// Stored in the instance.
    Stored,
    /// Decided by the slot's `if_needed` rules.
    Rule,
    /// The slot's `default`.
    Default,
    /// Nothing gave a value.
    Missing,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decision {
    pub value: Option<Value>,
    pub source: Source,
    /// Present when the slot has rules and nothing was stored.
    pub trace: Option<Trace>,
}

/// Errors of a query, before any rule runs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QueryError {
    #[error("`{}` has no slot `{slot}`", .frames.join(", "))]
    UnknownSlot { slot: String, frames: Vec<String> },
    #[error("slot `{slot}` takes {expected} argument(s), {given} given")]
    WrongArguments { slot: String, expected: usize, given: usize },
    #[error("`{0}` is neither an instance nor a frame")]
    UnknownArgument(String),
}

pub struct Interpreter<'kb> {
    kb: &'kb KnowledgeBase,
    /// Values of `cache true` slots once decided, by (instance, slot).
    cache: RefCell<HashMap<(String, String), Option<Value>>>,
}

impl<'kb> Interpreter<'kb> {
    pub fn new(kb: &'kb KnowledgeBase) -> Interpreter<'kb> {
        Interpreter { kb, cache: RefCell::new(HashMap::new()) }
    }

    /// Turns the name of an instance or frame into an argument of a relation slot.
    pub fn argument(&self, name: &str) -> Result<Value, QueryError> {
        if self.kb.instance(name).is_some() {
            Ok(Value::Ref(name.to_string()))
        } else if self.kb.frame(name).is_some() {
            Ok(Value::Frame(name.to_string()))
        } else {
            Err(QueryError::UnknownArgument(name.to_string()))
        }
    }

    /// Reads a slot of an instance, with arguments for a relation slot, and explains it.
    pub fn query(&self, this: &Instance, slot: &str, args: &[Value]) -> Result<Decision, QueryError> {
        self.check_query(this, slot, args)?;
        Ok(self.read(this, slot, args))
    }

    /// The errors of a query: a slot the instance does not have, or the wrong number of arguments.
    fn check_query(&self, this: &Instance, slot: &str, args: &[Value]) -> Result<(), QueryError> {
        let Some((_, decl)) = self.kb.instance_slot(this, slot) else {
            return Err(QueryError::UnknownSlot {
                slot: slot.to_string(),
                frames: this.frames.iter().map(|&f| self.kb.frames[f].name.clone()).collect(),
            });
        };
        if decl.params.len() != args.len() {
            return Err(QueryError::WrongArguments {
                slot: slot.to_string(),
                expected: decl.params.len(),
                given: args.len(),
            });
        }
        Ok(())
    }

    /// The value of a slot, as a condition reads it.
    pub fn value(&self, this: &Instance, slot: &str) -> Option<Value> {
        self.read_untraced(this, slot, &[]).map(Cow::into_owned)
    }

    /// Reads a slot as [`Interpreter::query`] does, without the trace: for every caller that
    /// wants the value only. The value is borrowed where it is stored or a rule's constant.
    pub fn query_value<'a>(
        &'a self,
        this: &'a Instance,
        slot: &str,
        args: &[Value],
    ) -> Result<Option<Cow<'a, Value>>, QueryError> {
        self.check_query(this, slot, args)?;
        Ok(self.read_untraced(this, slot, args))
    }

    /// A slot's value with its source and, where rules were run, their trace. The asked slot
    /// is always decided afresh, to be explained; a `cache true` slot keeps what it decided.
    fn read(&self, this: &Instance, slot: &str, args: &[Value]) -> Decision {
        if let Some(v) = this.value(slot) {
            return Decision { value: Some(v.clone()), source: Source::Stored, trace: None };
        }
        let Some((_, decl)) = self.kb.instance_slot(this, slot) else {
            return Decision { value: None, source: Source::Missing, trace: None };
        };
        let mut trace = None;
        if let Some(rules) = &decl.rule {
            let (value, t) = self.decide(rules, this, args);
            if decl.cache && args.is_empty() {
                self.cache.borrow_mut().insert((this.name.clone(), slot.to_string()), value.clone());
            }
            if value.is_some() {
                return Decision { value, source: Source::Rule, trace: Some(t) };
            }
            trace = Some(t);
        }
        self.fallback(decl.default.clone(), trace)
    }

    /// What [`Interpreter::read`] gives as the value, with no trace and nothing copied that
    /// can be borrowed; a `cache true` slot is looked up and kept as there.
    fn read_untraced<'a>(&'a self, this: &'a Instance, slot: &str, args: &[Value]) -> Option<Cow<'a, Value>> {
        if let Some(v) = this.value(slot) {
            return Some(Cow::Borrowed(v));
        }
        let (_, decl) = self.kb.instance_slot(this, slot)?;
        let default = || decl.default.as_ref().map(Cow::Borrowed);
        let Some(rules) = &decl.rule else { return default() };
        if !(decl.cache && args.is_empty()) {
            return self.run(rules, this, args, ()).0.or_else(default);
        }
        let key = (this.name.clone(), slot.to_string());
        if let Some(v) = self.cache.borrow().get(&key) {
            return v.clone().map(Cow::Owned).or_else(default);
        }
        let value = self.run(rules, this, args, ()).0.map(Cow::into_owned);
        self.cache.borrow_mut().insert(key, value.clone());
        value.map(Cow::Owned).or_else(default)
    }

    fn fallback(&self, default: Option<Value>, trace: Option<Trace>) -> Decision {
        match default {
            Some(v) => Decision { value: Some(v), source: Source::Default, trace },
            None => Decision { value: None, source: Source::Missing, trace },
        }
    }

    /// Runs a rule set for one instance: the conclusion (or nothing) and its trace.
    pub fn decide(&self, rules: &RuleSet, this: &Instance, args: &[Value]) -> (Option<Value>, Trace) {
        let (value, mut trace) = self.run(rules, this, args, Trace::default());
        trace.cornerstone = trace.fired.and_then(|r| rules.rules[r].cornerstone.clone());
        (value.map(Cow::into_owned), trace)
    }

    /// Runs a rule set for one instance, telling `record` each rule tried and the one fired.
    fn run<'a, R: Record>(
        &'a self,
        rules: &'a RuleSet,
        this: &'a Instance,
        args: &[Value],
        record: R,
    ) -> (Option<Cow<'a, Value>>, R) {
        let mut env: Vec<Option<Value>> = vec![None; rules.vars];
        for (slot, a) in env.iter_mut().zip(args) {
            *slot = Some(a.clone());
        }
        let mut run = Run { interp: self, this, env, record };
        let value = run.chain(&rules.chain);
        (value, run.record)
    }
}

/// What a run keeps of the rules it tries: a [`Trace`] for explanations, nothing (`()`) when
/// only the value is wanted, so that the same evaluator serves both at no cost to the second.
trait Record {
    fn tried(&mut self, rule: usize, held: bool);
    fn fired(&mut self, rule: usize);
}

impl Record for Trace {
    fn tried(&mut self, rule: usize, held: bool) {
        self.tried.push(Step { rule, held });
    }

    fn fired(&mut self, rule: usize) {
        self.fired = Some(rule);
    }
}

impl Record for () {
    fn tried(&mut self, _: usize, _: bool) {}

    fn fired(&mut self, _: usize) {}
}

struct Run<'a, 'kb, R> {
    interp: &'a Interpreter<'kb>,
    this: &'a Instance,
    env: Vec<Option<Value>>,
    record: R,
}

impl<'a, R: Record> Run<'a, '_, R> {
    fn kb(&self) -> &'a KnowledgeBase {
        self.interp.kb
    }

    fn chain(&mut self, chain: &'a Chain) -> Option<Cow<'a, Value>> {
        for rule in &chain.rules {
            let held = self.cond(&rule.cond);
            self.record.tried(rule.id, held);
            if !held {
                continue;
            }
            if let Some(except) = &rule.except {
                if let Some(v) = self.chain(except) {
                    return Some(v);
                }
            }
            self.record.fired(rule.id);
            return self.conclusion(&rule.concl);
        }
        None
    }

    fn conclusion(&self, c: &'a Concl) -> Option<Cow<'a, Value>> {
        match c {
            Concl::Value(v) => Some(Cow::Borrowed(v)),
            Concl::Var(id) => self.env.get(*id).cloned().flatten().map(Cow::Owned),
            Concl::Term(f, args) => {
                let args: Option<Vec<Value>> = args.iter().map(|a| self.conclusion(a).map(Cow::into_owned)).collect();
                Some(Cow::Owned(Value::Term(f.clone(), args?)))
            }
        }
    }

    fn instance_of(&self, v: &Value) -> Option<&'a Instance> {
        match v {
            Value::Ref(name) => self.kb().instance(name),
            _ => None,
        }
    }

    fn operand(&self, o: &'a Operand) -> Option<Cow<'a, Value>> {
        match o {
            Operand::This(slot) => self.interp.read_untraced(self.this, slot, &[]),
            Operand::SlotOf(inner, slot) => {
                let target = self.operand(inner)?;
                let instance = self.instance_of(&target)?;
                self.interp.read_untraced(instance, slot, &[])
            }
            Operand::Var(id) => self.env.get(*id).cloned().flatten().map(Cow::Owned),
            Operand::Const(v) => Some(Cow::Borrowed(v)),
        }
    }

    fn is_a(&self, v: &Value, frame: FrameId) -> bool {
        match v {
            Value::Ref(_) => self.instance_of(v).is_some_and(|i| self.kb().instance_is_a(i, frame)),
            Value::Frame(name) => self.kb().frame(name).is_some_and(|f| self.kb().is_a(f, frame)),
            _ => false,
        }
    }

    fn cond(&mut self, c: &'a Cond) -> bool {
        match c {
            Cond::True => true,
            Cond::False => false,
            Cond::And(cs) => cs.iter().all(|c| self.cond(c)),
            Cond::Or(cs) => cs.iter().any(|c| self.cond(c)),
            Cond::Not(c) => !self.cond(c),
            Cond::Cmp(l, op, r) => match (self.operand(l), self.operand(r)) {
                (Some(a), Some(b)) => a.compare(*op, &b),
                _ => false,
            },
            Cond::InList(o, values) => self.operand(o).is_some_and(|v| values.iter().any(|x| v.compare(CmpOp::Eq, x))),
            Cond::InInterval(o, lo, hi) => {
                let within = |v: &Value| matches!(v, Value::Number(n) if n >= lo && n <= hi);
                match self.operand(o).as_deref() {
                    Some(Value::List(vs)) => vs.iter().any(within),
                    Some(v) => within(v),
                    None => false,
                }
            }
            Cond::IsA(var, frame) => self.env.get(*var).and_then(Option::as_ref).is_some_and(|v| self.is_a(v, *frame)),
            Cond::Exists(frame, var, body) => {
                let kb = self.kb();
                for instance in kb.instances.iter() {
                    if !kb.instance_is_a(instance, *frame) {
                        continue;
                    }
                    self.env[*var] = Some(Value::Ref(instance.name.clone()));
                    if body.as_ref().is_none_or(|b| self.cond(b)) {
                        return true;
                    }
                }
                self.env[*var] = None;
                false
            }
        }
    }
}
