//! The relaxed exploration the heuristics share: a Dijkstra-style sweep that gives each fact
//! its cost in the delete relaxation from a state, with an operator's cost combined from its
//! preconditions' by sum (h_add) or maximum (h_max). Facts come out of a binary heap cheapest
//! first, and an operator fires once its last precondition comes out, so each is looked at
//! once per precondition.
//!
//! A grounded city has hundreds of thousands of facts and operators, and a search over it may
//! evaluate a handful of states: an exploration therefore undoes only what the last one
//! touched instead of filling every array again, and its buffers are lent from one heuristic
//! to the next over the same relaxation ([`Spare`]).

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::{Deref, DerefMut};
use std::sync::Mutex;

use super::relaxed::{Held, Index, RelaxedTask};
use crate::task::State;

/// The cost of what the relaxation cannot reach.
pub const INFINITE: u64 = u64::MAX;

/// No operator or fact.
pub const NONE: Index = Index::MAX;

/// How an operator's preconditions' costs make the cost of applying it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    Sum,
    Max,
}

/// The buffers of an exploration, kept between calls so that one allocates nothing; and its
/// results, read after [`Exploration::run`].
#[derive(Debug, Clone)]
pub struct Exploration {
    /// Each fact's relaxed cost, [`INFINITE`] if unreached.
    pub fact_cost: Vec<u64>,
    /// The operator that reached each fact most cheaply: its best supporter, [`NONE`] for the
    /// facts of the state (and those unreached).
    pub supporter: Vec<Index>,
    /// For each operator that fired, the precondition whose coming out fired it, which has the
    /// highest cost of its preconditions: its h_max supporter. [`NONE`] if it did not fire.
    pub trigger: Vec<Index>,
    /// Each operator's preconditions not yet out of the heap.
    unsatisfied: Vec<u32>,
    /// Each operator's preconditions' costs combined so far.
    accumulated: Vec<u64>,
    heap: BinaryHeap<Reverse<(u64, Index)>>,
    /// The facts of the state being explored from, with `always`, but the constant ones.
    zero: Vec<Index>,
    /// The constant facts of the last state explored from, when the relaxation does not hold
    /// them (see [`RelaxedTask::hold`]).
    own: Option<Held>,
    /// The operators to fire first: those whose preconditions are all constant facts.
    ready: Vec<Index>,
    /// The constant facts the arrays were last set up for ([`Held::generation`]): while they
    /// stay, only what the last run touched is undone.
    held: Option<u64>,
    /// The facts the last run reached beyond the constant ones, and the operators it took a
    /// precondition of (repeats allowed): all that differs from the set-up arrays.
    touched_facts: Vec<Index>,
    touched_ops: Vec<Index>,
}

impl Exploration {
    pub fn new(relaxed: &RelaxedTask) -> Exploration {
        Exploration {
            fact_cost: vec![INFINITE; relaxed.facts],
            supporter: vec![NONE; relaxed.facts],
            trigger: vec![NONE; relaxed.ops.len()],
            unsatisfied: vec![0; relaxed.ops.len()],
            accumulated: vec![0; relaxed.ops.len()],
            ..Exploration::empty()
        }
    }

    /// One with no buffers, that fits no relaxation.
    fn empty() -> Exploration {
        Exploration {
            fact_cost: Vec::new(),
            supporter: Vec::new(),
            trigger: Vec::new(),
            unsatisfied: Vec::new(),
            accumulated: Vec::new(),
            heap: BinaryHeap::new(),
            zero: Vec::new(),
            own: None,
            ready: Vec::new(),
            held: None,
            touched_facts: Vec::new(),
            touched_ops: Vec::new(),
        }
    }

    /// Whether its buffers fit `relaxed`.
    fn fits(&self, relaxed: &RelaxedTask) -> bool {
        self.fact_cost.len() == relaxed.facts && self.trigger.len() == relaxed.ops.len()
    }

