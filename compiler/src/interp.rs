//! The reference interpreter (`docs/language.md`, "Rules"): reads a slot of an instance — its stored value,
//! else what its `if_needed` rules decide, else its `default` — and explains the answer. The
//! rules of a chain are tried in a loop, so else chains of any length cost no stack; only except
//! chains recurse, and the layout rule bounds their depth.

use crate::kb::{Chain, Concl, Cond, FrameId, Instance, KnowledgeBase, Operand, RuleSet, Value};
use crate::syntax::ast::CmpOp;
use serde::Serialize;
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
        Ok(self.read(this, slot, args, true))
    }

    /// The value of a slot, as a condition reads it.
    pub fn value(&self, this: &Instance, slot: &str) -> Option<Value> {
        self.read(this, slot, &[], false).value
    }

    fn read(&self, this: &Instance, slot: &str, args: &[Value], explain: bool) -> Decision {
        if let Some(v) = this.value(slot) {
            return Decision { value: Some(v.clone()), source: Source::Stored, trace: None };
        }
        let Some((_, decl)) = self.kb.instance_slot(this, slot) else {
            return Decision { value: None, source: Source::Missing, trace: None };
        };
        let mut trace = None;
        if let Some(rules) = &decl.rule {
            let key = (this.name.clone(), slot.to_string());
            let cached = decl.cache && args.is_empty() && !explain;
            if cached {
                if let Some(v) = self.cache.borrow().get(&key) {
                    return match v {
                        Some(v) => Decision { value: Some(v.clone()), source: Source::Rule, trace: None },
                        None => self.fallback(decl.default.clone(), None),
                    };
                }
            }
            let (value, t) = self.decide(rules, this, args);
            if decl.cache && args.is_empty() {
                self.cache.borrow_mut().insert(key, value.clone());
            }
            if value.is_some() {
                return Decision { value, source: Source::Rule, trace: Some(t) };
            }
            trace = Some(t);
        }
        self.fallback(decl.default.clone(), trace)
    }

    fn fallback(&self, default: Option<Value>, trace: Option<Trace>) -> Decision {
        match default {
            Some(v) => Decision { value: Some(v), source: Source::Default, trace },
            None => Decision { value: None, source: Source::Missing, trace },
        }
    }

    /// Runs a rule set for one instance: the conclusion (or nothing) and its trace.
    pub fn decide(&self, rules: &RuleSet, this: &Instance, args: &[Value]) -> (Option<Value>, Trace) {
        let mut env: Vec<Option<Value>> = vec![None; rules.vars];
        for (i, a) in args.iter().enumerate() {
            if i < env.len() {
                env[i] = Some(a.clone());
            }
        }
        let mut run = Run { interp: self, this, env, trace: Trace::default() };
        let value = run.chain(&rules.chain);
        let mut trace = run.trace;
        trace.cornerstone = trace.fired.and_then(|r| rules.rules[r].cornerstone.clone());
        (value, trace)
    }
}

struct Run<'i, 'kb> {
    interp: &'i Interpreter<'kb>,
    this: &'i Instance,
    env: Vec<Option<Value>>,
    trace: Trace,
}

impl Run<'_, '_> {
    fn kb(&self) -> &KnowledgeBase {
        self.interp.kb
    }

    fn chain(&mut self, chain: &Chain) -> Option<Value> {
        for rule in &chain.rules {
            let held = self.cond(&rule.cond);
            self.trace.tried.push(crate::interp::Step { rule: rule.id, held });
            if !held {
                continue;
            }
            if let Some(except) = &rule.except {
                if let Some(v) = self.chain(except) {
                    return Some(v);
                }
            }
            self.trace.fired = Some(rule.id);
            return self.conclusion(&rule.concl);
        }
        None
    }

    fn conclusion(&self, c: &Concl) -> Option<Value> {
        match c {
            Concl::Value(v) => Some(v.clone()),
            Concl::Var(id) => self.env.get(*id).cloned().flatten(),
            Concl::Term(f, args) => {
                let args: Option<Vec<Value>> = args.iter().map(|a| self.conclusion(a)).collect();
                Some(Value::Term(f.clone(), args?))
            }
        }
    }

    fn instance_of(&self, v: &Value) -> Option<&Instance> {
        match v {
            Value::Ref(name) => self.kb().instance(name),
            _ => None,
        }
    }

    fn operand(&self, o: &Operand) -> Option<Value> {
        match o {
            Operand::This(slot) => self.interp.value(self.this, slot),
            Operand::SlotOf(inner, slot) => {
                let target = self.operand(inner)?;
                let instance = self.instance_of(&target)?;
                self.interp.value(instance, slot)
            }
            Operand::Var(id) => self.env.get(*id).cloned().flatten(),
            Operand::Const(v) => Some(v.clone()),
        }
    }

    fn is_a(&self, v: &Value, frame: FrameId) -> bool {
        match v {
            Value::Ref(_) => self.instance_of(v).is_some_and(|i| self.kb().instance_is_a(i, frame)),
            Value::Frame(name) => self.kb().frame(name).is_some_and(|f| self.kb().is_a(f, frame)),
            _ => false,
        }
    }

    fn cond(&mut self, c: &Cond) -> bool {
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
                match self.operand(o) {
                    Some(Value::List(vs)) => vs.iter().any(within),
                    Some(v) => within(&v),
                    None => false,
                }
            }
            Cond::IsA(var, frame) => self.env.get(*var).cloned().flatten().is_some_and(|v| self.is_a(&v, *frame)),
            Cond::Exists(frame, var, body) => {
                let kb = self.interp.kb;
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
