//! The PDDL problems of one step, for the rescue domain ([`RescueDomain`]), from what the centre
//! knows and never from the true world. They share one part and differ only in their initial
//! states and goals ([`Variant`]), so that they are grounded once. The shared part is itself in
//! two: what never changes, the same every step ([`base`], made once for a city), and what the
//! step adds to it ([`StepProblems::objects`] and [`StepProblems::init`]).
//!
//! The base is the map: every area as an object (`road255`, `building300`), `(link ?x ?y)` for
//! every link, `(is-refuge ?x)` and `(water-source ?x)` (refuges and hydrants), and `(open ?x)`
//! for every area. The step leaves out ([`StepProblems::without`]) the `(open ?x)` of the areas
//! known blocked (a road covered at `Params::impassable_share` or more, the simulator's rule;
//! roads never seen count as open), and adds what its goals are about:
//! - every human a goal of the step is about or an agent carries as an object
//!   (`civilian1200`, `ambulance1302`);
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
//!
//! A target's static facts (where it is reached, cleared or seen from) hold whatever becomes of
//! it, so they join the base for good ([`StepProblems::statics`]), and a step's problems carry
//! those of earlier steps' targets too ([`StaticTarget`]): a grounding made for the earlier
//! steps then extends to this one, adding only the new targets' facts.

use super::domain::{ground_atom, nowhere, RescueDomain};
use super::names::{agent_type, area_name, human_name};
use super::situation::{in_reach, Situation, TargetState};
use super::step::PlanError;
use crate::goal::Goal;
use crate::known::CentreWorld;
use pddl_planner::ast::{Atom, Literal, Name, Problem, Typed};
use rescue_world::map::AreaIdx;
use rescue_world::sim::{City, HumanKind};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// The part of every step's problems that never changes: the map (see the module docs).
pub fn base(city: &City, domain: &RescueDomain) -> Problem {
    let w = Writer { city, domain };
    let map = &city.map;
    let mut objects = Vec::with_capacity(map.areas().len());
    for ty in ["road", "building"] {
        for (i, a) in map.areas().iter().enumerate() {
            if (ty == "building") == a.is_building() {
                objects.push(Typed { name: name(&w.area(AreaIdx(i as u32))), ty: name(ty) });
            }
        }
    }
    let mut init = Vec::new();
    for i in 0..map.areas().len() {
        let x = AreaIdx(i as u32);
        let xn = w.area(x);
        init.extend(w.atom("open", &[&xn]));
        for &y in map.neighbours(x) {
            init.extend(w.atom("link", &[&xn, &w.area(y)]));
        }
        if city.is_refuge(x) {
            init.extend(w.atom("is-refuge", &[&xn]));
        }
        if city.is_refuge(x) || city.is_hydrant(x) {
            init.extend(w.atom("water-source", &[&xn]));
        }
    }
    Problem {
        name: name("rescue"),
        domain: name(&domain.ast.name.text),
        objects,
        init,
        assignments: Vec::new(),
        goal: Vec::new(),
        minimize_cost: false,
    }
}

/// An agent of every kind in every area, empty-handed and with water: what a grounding made
/// before the first step reaches from, so that the step has only its targets to add.
pub fn anywhere(city: &City, domain: &RescueDomain) -> Vec<Atom> {
    let w = Writer { city, domain };
    let mut atoms: Vec<Atom> =
        ["ambulance", "brigade", "police", "empty", "has-water"].iter().filter_map(|p| w.atom(p, &[])).collect();
    for i in 0..city.map.areas().len() {
        atoms.extend(w.atom("at", &[&w.area(AreaIdx(i as u32))]));
    }
    atoms
}

/// One agent's part of a step's problems: its own initial atoms, and its goal.
#[derive(Debug, Clone)]
pub struct Variant {
    pub agent: u32,
    pub init: Vec<Atom>,
    pub goal: Vec<Literal>,
}

/// A target by what its static facts are about: a road to clear, a building to put out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum StaticTarget {
    Road(AreaIdx),
    Building(AreaIdx),
}

