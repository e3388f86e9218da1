//! The yardstick of the interpreter's speed: a plain tree-walking interpreter, a match over
//! the checked rule tree that keeps no trace, caches nothing and copies no value it can
//! borrow. It is written apart from the reference interpreter, on purpose, so that the
//! `decisions` benchmark measures what the reference interpreter's value-only path costs over
//! the least an interpreter of the rule tree must do; it gives the same answers (its test
//! checks that), but nothing outside the benchmarks uses it.

use framescript::kb::{Chain, Concl, Cond, FrameId, Instance, KnowledgeBase, Operand, Value};
use framescript::syntax::ast::CmpOp;
use std::borrow::Cow;

/// A slot of an instance: its stored value, else what its rules conclude, else its default.
pub fn value<'a>(kb: &'a KnowledgeBase, this: &'a Instance, slot: &str, args: &[Value]) -> Option<Cow<'a, Value>> {
    if let Some(v) = this.value(slot) {
        return Some(Cow::Borrowed(v));
    }
    let (_, decl) = kb.instance_slot(this, slot)?;
    let decided = decl.rule.as_ref().and_then(|rules| {
        let mut env: Vec<Option<Value>> = vec![None; rules.vars];
        for (var, a) in env.iter_mut().zip(args) {
            *var = Some(a.clone());
        }
        Walk { kb, this, env }.chain(&rules.chain)
    });
    decided.or_else(|| decl.default.as_ref().map(Cow::Borrowed))
}

struct Walk<'a> {
    kb: &'a KnowledgeBase,
    this: &'a Instance,
    env: Vec<Option<Value>>,
}

impl<'a> Walk<'a> {
    fn chain(&mut self, chain: &'a Chain) -> Option<Cow<'a, Value>> {
        for rule in &chain.rules {
            if !self.holds(&rule.cond) {
                continue;
            }
            let excepted = rule.except.as_ref().and_then(|except| self.chain(except));
            return excepted.or_else(|| self.conclude(&rule.concl));
        }
        None
    }

    fn conclude(&self, c: &'a Concl) -> Option<Cow<'a, Value>> {
        match c {
            Concl::Value(v) => Some(Cow::Borrowed(v)),
            Concl::Var(var) => self.env[*var].clone().map(Cow::Owned),
            Concl::Term(functor, args) => {
                let args = args.iter().map(|a| self.conclude(a).map(Cow::into_owned)).collect::<Option<Vec<_>>>()?;
                Some(Cow::Owned(Value::Term(functor.clone(), args)))
            }
        }
    }

    fn referred(&self, v: &Value) -> Option<&'a Instance> {
        match v {
            Value::Ref(name) => self.kb.instance(name),
            _ => None,
        }
    }

    fn operand(&self, o: &'a Operand) -> Option<Cow<'a, Value>> {
        match o {
            Operand::This(slot) => value(self.kb, self.this, slot, &[]),
            Operand::SlotOf(of, slot) => value(self.kb, self.referred(&*self.operand(of)?)?, slot, &[]),
            Operand::Var(var) => self.env[*var].clone().map(Cow::Owned),
            Operand::Const(v) => Some(Cow::Borrowed(v)),
        }
    }

    fn holds(&mut self, c: &'a Cond) -> bool {
        match c {
            Cond::True => true,
            Cond::False => false,
            Cond::And(cs) => cs.iter().all(|c| self.holds(c)),
            Cond::Or(cs) => cs.iter().any(|c| self.holds(c)),
            Cond::Not(c) => !self.holds(c),
            Cond::Cmp(l, op, r) => match (self.operand(l), self.operand(r)) {
                (Some(a), Some(b)) => a.compare(*op, &b),
                _ => false,
            },
            Cond::InList(o, values) => self.operand(o).is_some_and(|v| values.iter().any(|x| v.compare(CmpOp::Eq, x))),
            Cond::InInterval(o, lo, hi) => {
                let within = |v: &Value| matches!(v, Value::Number(n) if lo <= n && n <= hi);
                match self.operand(o).as_deref() {
                    Some(Value::List(items)) => items.iter().any(within),
                    Some(v) => within(v),
                    None => false,
                }
            }
            Cond::IsA(var, frame) => self.env[*var].as_ref().is_some_and(|v| self.is_a(v, *frame)),
            Cond::Exists(frame, var, body) => {
                let kb = self.kb;
                for candidate in kb.instances.iter().filter(|i| kb.instance_is_a(i, *frame)) {
                    self.env[*var] = Some(Value::Ref(candidate.name.clone()));
                    if body.as_ref().is_none_or(|b| self.holds(b)) {
                        return true;
                    }
                }
                self.env[*var] = None;
                false
            }
        }
    }

    fn is_a(&self, v: &Value, frame: FrameId) -> bool {
        match v {
            Value::Ref(_) => self.referred(v).is_some_and(|i| self.kb.instance_is_a(i, frame)),
            Value::Frame(name) => self.kb.frame(name).is_some_and(|f| self.kb.is_a(f, frame)),
            _ => false,
        }
    }
}
