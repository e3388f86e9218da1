//! The PDDL problems of one step, for the rescue domain ([`RescueDomain`]), from what the centre
//! knows and never from the true world. They share one part ([`StepProblems::common`]) and
//! differ only in their initial states and goals ([`Variant`]), so that they are grounded once.
//!
//! The common part is the whole known road graph and what the step's goals are about:
//! - every area as an object (`road255`, `building300`), and every human a goal of the step is
//!   about or an agent carries (`civilian1200`, `ambulance1302`);
//! - `(link ?x ?y)` for every link of the map, `(open ?x)` for every area not known blocked (a
//!   road covered at `Params::impassable_share` or more, the simulator's rule; roads never seen
//!   count as open), `(is-refuge ?x)` and `(water-source ?x)` (refuges and hydrants);
//! - each target as known: a human's `(human-at ?h ?x)` unless aboard, `(buried ?h)` or
//!   `(unburied ?h)`, `(delivered ?h)` in a refuge; a road's `(debris ?r)` or `(cleared ?r)` and
//!   `(clear-reach ?x ?r)` from it and its neighbours; a building's `(burning ?b)` or
//!   `(extinguished ?b)` and `(in-reach ?x ?b)` from every area within
//!   `fire.extinguish.max-distance` of it that is a road or does not burn; an area to see,
//!   `(in-view ?x ?y)` from it and its neighbours.
//!
//! Each agent's own part, with its goal: what it is (`(ambulance)`, `(brigade)`, `(police)`),
//! `(at ?x)`, `(open ?x)` for its own area and, for a rescue, the human's area when they are
//! known blocked (an agent can always leave where it stands, and an ambulance the place it dug
//! in), `(empty)` or `(carrying ?c)`, `(has-water)`.
//!
//! A predicate the domain does not declare is not filled in; a goal on one cannot be planned.

use super::domain::{nowhere, RescueDomain};
use super::names::{agent_type, area_name, human_name};
use super::situation::{in_reach, Situation, TargetState};
use super::step::PlanError;
use crate::goal::Goal;
use crate::known::CentreWorld;
use pddl_planner::ast::{Atom, Literal, Name, Problem, Term, Typed};
use rescue_world::map::AreaIdx;
use rescue_world::sim::{City, HumanKind};
use std::collections::{BTreeMap, BTreeSet};

/// One agent's part of a step's problems: its own initial atoms, and its goal.
#[derive(Debug, Clone)]
pub struct Variant {
    pub agent: u32,
    pub init: Vec<Atom>,
    pub goal: Vec<Literal>,
}

/// The problems of one step: the common part, and each agent's.
#[derive(Debug, Clone)]
pub struct StepProblems {
    /// The agents and goals they were made for, in order.
    pub goals: Vec<(u32, Goal)>,
    pub common: Problem,
    /// In the order of the situations they were made from; `Err` for a goal the domain cannot
    /// state.
    pub variants: Vec<Result<Variant, PlanError>>,
}

impl StepProblems {
    /// The problems of each agent pursuing its goal, from what the centre knows at `time`;
    /// `blocked`: the roads known blocked as area flags, when the caller keeps them. A variant
    /// is an error when its agent cannot act or its goal cannot be planned for.
    pub fn new(
        city: &City,
        domain: &RescueDomain,
        known: &CentreWorld,
        blocked: Option<&[bool]>,
        goals: &[(u32, Goal)],
        time: u32,
    ) -> StepProblems {
        let situations: Vec<Result<Situation, PlanError>> =
            goals.iter().map(|(agent, goal)| Situation::new(city, known, blocked, *agent, goal)).collect();
        let ok: Vec<&Situation> = situations.iter().flatten().collect();
        let w = Writer { city, domain };
        let common = w.common(&ok, time);
        let variants = situations.into_iter().map(|s| s.and_then(|s| w.variant(&s))).collect();
        StepProblems { goals: goals.to_vec(), common, variants }
    }

