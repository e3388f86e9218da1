//! COMMIT: which of a goal's expansions its agent takes, and the order the others are kept in
//! for when that plan fails. Each expansion is weighed by its cost (the plan's cost as the
//! validator counts it: its actions, in a domain without action costs) and by the steps of the run it is expected to take, against the
//! goal's deadline: for a human losing health, the steps left until death (hp over damage, as
//! the centre knows them). Of the expansions expected to end in time, the cheapest is taken,
//! the quicker of two as cheap; those expected to end too late are not kept while one in time
//! is. When none is in time, or the goal has no deadline, all are kept, the quickest first
//! when none is in time and the cheapest first otherwise.

use crate::goal::Goal;
use crate::known::CentreWorld;
use crate::plan::alternatives::Alternative;
use crate::plan::domain::StepKind;
use crate::plan::{names, PlanStep, RescueDomain};
use rescue_world::sim::{route, City};

/// An expansion with its weights.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Weighed {
    pub alternative: Alternative,
    /// Steps of the run it is expected to take.
    pub duration: u32,
}

impl Weighed {
    /// As the goals' book keeps it.
    pub fn recorded(&self) -> framescript_runtime::goals::Alternative {
        framescript_runtime::goals::Alternative {
            what: self.alternative.variation.to_string(),
            plan: self.alternative.steps.iter().map(PlanStep::to_string).collect(),
            cost: self.alternative.cost,
            duration: self.duration,
        }
    }
}

/// What COMMIT chose, the expansions kept to fall back on, next first, and why, in words.
#[derive(Debug, Clone)]
pub struct Commitment {
    pub chosen: Weighed,
    pub kept: Vec<Weighed>,
    pub reason: String,
}

/// The steps of the run left to achieve `goal`, if it has a deadline: a known human losing
/// health dies after hp / damage steps.
pub fn deadline(known: &CentreWorld, goal: &Goal) -> Option<u32> {
    match *goal {
        Goal::Rescue { human, .. } => {
            let h = &known.human(human)?.value;
            (h.alive() && h.damage > 0).then(|| h.hp / h.damage)
        }
        Goal::Clear { .. } | Goal::Douse { .. } | Goal::Scout { .. } => None,
    }
}

/// The steps of the run `plan` of `agent` is expected to take: each run of moves as many as
/// its length takes at the simulator's move distance a step, digging a human out as many as
/// the human's known buriedness, every other action one.
pub fn expected_steps(city: &City, domain: &RescueDomain, known: &CentreWorld, agent: u32, plan: &[PlanStep]) -> u32 {
    let Some(mut at) = known.agent(agent).map(|a| a.value.area) else { return plan.len() as u32 };
    let per_step = u64::from(city.params.move_distance.max(1));
    let (mut steps, mut walking) = (0u64, 0u64);
    for s in plan {
        let kind = domain.kind(&s.name);
        if let Some(StepKind::Move { to }) = kind {
            if let Some(next) = names::parse_area(city, arg(s, to)) {
                walking += route::length(city, at, &[next]);
                at = next;
            }
            continue;
        }
        steps += walking.div_ceil(per_step);
        walking = 0;
        steps += match kind {
            Some(StepKind::Rescue { human }) => names::parse_human(arg(s, human))
                .and_then(|h| known.human(h))
                .map_or(1, |h| u64::from(h.value.buriedness.max(1))),
            _ => 1,
        };
    }
    steps += walking.div_ceil(per_step);
    steps.min(u64::from(u32::MAX)) as u32
}

/// Argument `p` of the action of step `s`, which names the agent first.
fn arg(s: &PlanStep, p: usize) -> &str {
    s.args.get(p + 1).map(String::as_str).unwrap_or_default()
}

/// Chooses among `weighed` (not empty; the first plan first) by cost and `deadline`.
pub fn choose(mut weighed: Vec<Weighed>, deadline: Option<u32>) -> Commitment {
    let in_time = |w: &Weighed| deadline.is_none_or(|d| w.duration <= d);
    let any_in_time = weighed.iter().any(in_time);
    if any_in_time {
        weighed.retain(in_time);
        // Stable: of two as cheap and as quick, the one found first.
        weighed.sort_by_key(|w| (w.alternative.cost, w.duration));
    } else {
        weighed.sort_by_key(|w| (w.duration, w.alternative.cost));
    }
    let mut kept = weighed;
    let chosen = kept.remove(0);
    let mut reason = format!(
        "commits to {}: {} actions, about {} steps",
        chosen.alternative.variation, chosen.alternative.cost, chosen.duration
    );
    match deadline {
        Some(d) if any_in_time => reason.push_str(&format!(", within the {d} steps the human has left")),
        Some(d) => reason.push_str(&format!(", the quickest, though the human has {d} steps left")),
        None => {}
    }
    if !kept.is_empty() {
        let others: Vec<String> =
            kept.iter().map(|w| format!("{} ({} actions)", w.alternative.variation, w.alternative.cost)).collect();
        reason.push_str(&format!("; kept to fall back on: {}", others.join(", ")));
    }
    Commitment { chosen, kept, reason }
}

/// Each expansion weighed, for `agent`.
pub fn weigh(
    city: &City,
    domain: &RescueDomain,
    known: &CentreWorld,
    agent: u32,
    alternatives: Vec<Alternative>,
) -> Vec<Weighed> {
    alternatives
        .into_iter()
        .map(|alternative| Weighed {
            duration: expected_steps(city, domain, known, agent, &alternative.steps),
            alternative,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::alternatives::Variation;

    fn weighed(variation: Variation, cost: u64, duration: u32) -> Weighed {
        let steps = vec![PlanStep::new("move", vec!["ambulance1".into(), format!("road{cost}")])];
        Weighed { alternative: Alternative { variation, steps, cost }, duration }
    }

    fn all() -> Vec<Weighed> {
        let refuge = |b: &str| Variation::OtherPlace { means: "refuge", instead: b.into() };
        vec![
            weighed(Variation::First, 12, 30),
            weighed(refuge("building1"), 9, 40),
            weighed(Variation::OtherRoute { to: "building2".into(), avoided: 3 }, 15, 20),
        ]
    }

    fn costs(c: &Commitment) -> Vec<u64> {
        std::iter::once(&c.chosen).chain(&c.kept).map(|w| w.alternative.cost).collect()
    }

    #[test]
    fn the_cheapest_in_time_is_taken_and_those_too_late_are_not_kept() {
        let c = choose(all(), Some(35));
        assert_eq!(costs(&c), [12, 15]);
        assert_eq!(
            c.reason,
            "commits to the first plan: 12 actions, about 30 steps, within the 35 steps the human has left; \
             kept to fall back on: another way to building2, round the middle 3 areas of the first one's (15 actions)"
        );
        // Without a deadline, every one is kept, the cheapest first.
        let c = choose(all(), None);
        assert_eq!(costs(&c), [9, 12, 15]);
        assert!(c.reason.starts_with("commits to another refuge than building1: 9 actions, about 40 steps; kept"));
    }

    #[test]
    fn when_none_is_in_time_the_quickest_is_taken() {
        let c = choose(all(), Some(10));
        assert_eq!(costs(&c), [15, 12, 9]);
        assert!(c.reason.contains("the quickest, though the human has 10 steps left"), "{}", c.reason);
        let one = choose(vec![weighed(Variation::First, 5, 5)], Some(10));
        assert_eq!(
            (one.kept.len(), one.reason.as_str()),
            (0, "commits to the first plan: 5 actions, about 5 steps, within the 10 steps the human has left")
        );
    }
}
