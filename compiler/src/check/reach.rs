//! Rules that can never fire: a rule is reached only when the rules above it on its path hold
//! (the rules whose except chains hold it) and the earlier rules of its own chain fail. Over the
//! `this` slots a rule set reads, every combination of relevant values is tried (each
//! enumerated value, numbers around every constant, "no value"); other conditions count as free
//! booleans. A rule that no combination reaches is reported. The analysis is exact for
//! conditions on `this` slots and never warns wrongly; rule sets too large to enumerate are
//! skipped.

use super::checker::Checker;
use crate::diagnostic::Diagnostic;
use crate::kb::{Chain, Cond, FrameId, KnowledgeBase, Operand, Range, RuleSet, Value};
use std::collections::{BTreeMap, HashMap};

const MAX_COMBINATIONS: usize = 4096;
const MAX_WORK: usize = 5_000_000;

#[derive(Default)]
struct Domains {
    /// Candidate values of each `this` slot (None is "no value").
    slots: BTreeMap<String, Vec<Option<Value>>>,
    numbers: BTreeMap<String, Vec<f64>>,
    /// Conditions treated as free booleans, grouped by their text so that the same
    /// condition in two rules is the same boolean.
    opaque: Vec<String>,
    /// Which boolean each opaque condition node is, by address (the rule set is not changed
    /// while it is analysed).
    opaque_nodes: HashMap<usize, usize>,
}

struct World {
    slots: BTreeMap<String, Option<Value>>,
    opaque: Vec<bool>,
}

impl Checker<'_> {
    pub(crate) fn check_reachability(&mut self) {
        let mut warnings = Vec::new();
        for (f, frame) in self.kb.frames.iter().enumerate() {
            for slot in &frame.slots {
                if let Some(rules) = &slot.rule {
                    unreachable_rules(&self.kb, f, rules, &mut warnings);
                }
            }
        }
        for (slot, span) in warnings {
            self.report(
                Diagnostic::warning("W0300", "this rule can never fire", span)
                    .with_label("its condition contradicts the rules above it on its path")
                    .with_help(format!("no combination of values of {slot} reaches it past the earlier rules; remove it or reorder the chain")),
            );
        }
    }
}

fn unreachable_rules(kb: &KnowledgeBase, frame: FrameId, rules: &RuleSet, out: &mut Vec<(String, crate::span::Span)>) {
    let mut domains = Domains::default();
    collect_chain(&rules.chain, &mut domains);
    for (name, values) in domains.slots.iter_mut() {
        match kb.slot(frame, name).map(|(_, s)| &s.range) {
            Some(Range::Enum(vs)) => {
                *values = vs.iter().map(|v| Some(Value::Atom(v.clone()))).collect();
            }
            Some(r) if r.is_numeric() || matches!(r, Range::Any) => {
                let mut cs = domains.numbers.get(name).cloned().unwrap_or_default();
                cs.sort_by(f64::total_cmp);
                cs.dedup();
                let mut points = Vec::new();
                for (i, c) in cs.iter().enumerate() {
                    if i == 0 {
                        points.push(c - 1.0);
                    } else {
                        points.push((cs[i - 1] + c) / 2.0);
                    }
                    points.push(*c);
                }
                points.push(cs.last().map_or(0.0, |c| c + 1.0));
                values.extend(points.into_iter().map(|p| Some(Value::Number(p))));
                if matches!(r, Range::Any) {
                    values.push(Some(Value::Atom("\u{0}other".into())));
                }
            }
            _ => return,
        }
        values.push(None);
    }
    let mut total = 1usize << domains.opaque.len().min(20);
    for values in domains.slots.values() {
        total = total.saturating_mul(values.len());
    }
    if domains.opaque.len() > 12 || total > MAX_COMBINATIONS {
        return;
    }
    let worlds = enumerate(&domains, total);
    let mut work = 0usize;
    let live = vec![true; worlds.len()];
    let mut stack = vec![(&rules.chain, live)];
    let names: Vec<&str> = domains.slots.keys().map(String::as_str).collect();
    let slot_text = if names.is_empty() {
        "the conditions".to_string()
    } else {
        names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
    };
    while let Some((chain, mut live)) = stack.pop() {
        for rule in &chain.rules {
            work += worlds.len() * 2;
            if work > MAX_WORK {
                return;
            }
            let holds: Vec<bool> = worlds.iter().map(|w| eval(&rule.cond, w, &domains)).collect();
            let reach: Vec<bool> = live.iter().zip(&holds).map(|(l, h)| *l && *h).collect();
            if !reach.iter().any(|r| *r) && live.iter().any(|l| *l) {
                out.push((slot_text.clone(), rules.rules[rule.id].span));
            }
            if let Some(except) = &rule.except {
                stack.push((except, reach));
            }
            for (l, h) in live.iter_mut().zip(&holds) {
                *l = *l && !*h;
            }
        }
    }
}

