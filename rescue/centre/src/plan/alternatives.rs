//! Other expansions of a goal than the first plan found: the same problem with some of the
//! means the first plan relied on left out of the agent's initial state, so that the planner
//! finds what else would do. The means are read off the preconditions of the first plan's
//! ground operators:
//! - the place it sets a civilian down or fills its tank at: `(is-refuge ?x)` and
//!   `(water-source ?x)`, left out to find another refuge or water source;
//! - the areas it passes through on each way between two places where it stands or acts (a
//!   leg): the `(open ?x)` of the middle half of the areas a leg crosses, left out to find
//!   another way there. The ends of a leg are often the only way in or out (a building's one
//!   road), so a way that avoided all it crosses would seldom exist; one round its middle
//!   does more often, and is what a road found blocked on the way needs.
//!
//! Each is one more search over the step's prepared grounding, so a step asks for a bounded
//! number of them (the centre's `VARIATIONS_PER_STEP`), counted rather than timed so that runs
//! stay the same under load. A domain without one of these predicates has no such alternative.

use super::domain::{ground_atom, RescueDomain, StepKind};
use super::step::PlanStep;
use pddl_planner::ast::Atom;
use pddl_planner::task::{OpId, Task};
use std::collections::HashSet;

/// What an expansion does differently from the first plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Variation {
    /// The first plan found.
    First,
    /// Another place than `instead` where the civilian is set down or the tank filled:
    /// `means` names it as a precondition does (`refuge`, `water source`).
    OtherPlace { means: &'static str, instead: String },
    /// Another way to `to`, crossing none of the `avoided` areas in the middle of the first
    /// plan's way there.
    OtherRoute { to: String, avoided: usize },
}

impl std::fmt::Display for Variation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Variation::First => write!(f, "the first plan"),
            Variation::OtherPlace { means, instead } => write!(f, "another {means} than {instead}"),
            Variation::OtherRoute { to, avoided } => {
                write!(f, "another way to {to}, round the middle {avoided} areas of the first one's")
            }
        }
    }
}

/// An expansion of a goal: a plan, its cost, and what it does differently.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Alternative {
    pub variation: Variation,
    pub steps: Vec<PlanStep>,
    pub cost: u64,
}

impl Alternative {
    /// The one plan of a planner that gives no alternatives, costing its actions.
    pub fn first(steps: Vec<PlanStep>) -> Alternative {
        Alternative { variation: Variation::First, cost: steps.len() as u64, steps }
    }
}

/// A way to vary a first plan: what to leave out of the agent's initial state.
#[derive(Debug, Clone)]
pub struct LeftOut {
    pub variation: Variation,
    pub atoms: Vec<Atom>,
}

/// The predicates naming a place a plan may use another of, and what a person calls it.
const PLACES: [(&str, &str); 2] = [("is-refuge", "refuge"), ("water-source", "water source")];

/// The predicate of an area that may be left.
const OPEN: &str = "open";

/// Legs whose way round is asked for, the longest first.
const ROUTES: usize = 2;

/// The ways to vary the plan `ops` of `task` found for an agent standing at `start` (its area's
/// PDDL name): each place first, then the ways round the middle of its longest legs.
pub fn variations(domain: &RescueDomain, task: &Task, ops: &[OpId], start: &str) -> Vec<LeftOut> {
    let mut out = Vec::new();
    let fact = |f: pddl_planner::task::FactId| PlanStep::parse(&task.facts[f.0 as usize]);
    let mut places_seen = HashSet::new();
    // Each leg: the areas its moves leave, from its start, and where it ends.
    let mut legs: Vec<(Vec<String>, String)> = Vec::new();
    let mut walking = false;
    for &op in ops {
        let operator = task.operator(op);
        let step = PlanStep::parse(&operator.name);
        let to = step.as_ref().and_then(|s| match domain.kind(&s.name) {
            Some(StepKind::Move { to }) => s.args.get(to).cloned(),
            _ => None,
        });
        for pre in operator.pre.iter().filter_map(|&f| fact(f)) {
            if let Some(&(_, means)) = PLACES.iter().find(|(p, _)| *p == pre.name) {
                if places_seen.insert(pre.clone()) {
                    let instead = pre.args.first().cloned().unwrap_or_default();
                    out.push(LeftOut { variation: Variation::OtherPlace { means, instead }, atoms: vec![atom(&pre)] });
                }
            }
        }
        match to {
            Some(to) => {
                if !walking {
                    legs.push((Vec::new(), String::new()));
                    walking = true;
                }
                let leg = legs.last_mut().expect("pushed");
                leg.0.push(std::mem::replace(&mut leg.1, to));
            }
            None => walking = false,
        }
    }
    // What a leg crosses: the areas its moves leave but its first, where it starts.
    let mut crossed: Vec<(Vec<String>, String)> =
        legs.into_iter().map(|(left, to)| (left.into_iter().skip(1).collect(), to)).collect();
    crossed.retain(|(areas, _)| !areas.is_empty());
    crossed.sort_by_key(|(areas, _)| std::cmp::Reverse(areas.len()));
    for (areas, to) in crossed.into_iter().take(ROUTES) {
        let quarter = areas.len() / 4;
        let middle = &areas[quarter..areas.len() - quarter];
        let atoms =
            middle.iter().filter(|x| *x != start).map(|x| atom(&PlanStep::new(OPEN, vec![x.clone()]))).collect();
        out.push(LeftOut { variation: Variation::OtherRoute { to, avoided: middle.len() }, atoms });
    }
    out
}

/// A fact as the grounding prints it, `(open road255)`, as an atom of the problem.
fn atom(fact: &PlanStep) -> Atom {
    ground_atom(&fact.name, fact.args.iter().map(String::as_str))
}