    /// Variant `i` as a problem of its own, as a planner would be given it.
    pub fn problem(&self, i: usize) -> Option<Problem> {
        let v = self.variants.get(i)?.as_ref().ok()?;
        let mut p = self.common.clone();
        p.name = name(&format!("{}-{}", p.name.text, v.agent));
        p.init.splice(0..0, v.init.iter().cloned());
        p.goal = v.goal.clone();
        Some(p)
    }
}

fn name(text: &str) -> Name {
    Name::new(text, nowhere())
}

struct Writer<'a> {
    city: &'a City,
    domain: &'a RescueDomain,
}

impl Writer<'_> {
    /// `(predicate args...)`, or nothing when the domain does not declare it.
    fn atom(&self, predicate: &str, args: &[&str]) -> Option<Atom> {
        self.domain.declares(predicate).then(|| Atom {
            predicate: name(predicate),
            args: args.iter().map(|a| Term::Object(name(a))).collect(),
            span: nowhere(),
        })
    }

    fn area(&self, a: AreaIdx) -> String {
        area_name(self.city, a)
    }

    fn common(&self, situations: &[&Situation], time: u32) -> Problem {
        let (city, map) = (self.city, &self.city.map);
        let blocked = situations.first().map(|s| &s.blocked[..]);
        let is_blocked = |a: AreaIdx| blocked.is_some_and(|b| b.get(a.index()).copied().unwrap_or(false));
        let mut objects = Vec::with_capacity(map.areas().len() + situations.len());
        let mut humans: BTreeMap<u32, HumanKind> = BTreeMap::new();
        for s in situations {
            if let TargetState::Human { id, kind, .. } = s.target {
                humans.insert(id, kind);
            }
            if let Some(c) = s.carrying {
                humans.insert(c, HumanKind::Civilian);
            }
        }
        for (&id, &kind) in &humans {
            objects.push(Typed { name: name(&human_name(kind, id)), ty: name(agent_type(kind)) });
        }
        for ty in ["road", "building"] {
            for (i, a) in map.areas().iter().enumerate() {
                if (ty == "building") == a.is_building() {
                    objects.push(Typed { name: name(&self.area(AreaIdx(i as u32))), ty: name(ty) });
                }
            }
        }
        let mut init = Vec::new();
        for i in 0..map.areas().len() {
            let x = AreaIdx(i as u32);
            let xn = self.area(x);
            if !is_blocked(x) {
                init.extend(self.atom("open", &[&xn]));
            }
            for &y in map.neighbours(x) {
                init.extend(self.atom("link", &[&xn, &self.area(y)]));
            }
            if city.is_refuge(x) {
                init.extend(self.atom("is-refuge", &[&xn]));
            }
            if city.is_refuge(x) || city.is_hydrant(x) {
                init.extend(self.atom("water-source", &[&xn]));
            }
        }
        // Each target once, however many agents are after it.
        let mut told: BTreeSet<(u8, u32)> = BTreeSet::new();
        for s in situations {
            let key = match s.target {
                TargetState::Human { id, .. } => (0, id),
                TargetState::Road { road, .. } => (1, road.0),
                TargetState::Building { building, .. } => (2, building.0),
                TargetState::Area(a) => (3, a.0),
            };
            if told.insert(key) {
                init.extend(self.target_facts(s));
            }
            if let Some(c) = s.carrying.filter(|&c| !matches!(s.target, TargetState::Human { id, .. } if id == c)) {
                if told.insert((0, c)) {
                    init.extend(self.atom("unburied", &[&human_name(HumanKind::Civilian, c)]));
                }
            }
        }
        Problem {
            name: name(&format!("rescue-step{time}")),
            domain: name(&self.domain.ast.name.text),
            objects,
            init,
            assignments: Vec::new(),
            goal: Vec::new(),
            minimize_cost: false,
        }
    }

    /// What the centre knows of a target.
    fn target_facts(&self, s: &Situation) -> Vec<Atom> {
        let (city, map) = (self.city, &self.city.map);
        let near = |target: AreaIdx| std::iter::once(target).chain(map.neighbours(target).iter().copied());
        let mut facts = Vec::new();
        match s.target {
            TargetState::Human { id, kind, area, buried, aboard } => {
                let h = human_name(kind, id);
                if !aboard {
                    facts.extend(self.atom("human-at", &[&h, &self.area(area)]));
                    if city.is_refuge(area) {
                        facts.extend(self.atom("delivered", &[&h]));
                    }
                }
                facts.extend(self.atom(if buried { "buried" } else { "unburied" }, &[&h]));
            }
            TargetState::Road { road, debris } => {
                let r = self.area(road);
                facts.extend(self.atom(if debris { "debris" } else { "cleared" }, &[&r]));
                for x in near(road) {
                    facts.extend(self.atom("clear-reach", &[&self.area(x), &r]));
                }
            }
            TargetState::Building { building, burning } => {
                let b = self.area(building);
                facts.extend(self.atom(if burning { "burning" } else { "extinguished" }, &[&b]));
                for i in 0..map.areas().len() {
                    let x = AreaIdx(i as u32);
                    if in_reach(city, x, building) {
                        facts.extend(self.atom("in-reach", &[&self.area(x), &b]));
                    }
                }
            }
            TargetState::Area(area) => {
                let t = self.area(area);
                for x in near(area) {
                    facts.extend(self.atom("in-view", &[&self.area(x), &t]));
                }
            }
        }
        facts
    }

    /// The agent's own atoms and its goal.
    fn variant(&self, s: &Situation) -> Result<Variant, PlanError> {
        let mut init = Vec::new();
        let kind = match s.kind {
            HumanKind::AmbulanceTeam => "ambulance",
            HumanKind::FireBrigade => "brigade",
            HumanKind::PoliceForce => "police",
            HumanKind::Civilian => "civilian",
        };
        init.extend(self.atom(kind, &[]));
        let here = self.area(s.at);
        init.extend(self.atom("at", &[&here]));
        let dig = match s.target {
            TargetState::Human { area, aboard: false, .. } => Some(area),
            _ => None,
        };
        for a in std::iter::once(s.at).chain(dig) {
            if s.blocked.get(a.index()).copied().unwrap_or(false) {
                init.extend(self.atom("open", &[&self.area(a)]));
            }
        }
        match (s.kind, s.carrying) {
            (HumanKind::AmbulanceTeam, None) => init.extend(self.atom("empty", &[])),
            (HumanKind::AmbulanceTeam, Some(c)) => {
                init.extend(self.atom("carrying", &[&human_name(HumanKind::Civilian, c)]))
            }
            (HumanKind::FireBrigade, _) if s.water > 0 => init.extend(self.atom("has-water", &[])),
            _ => {}
        }
        init.sort_by_key(|a| a.to_string());
        init.dedup_by(|a, b| a.to_string() == b.to_string());
        let goal = self.goal(s)?;
        Ok(Variant { agent: s.agent, init, goal })
    }

    fn goal(&self, s: &Situation) -> Result<Vec<Literal>, PlanError> {
        let wanted: Vec<(&str, String)> = match s.target {
            TargetState::Human { id, kind, .. } => {
                let h = human_name(kind, id);
                let mut g = vec![("unburied", h.clone())];
                if matches!(s.goal, Goal::Rescue { deliver: true, .. }) {
                    g.push(("delivered", h));
                }
                g
            }
            TargetState::Road { road, .. } => vec![("cleared", self.area(road))],
            TargetState::Building { building, .. } => vec![("extinguished", self.area(building))],
            TargetState::Area(area) => vec![("seen", self.area(area))],
        };
        wanted
            .into_iter()
            .map(|(p, arg)| {
                self.atom(p, &[&arg]).map(Literal::Holds).ok_or_else(|| {
                    PlanError::Target(format!(
                        "the domain has no predicate `{p}`, which the goal {} needs",
                        s.goal.kind()
                    ))
                })
            })
            .collect()
    }
}