    /// Explores from `state` with operators costing `costs`. With `stop_at_goal`, stops once
    /// the goal fact's cost is known, leaving costier facts possibly unexplored.
    pub fn run(&mut self, relaxed: &RelaxedTask, state: &State, costs: &[u64], combine: Combine, stop_at_goal: bool) {
        let held = match &relaxed.held {
            Some(h) if h.holds_in(relaxed, state) => h,
            _ => {
                if self.own.as_ref().is_none_or(|h| !h.holds_in(relaxed, state)) {
                    self.own = Some(Held::new(relaxed, Held::bits_of(relaxed, state)));
                }
                self.own.as_ref().expect("made above")
            }
        };
        if let Some(changes) = self.held.and_then(|g| held.changes_since(g)) {
            for &f in &self.touched_facts {
                self.fact_cost[f as usize] = INFINITE;
                self.supporter[f as usize] = NONE;
            }
            let changed_ops = changes.iter().flat_map(|c| &c.ops);
            for &op in self.touched_ops.iter().chain(changed_ops) {
                let o = op as usize;
                self.trigger[o] = NONE;
                self.accumulated[o] = 0;
                self.unsatisfied[o] = held.unsatisfied[o];
            }
            for &f in changes.iter().flat_map(|c| &c.facts) {
                self.fact_cost[f as usize] = if held.holds(f) { 0 } else { INFINITE };
                self.supporter[f as usize] = NONE;
            }
        } else {
            self.fact_cost.fill(INFINITE);
            self.supporter.fill(NONE);
            self.trigger.fill(NONE);
            self.accumulated.fill(0);
            self.unsatisfied.copy_from_slice(&held.unsatisfied);
            // A constant fact costs nothing and no operator reaches it more cheaply: it stays
            // as set here for every run from states with these constant facts.
            for &f in &held.facts {
                self.fact_cost[f as usize] = 0;
            }
        }
        self.held = Some(held.generation);
        self.touched_facts.clear();
        self.touched_ops.clear();
        self.ready.clear();
        self.ready.extend_from_slice(&held.ready);
        self.heap.clear();
        // The state's facts cost nothing and would come out of the heap first: they are taken
        // at once, in order, which spares the heap a state of many facts.
        self.zero.clear();
        self.zero.push(relaxed.always);
        self.zero.extend(state.facts_among(&relaxed.changing).map(|f| f.0));
        for f in &self.zero {
            self.fact_cost[*f as usize] = 0;
        }
        self.touched_facts.extend_from_slice(&self.zero);
        // The operators whose preconditions are all constant facts of the state fire first.
        for i in 0..self.ready.len() {
            let op = self.ready[i];
            self.trigger[op as usize] = relaxed.pre(op)[0];
            self.touched_ops.push(op);
            let applied = add(0, costs[op as usize]);
            for &effect in relaxed.add(op) {
                self.reach(effect, applied, op);
            }
        }
        // The goal fact is never the state's: it is reached through the heap.
        for i in 0..self.zero.len() {
            self.take(relaxed, costs, combine, self.zero[i], 0);
        }
        while let Some(Reverse((cost, fact))) = self.heap.pop() {
            if cost > self.fact_cost[fact as usize] {
                continue;
            }
            if stop_at_goal && fact == relaxed.goal {
                break;
            }
            self.take(relaxed, costs, combine, fact, cost);
        }
    }

    /// Takes `fact`, reached at `cost`, as its operators' precondition: those with no
    /// precondition left fire and reach their effects.
    fn take(&mut self, relaxed: &RelaxedTask, costs: &[u64], combine: Combine, fact: Index, cost: u64) {
        self.touched_ops.extend_from_slice(relaxed.pre_of(fact));
        for &op in relaxed.pre_of(fact) {
            let o = op as usize;
            self.accumulated[o] = match combine {
                Combine::Sum => add(self.accumulated[o], cost),
                Combine::Max => self.accumulated[o].max(cost),
            };
            self.unsatisfied[o] -= 1;
            if self.unsatisfied[o] == 0 {
                self.trigger[o] = fact;
                let applied = add(self.accumulated[o], costs[o]);
                for &effect in relaxed.add(op) {
                    self.reach(effect, applied, op);
                }
            }
        }
    }

    /// Records that `fact` can be had at `cost` through `supporter`, if that is cheaper.
    fn reach(&mut self, fact: Index, cost: u64, supporter: Index) {
        if cost < self.fact_cost[fact as usize] {
            if self.fact_cost[fact as usize] == INFINITE {
                self.touched_facts.push(fact);
            }
            self.fact_cost[fact as usize] = cost;
            self.supporter[fact as usize] = supporter;
            self.heap.push(Reverse((cost, fact)));
        }
    }
}

/// Explorations whose buffers wait for the next heuristic over the same relaxation.
#[derive(Debug, Default)]
pub struct Spare(Mutex<Vec<Exploration>>);

impl Clone for Spare {
    /// A copy starts with none.
    fn clone(&self) -> Spare {
        Spare::default()
    }
}

/// An exploration a heuristic holds: lent by a [`Spare`] and given back to it when dropped,
/// or its own.
#[derive(Debug)]
pub struct Lent<'a> {
    exploration: Exploration,
    spare: Option<&'a Spare>,
}

impl<'a> Lent<'a> {
    /// One of `spare`'s that fits `relaxed`, else a new one.
    pub fn new(relaxed: &RelaxedTask, spare: Option<&'a Spare>) -> Lent<'a> {
        let kept = spare.and_then(|s| {
            let mut kept = s.0.lock().unwrap_or_else(|e| e.into_inner());
            kept.retain(|e| e.fits(relaxed));
            kept.pop()
        });
        // Its own constant facts were counted for the goal of its last holder.
        let kept = kept.map(|mut e| {
            e.own = None;
            e
        });
        Lent { exploration: kept.unwrap_or_else(|| Exploration::new(relaxed)), spare }
    }
}

impl Clone for Lent<'_> {
    /// A copy of its own: only one holder gives an exploration back.
    fn clone(&self) -> Self {
        Lent { exploration: self.exploration.clone(), spare: None }
    }
}

impl Drop for Lent<'_> {
    fn drop(&mut self) {
        if let Some(spare) = self.spare {
            let e = std::mem::replace(&mut self.exploration, Exploration::empty());
            spare.0.lock().unwrap_or_else(|e| e.into_inner()).push(e);
        }
    }
}

impl Deref for Lent<'_> {
    type Target = Exploration;
    fn deref(&self) -> &Exploration {
        &self.exploration
    }
}

impl DerefMut for Lent<'_> {
    fn deref_mut(&mut self) -> &mut Exploration {
        &mut self.exploration
    }
}

/// The sum of two finite costs, kept below [`INFINITE`] so that a huge cost is not taken for
/// unreachable.
fn add(a: u64, b: u64) -> u64 {
    a.saturating_add(b).min(INFINITE - 1)
}