fn enumerate(d: &Domains, total: usize) -> Vec<World> {
    let mut worlds = Vec::with_capacity(total);
    for mut k in 0..total {
        let mut slots = BTreeMap::new();
        for (name, values) in &d.slots {
            slots.insert(name.clone(), values[k % values.len()].clone());
            k /= values.len();
        }
        let opaque = (0..d.opaque.len()).map(|i| (k >> i) & 1 == 1).collect();
        worlds.push(World { slots, opaque });
    }
    worlds
}

fn this_slot(o: &Operand) -> Option<&str> {
    match o {
        Operand::This(s) => Some(s),
        _ => None,
    }
}

fn simple(o: &Operand) -> bool {
    matches!(o, Operand::This(_) | Operand::Const(_))
}

fn collect_chain(chain: &Chain, d: &mut Domains) {
    let mut stack = vec![chain];
    while let Some(chain) = stack.pop() {
        for rule in &chain.rules {
            collect(&rule.cond, d);
            if let Some(e) = &rule.except {
                stack.push(e);
            }
        }
    }
}

fn collect(c: &Cond, d: &mut Domains) {
    let note = |o: &Operand, d: &mut Domains| {
        if let Some(s) = this_slot(o) {
            d.slots.entry(s.to_string()).or_default();
        }
    };
    match c {
        Cond::True | Cond::False => {}
        Cond::And(cs) | Cond::Or(cs) => cs.iter().for_each(|c| collect(c, d)),
        Cond::Not(c) => collect(c, d),
        Cond::Cmp(l, _, r) if simple(l) && simple(r) => {
            note(l, d);
            note(r, d);
            for (a, b) in [(l, r), (r, l)] {
                if let (Some(s), Operand::Const(Value::Number(n))) = (this_slot(a), b) {
                    d.numbers.entry(s.to_string()).or_default().push(*n);
                }
            }
        }
        Cond::InList(o, vs) if this_slot(o).is_some() => {
            note(o, d);
            let s = this_slot(o).unwrap_or_default().to_string();
            for v in vs {
                if let Value::Number(n) = v {
                    d.numbers.entry(s.clone()).or_default().push(*n);
                }
            }
        }
        Cond::InInterval(o, lo, hi) if this_slot(o).is_some() => {
            note(o, d);
            d.numbers.entry(this_slot(o).unwrap_or_default().to_string()).or_default().extend([*lo, *hi]);
        }
        other => {
            let key = format!("{other:?}");
            let index = match d.opaque.iter().position(|k| *k == key) {
                Some(i) => i,
                None => {
                    d.opaque.push(key);
                    d.opaque.len() - 1
                }
            };
            d.opaque_nodes.insert(other as *const Cond as usize, index);
        }
    }
}

fn value<'w>(o: &'w Operand, w: &'w World) -> Option<&'w Value> {
    match o {
        Operand::This(s) => w.slots.get(s).and_then(Option::as_ref),
        Operand::Const(v) => Some(v),
        _ => None,
    }
}

fn eval(c: &Cond, w: &World, d: &Domains) -> bool {
    match c {
        Cond::True => true,
        Cond::False => false,
        Cond::And(cs) => cs.iter().all(|c| eval(c, w, d)),
        Cond::Or(cs) => cs.iter().any(|c| eval(c, w, d)),
        Cond::Not(c) => !eval(c, w, d),
        Cond::Cmp(l, op, r) if simple(l) && simple(r) => match (value(l, w), value(r, w)) {
            (Some(a), Some(b)) => a.compare(*op, b),
            _ => false,
        },
        Cond::InList(o, vs) if this_slot(o).is_some() => {
            value(o, w).is_some_and(|v| vs.iter().any(|x| v.compare(crate::syntax::ast::CmpOp::Eq, x)))
        }
        Cond::InInterval(o, lo, hi) if this_slot(o).is_some() => {
            matches!(value(o, w), Some(Value::Number(n)) if n >= lo && n <= hi)
        }
        other => d.opaque_nodes.get(&(other as *const Cond as usize)).is_some_and(|&i| w.opaque[i]),
    }
}
