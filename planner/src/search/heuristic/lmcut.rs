//! LM-cut (Helmert and Domshlak 2009): a sum of disjoint action landmarks' costs. Repeatedly:
//! compute h_max; in the justification graph, where each operator is an edge from its costliest
//! precondition (its h_max supporter) to each of its effects, take the goal zone (the facts
//! from which the goal is reached backwards through operators of cost 0) and the operators
//! from the part reachable from the state without entering that zone into it; every relaxed
//! plan uses one of them, so that cut is a landmark; add its cheapest operator's cost and
//! take that much off each of its operators; until h_max of the goal is 0. Admissible, and at
//! least h_max, which is the first cut's cost or more.

use std::borrow::Cow;

use super::exploration::{Combine, Lent, Spare, INFINITE, NONE};
use super::interface::Heuristic;
use super::relaxed::{Index, RelaxedTask};
use crate::task::{State, Task};

/// Where a fact stands in the current round's justification graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Zone {
    /// Neither of the two below.
    Other,
    /// Reaches the goal backwards through operators of cost 0.
    Goal,
    /// Reached from the state without passing through the goal zone.
    BeforeGoal,
}

/// The LM-cut heuristic for one task.
#[derive(Debug, Clone)]
pub struct LmCut<'a> {
    relaxed: Cow<'a, RelaxedTask>,
    exploration: Lent<'a>,
    /// The operators' costs left after the cuts so far.
    costs: Vec<u64>,
    zone: Vec<Zone>,
    /// A work list of facts, for marking both zones.
    stack: Vec<Index>,
    cut: Vec<Index>,
}

impl<'a> LmCut<'a> {
    pub fn new(task: &Task) -> LmCut<'a> {
        Self::over(Cow::Owned(RelaxedTask::new(task)), None)
    }

    /// Over a relaxation built already, of the task to evaluate.
    pub fn over(relaxed: Cow<'a, RelaxedTask>, spare: Option<&'a Spare>) -> LmCut<'a> {
        LmCut {
            exploration: Lent::new(&relaxed, spare),
            costs: relaxed.costs.clone(),
            zone: vec![Zone::Other; relaxed.facts],
            stack: Vec::new(),
            cut: Vec::new(),
            relaxed,
        }
    }

    fn h_max(&mut self, state: &State) -> u64 {
        // The whole graph is explored, not only up to the goal: the cut must see every
        // operator's supporter.
        self.exploration.run(&self.relaxed, state, &self.costs, Combine::Max, false);
        self.exploration.fact_cost[self.relaxed.goal as usize]
    }

    /// Marks the goal zone: from the goal fact back through operators of cost 0 that fired, to
    /// their supporters.
    fn mark_goal_zone(&mut self) {
        self.stack.push(self.relaxed.goal);
        while let Some(fact) = self.stack.pop() {
            if self.zone[fact as usize] == Zone::Goal {
                continue;
            }
            self.zone[fact as usize] = Zone::Goal;
            for &op in self.relaxed.achievers(fact) {
                let supporter = self.exploration.trigger[op as usize];
                if self.costs[op as usize] == 0 && supporter != NONE && self.zone[supporter as usize] != Zone::Goal {
                    self.stack.push(supporter);
                }
            }
        }
    }

    /// Fills `cut` with the operators from the part of the graph reached from `state` without
    /// entering the goal zone into the goal zone, marking that part.
    fn find_cut(&mut self, state: &State) {
        let always = self.relaxed.always;
        for fact in std::iter::once(always).chain(state.facts().map(|f| f.0)) {
            self.zone[fact as usize] = Zone::BeforeGoal;
            self.stack.push(fact);
        }
        while let Some(fact) = self.stack.pop() {
            for &op in self.relaxed.pre_of(fact) {
                if self.exploration.trigger[op as usize] != fact {
                    continue;
                }
                let effects = self.relaxed.add(op);
                if effects.iter().any(|&e| self.zone[e as usize] == Zone::Goal) {
                    self.cut.push(op);
                    continue;
                }
                for &effect in effects {
                    if self.zone[effect as usize] == Zone::Other {
                        self.zone[effect as usize] = Zone::BeforeGoal;
                        self.stack.push(effect);
                    }
                }
            }
        }
    }
}

impl Heuristic for LmCut<'_> {
    fn value(&mut self, state: &State) -> Option<u64> {
        self.costs.copy_from_slice(&self.relaxed.costs);
        let mut h_max = self.h_max(state);
        if h_max == INFINITE {
            return None;
        }
        let mut total = 0u64;
        while h_max != 0 {
            self.zone.fill(Zone::Other);
            self.mark_goal_zone();
            self.cut.clear();
            self.find_cut(state);
            let cheapest = self.cut.iter().map(|&op| self.costs[op as usize]).min();
            // The state reaches the goal at a cost, so some path leaves the zone around the
            // state that costs nothing into the goal zone through an operator that costs.
            let cheapest = cheapest.expect("a goal of positive h_max has a nonempty cut");
            debug_assert!(cheapest > 0, "operators into the goal zone cost something");
            for &op in &self.cut {
                self.costs[op as usize] -= cheapest;
            }
            total = total.saturating_add(cheapest);
            h_max = self.h_max(state);
        }
        Some(total)
    }
}