impl StaticTarget {
    fn of(target: &TargetState) -> Option<StaticTarget> {
        match *target {
            TargetState::Human { .. } => None,
            TargetState::Road { road, .. } => Some(StaticTarget::Road(road)),
            TargetState::Building { building, .. } => Some(StaticTarget::Building(building)),
            // Where an area is seen from is written every step, not for good: `look` needs
            // nothing else, so a grounding holding it for good would let an agent look at
            // areas that are no step's target, and plans would depend on the steps before.
            TargetState::Area(_) => None,
        }
    }
}

/// The problems of one step: the common part, and each agent's.
#[derive(Debug, Clone)]
pub struct StepProblems {
    /// The agents and goals they were made for, in order.
    pub goals: Vec<(u32, Goal)>,
    /// The part that never changes ([`base`]); the targets' static facts, which join it for
    /// good, and which of them are new this step; what the step adds to it, and its atoms
    /// the step leaves out.
    pub base: Arc<Problem>,
    pub statics: BTreeMap<StaticTarget, Arc<[Atom]>>,
    pub new_statics: Vec<StaticTarget>,
    pub objects: Vec<Typed>,
    pub init: Vec<Atom>,
    pub without: Vec<Atom>,
    pub time: u32,
    /// In the order of the situations they were made from; `Err` for a goal the domain cannot
    /// state.
    pub variants: Vec<Result<Variant, PlanError>>,
}

impl StepProblems {
    /// Whether these are the problems of a step at `time` that has one of `agent` pursuing
    /// `goal`.
    pub fn have(&self, time: u32, agent: u32, goal: &Goal) -> bool {
        self.time == time && self.goals.iter().any(|(a, g)| *a == agent && g == goal)
    }

