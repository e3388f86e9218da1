//! h_FF: the cost of a relaxed plan, read back from h_add's best supporters from the goal, each
//! operator counted once however many facts it supports. The plan's operators that apply in
//! the state are its preferred operators: the likely first steps.

use std::borrow::Cow;

use super::exploration::{Combine, Lent, Spare, INFINITE, NONE};
use super::interface::Heuristic;
use super::relaxed::{Index, RelaxedTask};
use crate::task::{OpId, State, Task};

/// The FF heuristic for one task.
#[derive(Debug, Clone)]
pub struct Ff<'a> {
    task: &'a Task,
    relaxed: Cow<'a, RelaxedTask>,
    exploration: Lent<'a>,
    /// Which facts and relaxed operators the plan being read back has met; cleared after (the
    /// facts met are the goal and the plan's operators' preconditions).
    fact_seen: Vec<bool>,
    op_in_plan: Vec<bool>,
    /// The relaxed plan's operators, in the order met.
    plan: Vec<Index>,
    /// Facts whose supporters are still to be added to the plan.
    pending: Vec<Index>,
    preferred: Vec<OpId>,
    /// The relaxed plan's operators of the task, by the cost at which each became applicable.
    ordered: Vec<(u64, OpId)>,
    relaxed_plan: Vec<OpId>,
}

impl<'a> Ff<'a> {
    pub fn new(task: &'a Task) -> Ff<'a> {
        Self::over(task, Cow::Owned(RelaxedTask::new(task)), None)
    }

    /// Over a relaxation of `task` built already, with buffers from `spare` if it has some.
    pub fn over(task: &'a Task, relaxed: Cow<'a, RelaxedTask>, spare: Option<&'a Spare>) -> Ff<'a> {
        let exploration = Lent::new(&relaxed, spare);
        Ff {
            task,
            fact_seen: vec![false; relaxed.facts],
            op_in_plan: vec![false; relaxed.ops.len()],
            relaxed,
            exploration,
            plan: Vec::new(),
            pending: Vec::new(),
            preferred: Vec::new(),
            ordered: Vec::new(),
            relaxed_plan: Vec::new(),
        }
    }

    /// Fills `plan` from the goal fact back through best supporters, after an exploration.
    fn extract_plan(&mut self) {
        self.pending.push(self.relaxed.goal);
        while let Some(fact) = self.pending.pop() {
            if std::mem::replace(&mut self.fact_seen[fact as usize], true) {
                continue;
            }
            let op = self.exploration.supporter[fact as usize];
            if op == NONE || std::mem::replace(&mut self.op_in_plan[op as usize], true) {
                continue;
            }
            self.plan.push(op);
            self.pending.extend_from_slice(self.relaxed.pre(op));
        }
    }
}

impl Heuristic for Ff<'_> {
    fn value(&mut self, state: &State) -> Option<u64> {
        self.preferred.clear();
        self.exploration.run(&self.relaxed, state, &self.relaxed.costs, Combine::Sum, true);
        if self.exploration.fact_cost[self.relaxed.goal as usize] == INFINITE {
            return None;
        }
        self.extract_plan();
        let mut cost = 0u64;
        self.ordered.clear();
        for &op in &self.plan {
            cost = cost.saturating_add(self.relaxed.costs[op as usize]);
            if let Some(source) = self.relaxed.ops[op as usize].source {
                if self.task.applicable(state, source) {
                    self.preferred.push(source);
                }
                let trigger = self.exploration.trigger[op as usize];
                let level = if trigger == NONE { 0 } else { self.exploration.fact_cost[trigger as usize] };
                self.ordered.push((level, source));
            }
        }
        self.preferred.sort_unstable();
        self.ordered.sort_unstable();
        self.relaxed_plan.clear();
        self.relaxed_plan.extend(self.ordered.iter().map(|&(_, op)| op));
        for &op in &self.plan {
            self.op_in_plan[op as usize] = false;
            for &f in self.relaxed.pre(op) {
                self.fact_seen[f as usize] = false;
            }
        }
        self.fact_seen[self.relaxed.goal as usize] = false;
        self.plan.clear();
        Some(cost)
    }

    fn preferred(&self) -> &[OpId] {
        &self.preferred
    }

    fn relaxed_plan(&self) -> &[OpId] {
        &self.relaxed_plan
    }
}