    /// The problems of each agent pursuing its goal, from what the centre knows at `time`;
    /// `blocked`: the roads known blocked as area flags, when the caller keeps them. A variant
    /// is an error when its agent cannot act or its goal cannot be planned for. The static
    /// facts of the targets in `earlier` are kept, and only the new targets' written. `base` is
    /// [`base`] of the city and domain.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        city: &City,
        domain: &RescueDomain,
        base: Arc<Problem>,
        known: &CentreWorld,
        blocked: Option<&[bool]>,
        goals: &[(u32, Goal)],
        time: u32,
        earlier: &BTreeMap<StaticTarget, Arc<[Atom]>>,
    ) -> StepProblems {
        let situations: Vec<Result<Situation, PlanError>> =
            goals.iter().map(|(agent, goal)| Situation::new(city, known, blocked, *agent, goal)).collect();
        let ok: Vec<&Situation> = situations.iter().flatten().collect();
        let w = Writer { city, domain };
        let mut statics = earlier.clone();
        let mut new_statics = Vec::new();
        for t in ok.iter().filter_map(|s| StaticTarget::of(&s.target)) {
            if let std::collections::btree_map::Entry::Vacant(e) = statics.entry(t) {
                e.insert(w.static_facts(t).into());
                new_statics.push(t);
            }
        }
        let (objects, init, without) = w.additions(&ok);
        let variants = situations.into_iter().map(|s| s.and_then(|s| w.variant(&s))).collect();
        StepProblems { goals: goals.to_vec(), base, statics, new_statics, objects, init, without, time, variants }
    }

    /// The problems of no goal: the base alone, as at the start.
    pub fn none(base: Arc<Problem>) -> StepProblems {
        StepProblems {
            goals: Vec::new(),
            base,
            statics: BTreeMap::new(),
            new_statics: Vec::new(),
            objects: Vec::new(),
            init: Vec::new(),
            without: Vec::new(),
            time: 0,
            variants: Vec::new(),
        }
    }

    /// The static facts of the targets new this step.
    pub fn new_static_facts(&self) -> Vec<Atom> {
        self.new_statics.iter().flat_map(|t| self.statics[t].iter().cloned()).collect()
    }

    /// The static facts of every target.
    pub fn static_facts(&self) -> Vec<Atom> {
        self.statics.values().flat_map(|f| f.iter().cloned()).collect()
    }

    /// Variant `i` as a problem of its own, as a planner would be given it.
    pub fn problem(&self, i: usize) -> Option<Problem> {
        let v = self.variants.get(i)?.as_ref().ok()?;
        let mut p = (*self.base).clone();
        p.name = name(&format!("rescue-step{}-{}", self.time, v.agent));
        p.objects.splice(0..0, self.objects.iter().cloned());
        let left_out: BTreeSet<String> = self.without.iter().map(Atom::to_string).collect();
        p.init.retain(|a| !left_out.contains(&a.to_string()));
        let mut own: Vec<Atom> = v.init.iter().chain(&self.init).cloned().collect();
        own.extend(self.static_facts());
        p.init.splice(0..0, own);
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
        self.domain.declares(predicate).then(|| ground_atom(predicate, args.iter().copied()))
    }

    fn area(&self, a: AreaIdx) -> String {
        area_name(self.city, a)
    }

    /// What a step adds to the base (its humans, its targets' facts but the static ones) and
    /// leaves out of it (the areas known blocked).
    fn additions(&self, situations: &[&Situation]) -> (Vec<Typed>, Vec<Atom>, Vec<Atom>) {
        let map = &self.city.map;
        let blocked = situations.first().map(|s| &s.blocked[..]);
        let is_blocked = |a: AreaIdx| blocked.is_some_and(|b| b.get(a.index()).copied().unwrap_or(false));
        let mut humans: BTreeMap<u32, HumanKind> = BTreeMap::new();
        for s in situations {
            if let TargetState::Human { id, kind, .. } = s.target {
                humans.insert(id, kind);
            }
            if let Some(c) = s.carrying {
                humans.insert(c, HumanKind::Civilian);
            }
        }
        let objects = humans
            .iter()
            .map(|(&id, &kind)| Typed { name: name(&human_name(kind, id)), ty: name(agent_type(kind)) })
            .collect();
        let mut without = Vec::new();
        for i in 0..map.areas().len() {
            let x = AreaIdx(i as u32);
            if is_blocked(x) {
                without.extend(self.atom("open", &[&self.area(x)]));
            }
        }
        let mut init = Vec::new();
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
        (objects, init, without)
    }

    /// What the centre knows of a target, but its static facts.
    fn target_facts(&self, s: &Situation) -> Vec<Atom> {
        let city = self.city;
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
                facts.extend(self.atom(if debris { "debris" } else { "cleared" }, &[&self.area(road)]));
            }
            TargetState::Building { building, burning } => {
                facts.extend(self.atom(if burning { "burning" } else { "extinguished" }, &[&self.area(building)]));
            }
            TargetState::Area(area) => {
                let t = self.area(area);
                let near = std::iter::once(area).chain(self.city.map.neighbours(area).iter().copied());
                for x in near {
                    facts.extend(self.atom("in-view", &[&self.area(x), &t]));
                }
            }
        }
        facts
    }

    /// Where a target is reached from: cleared from a road and its neighbours, put out from
    /// every area within `fire.extinguish.max-distance` that is a road or does not burn.
    fn static_facts(&self, target: StaticTarget) -> Vec<Atom> {
        let (city, map) = (self.city, &self.city.map);
        let near = |target: AreaIdx| std::iter::once(target).chain(map.neighbours(target).iter().copied());
        let mut facts = Vec::new();
        match target {
            StaticTarget::Road(road) => {
                let r = self.area(road);
                for x in near(road) {
                    facts.extend(self.atom("clear-reach", &[&self.area(x), &r]));
                }
            }
            StaticTarget::Building(building) => {
                let b = self.area(building);
                for i in 0..map.areas().len() {
                    let x = AreaIdx(i as u32);
                    if in_reach(city, x, building) {
                        facts.extend(self.atom("in-reach", &[&self.area(x), &b]));
                    }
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
