//! Goal expansion: the plan of one agent for one goal, from what the command centre knows. The
//! built-in planner answers at once (a few A* and Dijkstra searches over the known passable
//! graph), an external PDDL planner can be asked instead ([`Planner::External`]), and every
//! plan is a list of ground PDDL actions ([`PlanStep`]) of the domain of [`pddl`], which
//! [`validate`] checks against the problem and [`execute`] carries out in the simulator.
//!
//! # The built-in planner
//!
//! Deterministic, from the centre's world only: where the agent last reported itself, its
//! water and whom it carries, the target's last known state, and the roads known blocked
//! (debris over `Params::impassable_share` of the road's area; roads never seen count as
//! passable). Paths are the simulator's own searches ([`sim::route`](crate::sim::route)) over
//! that knowledge: A* to one area, Dijkstra to the nearest of several. It answers well within a
//! step (the kernel's think time is 1 s): on the Kobe preset, over 944 goals of all kinds, a
//! plan takes 65 µs on average and 0.2 ms at most in a release build, 0.12 ms and 0.4 ms with
//! its PDDL problem. Per goal:
//!
//! - `rescue`: to the human's area, `rescue` if it is known buried, then, for a civilian to
//!   deliver, `load`, to the nearest refuge, `unload` (nothing to carry for one in a refuge
//!   already, and nowhere to go for one neither buried nor to deliver). An agent is dug out
//!   and left to act for itself: it is never loaded. An ambulance that must deliver
//!   but carries someone else first takes that one to the nearest refuge; one that already
//!   carries the civilian goes straight to a refuge.
//! - `clear`: to the nearest area from which the road can be cleared (the road or a
//!   neighbour), `clear`.
//! - `douse`: with an empty tank, to the refuge or hydrant that fills it soonest (walk and
//!   filling counted; one known blocked is left out, as it could not be left again), `refill`;
//!   then to the nearest road, refuge or centre within 50 m of the building (not a building
//!   that can burn: the fire spreads to its neighbours), `extinguish`.
//! - `scout`: to the nearest area from which the target is in view (itself or a neighbour),
//!   `look`.
//!
//! A goal that already holds as far as the centre knows (no debris known, no fire known, not
//! buried) gets the empty plan. Nothing here looks at the true world.
//!
//! # Executing a plan
//!
//! A [`Dispatcher`] gives an agent's command for each step from its plan, judging the plan's
//! steps through a [`View`]: the true world ([`Truth`]) or the command centre's knowledge
//! ([`CentreWorld`]). Each plan step is dispatched until its effect holds:
//! - a run of moves is walked along the plan's own path, as far as one step goes;
//! - the macro-actions `rescue`, `extinguish`, `refill` and `clear` are repeated until
//!   buriedness is 0, the fire is out, the tank is full, the debris is gone;
//! - `look` needs no command once the target is in view.
//!
//! A plan fails when a road on its way is seen blocked, or when a step can no longer succeed:
//! the human died, the building burnt out, the tank ran dry with the fire still burning.
//! The goal is then to be expanded again. [`execute`] runs a dispatcher over the true world in
//! a [`Simulation`], up to a step limit, and reports whether the goal holds. Other agents get
//! no commands, and the kernel's first `kernel.agents.ignoreuntil` steps are waited out.

use super::external;
use super::pddl::{self, Atom, Domain, Problem};
use crate::map::AreaIdx;
use crate::sim::city::distance;
use crate::sim::world::fieryness;
use crate::sim::{route, Action, CentreWorld, City, Command, HumanKind, Refusal, Simulation, World};
use std::collections::{HashMap, HashSet};
use std::fmt;

/// What an agent is to achieve.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Goal {
    /// An ambulance team digs out a buried human (entity id), civilian or agent, as RCRS
    /// allows; with `deliver` (civilians only), it then carries it to a refuge.
    Rescue { human: u32, deliver: bool },
    /// A police force clears a road's debris.
    Clear { road: AreaIdx },
    /// A fire brigade puts a building's fire out.
    Douse { building: AreaIdx },
    /// Any agent goes to see an area.
    Scout { area: AreaIdx },
}

/// The goal kinds, as [`Goal::kind`] and [`Goal::parse`] name them.
pub const GOAL_KINDS: [&str; 4] = ["rescue", "clear", "douse", "scout"];

impl Goal {
    pub fn kind(&self) -> &'static str {
        match self {
            Goal::Rescue { .. } => "rescue",
            Goal::Clear { .. } => "clear",
            Goal::Douse { .. } => "douse",
            Goal::Scout { .. } => "scout",
        }
    }

    /// The kind of agent the goal needs (`None`: any).
    pub fn agent_kind(&self) -> Option<HumanKind> {
        match self {
            Goal::Rescue { .. } => Some(HumanKind::AmbulanceTeam),
            Goal::Clear { .. } => Some(HumanKind::PoliceForce),
            Goal::Douse { .. } => Some(HumanKind::FireBrigade),
            Goal::Scout { .. } => None,
        }
    }

    /// A goal from its kind and its target's entity id (a human for `rescue`, a road for
    /// `clear`, a building for `douse`, any area for `scout`), as a command line gives them.
    pub fn parse(city: &City, kind: &str, target: u32, deliver: bool) -> Result<Goal, String> {
        let area = |what: &str, ok: fn(&crate::map::Area) -> bool| {
            let a = city.map.area_by_id(target).ok_or(format!("the map has no area {target}"))?;
            if ok(city.map.area(a)) {
                Ok(a)
            } else {
                Err(format!("area {target} is not a {what}"))
            }
        };
        Ok(match kind {
            "rescue" => Goal::Rescue { human: target, deliver },
            "clear" => Goal::Clear { road: area("road", |a| a.is_road())? },
            "douse" => Goal::Douse { building: area("building", |a| a.is_building())? },
            "scout" => Goal::Scout { area: area("area", |_| true)? },
            _ => return Err(format!("unknown goal kind {kind:?} (known: {})", GOAL_KINDS.join(", "))),
        })
    }

    /// The goal in words, entities by their ids: `rescue civilian 1200 and deliver it`.
    pub fn describe(&self, city: &City) -> String {
        let id = |a: AreaIdx| city.map.area(a).id;
        match *self {
            Goal::Rescue { human, deliver: false } => format!("rescue human {human}"),
            Goal::Rescue { human, deliver: true } => format!("rescue civilian {human} and deliver it"),
            Goal::Clear { road } => format!("clear road {}", id(road)),
            Goal::Douse { building } => format!("douse building {}", id(building)),
            Goal::Scout { area } => format!("scout area {}", id(area)),
        }
    }
}

/// One step of a plan: a ground PDDL action, `(move ambulance1302 road255 road256)`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PlanStep {
    pub name: String,
    pub args: Vec<String>,
}

impl PlanStep {
    pub fn new(name: &str, args: Vec<String>) -> PlanStep {
        PlanStep { name: name.into(), args }
    }

    /// A step from its text, `(name arg ...)` (case-insensitive, as PDDL is); `None` if it is
    /// not one.
    pub fn parse(text: &str) -> Option<PlanStep> {
        let inner = text.trim().strip_prefix('(')?.strip_suffix(')')?;
        let mut words = inner.split_whitespace().map(str::to_ascii_lowercase);
        let name = words.next()?;
        let args: Vec<String> = words.collect();
        let word = |w: &String| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        (word(&name) && args.iter().all(word)).then_some(PlanStep { name, args })
    }

    /// The entity id of the agent that takes the step (its first argument).
    pub fn agent(&self) -> Option<u32> {
        self.args.first().and_then(|a| pddl::parse_human(a))
    }

    /// The simulator's action that carries the step out (once; see [`execute`] for repeats).
    pub fn action(&self, city: &City) -> Result<Action, PlanError> {
        let agent = self.agent().ok_or_else(|| self.bad(0, "its first argument is no agent".into()))?;
        Op::of(city, agent, self).map(|op| op.action(city)).map_err(|reason| self.bad(0, reason))
    }

    fn bad(&self, index: usize, reason: String) -> PlanError {
        PlanError::BadStep { index, step: self.to_string(), reason }
    }
}

impl fmt::Display for PlanStep {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "({}", self.name)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        write!(f, ")")
    }
}

/// Why no plan came, or a plan could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the centre has no report of agent {0}")]
    UnknownAgent(u32),
    #[error("agent {agent} cannot act: it is {why}, as last known")]
    AgentCannotAct { agent: u32, why: &'static str },
    #[error("only {} can {goal}, and agent {agent} is {}", article(.needs), article(.kind))]
    WrongAgent { agent: u32, kind: &'static str, goal: &'static str, needs: &'static str },
    /// The target is unknown, of the wrong kind, or out of reach of the goal.
    #[error("{0}")]
    Target(String),
    #[error("no known passable path from area {from} to {to}")]
    NoPath { from: u32, to: String },
    #[error("{0}")]
    Io(String),
    #[error("the planner command is empty")]
    EmptyCommand,
    #[error("cannot run the planner `{command}`: {error}")]
    Spawn { command: String, error: String },
    #[error("the planner `{command}` gave no plan within {seconds} s and was stopped")]
    Timeout { command: String, seconds: f64 },
    #[error("the planner `{command}` failed ({status}){}", external::tail(.output))]
    Failed { command: String, status: String, output: String },
    #[error("the planner `{command}` gave no plan: none on its output and no plan file{}", external::tail(.output))]
    NoPlan { command: String, output: String },
    #[error("the planner `{command}` wrote a malformed plan step ({source_name}, line {line}): {text:?}")]
    Malformed { command: String, source_name: String, line: usize, text: String },
    #[error("plan step {index} {step}: {reason}")]
    BadStep { index: usize, step: String, reason: String },
    #[error("the plan of `{command}` is not valid: {invalid}")]
    Invalid { command: String, invalid: Invalid },
}

/// `an ambulance team`, `a police force`.
fn article(noun: &str) -> String {
    let an = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if an { "an" } else { "a" })
}

/// What the planner takes from the centre's world for one agent and goal.
pub(crate) struct Situation<'a> {
    pub city: &'a City,
    pub goal: Goal,
    pub agent: u32,
    pub kind: HumanKind,
    /// Where the agent last reported itself.
    pub at: AreaIdx,
    pub water: u32,
    pub carrying: Option<u32>,
    /// Per area: known to be impassable.
    pub blocked: std::borrow::Cow<'a, [bool]>,
    pub target: Target,
    /// The step of the agent's last report.
    pub time: u32,
}

/// The goal's target as the centre knows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// A human to dig out or deliver. `aboard`: this agent carries it (then `area` is the
    /// agent's).
    Human {
        id: u32,
        kind: HumanKind,
        area: AreaIdx,
        buried: bool,
        aboard: bool,
    },
    Road {
        road: AreaIdx,
        debris: bool,
    },
    Building {
        building: AreaIdx,
        burning: bool,
    },
    Area(AreaIdx),
}

impl<'a> Situation<'a> {
    /// `known_blocked`: the roads known blocked as area flags, when the caller keeps them
    /// (else worked out from `centre`).
    fn new(
        city: &'a City,
        centre: &CentreWorld,
        known_blocked: Option<&'a [bool]>,
        agent: u32,
        goal: &Goal,
    ) -> Result<Situation<'a>, PlanError> {
        let own = centre.agent(agent).ok_or(PlanError::UnknownAgent(agent))?;
        let (time, own) = (own.known_at, own.value);
        if own.hp == 0 {
            return Err(PlanError::AgentCannotAct { agent, why: "dead" });
        }
        if own.buriedness > 0 {
            return Err(PlanError::AgentCannotAct { agent, why: "buried" });
        }
        if let Some(needs) = goal.agent_kind().filter(|&k| k != own.kind) {
            return Err(PlanError::WrongAgent { agent, kind: own.kind.name(), goal: goal.kind(), needs: needs.name() });
        }
        let n = city.map.areas().len();
        let valid = |a: AreaIdx| {
            if a.index() < n {
                Ok(a)
            } else {
                Err(PlanError::Target(format!("the map has no area index {}", a.0)))
            }
        };
        let target = match *goal {
            Goal::Rescue { human, .. } if own.carrying == Some(human) => {
                Target::Human { id: human, kind: HumanKind::Civilian, area: own.area, buried: false, aboard: true }
            }
            Goal::Rescue { human, deliver } => {
                let h = centre
                    .human(human)
                    .ok_or_else(|| PlanError::Target(format!("the centre knows nothing of human {human}")))?
                    .value;
                if deliver && h.kind != HumanKind::Civilian {
                    return Err(PlanError::Target(format!(
                        "{human} is {}: only civilians are carried to a refuge",
                        article(h.kind.name())
                    )));
                }
                if !h.alive() {
                    return Err(PlanError::Target(format!("human {human} is dead, as last known")));
                }
                match h.carried_by {
                    Some(by) if by != agent => {
                        return Err(PlanError::Target(format!("civilian {human} is aboard ambulance {by}")));
                    }
                    // Seen aboard this agent by another, but not in its own newer report: the
                    // agent's own report says what it carries.
                    _ => {
                        Target::Human { id: human, kind: h.kind, area: h.area, buried: h.buriedness > 0, aboard: false }
                    }
                }
            }
            Goal::Clear { road } => {
                if !city.map.area(valid(road)?).is_road() {
                    return Err(PlanError::Target(format!("area {} is not a road", city.map.area(road).id)));
                }
                Target::Road { road, debris: centre.road(road).is_some_and(|k| k.value.debris() > 0) }
            }
            Goal::Douse { building } => {
                if city.slot(valid(building)?).is_none() {
                    return Err(PlanError::Target(format!("area {} is not a building", city.map.area(building).id)));
                }
                let burning = centre.building(building).is_some_and(|k| fieryness::on_fire(k.value.fieryness));
                Target::Building { building, burning }
            }
            Goal::Scout { area } => Target::Area(valid(area)?),
        };
        let blocked = match known_blocked {
            Some(b) if b.len() == n => std::borrow::Cow::Borrowed(b),
            _ => {
                let mut blocked = vec![false; n];
                for r in centre.blocked_roads(city) {
                    blocked[r.index()] = true;
                }
                std::borrow::Cow::Owned(blocked)
            }
        };
        Ok(Situation {
            city,
            goal: goal.clone(),
            agent,
            kind: own.kind,
            at: own.area,
            water: own.water,
            carrying: own.carrying,
            blocked,
            target,
            time,
        })
    }
}

/// Whether a brigade in area `x` reaches building `b` with its hose (the simulator's test),
/// from a road or a building that does not burn (a refuge, a centre): a fire spreads to the
/// buildings near it, and standing in a burning building hurts.
pub(crate) fn in_reach(city: &City, x: AreaIdx, b: AreaIdx) -> bool {
    let flammable = city.slot(x).is_some_and(|s| city.buildings[s as usize].flammable);
    !flammable && distance(city.position(x), city.position(b)) <= f64::from(city.settings.fire.extinguish_max_distance)
}

/// Whether an agent in `at` sees `area` whatever the walls: its own area and its neighbours.
fn in_view(city: &City, at: AreaIdx, area: AreaIdx) -> bool {
    at == area || city.map.neighbours(at).contains(&area)
}

/// A plan being written: the steps, where the agent is after them, and the areas they touch.
struct Builder<'s, 'c> {
    s: &'s Situation<'c>,
    /// Who reaches what, when the centre keeps it.
    reach: Option<&'c route::Reach>,
    me: String,
    at: AreaIdx,
    steps: Vec<PlanStep>,
    areas: Vec<AreaIdx>,
}

impl Builder<'_, '_> {
    fn name(&self, a: AreaIdx) -> String {
        pddl::area_name(self.s.city, a)
    }

    fn walk(&mut self, path: Vec<AreaIdx>) {
        for next in path {
            let step = PlanStep::new("move", vec![self.me.clone(), self.name(self.at), self.name(next)]);
            self.steps.push(step);
            self.at = next;
            self.areas.push(next);
        }
    }

    fn no_path(&self, to: String) -> PlanError {
        PlanError::NoPath { from: self.s.city.map.area(self.at).id, to }
    }

    /// A* to one area.
    fn go_to(&mut self, to: AreaIdx, what: &str) -> Result<(), PlanError> {
        let path = route::path(self.s.city, &self.s.blocked, self.at, to)
            .ok_or_else(|| self.no_path(format!("{what} (area {})", self.s.city.map.area(to).id)))?;
        self.walk(path);
        Ok(())
    }

    /// The way to `target` or beside it (one of its neighbours). When the centre's reach shows
    /// that none of them can be reached, it says so without searching the city: a search
    /// reaches what shares a component with its start, and the start's neighbours.
    fn go_beside(&mut self, what: &str, target: AreaIdx) -> Result<AreaIdx, PlanError> {
        let map = &self.s.city.map;
        if let Some(reach) = self.reach {
            let from = self.at;
            let may = |t: AreaIdx| reach.reaches(from, t) || map.neighbours(from).contains(&t);
            if !may(target) && !map.neighbours(target).iter().any(|&t| may(t)) {
                return Err(self.no_path(what.into()));
            }
        }
        self.go_nearest(what, |a| a == target || map.neighbours(target).contains(&a))
    }

    /// Dijkstra to the nearest of several areas.
    fn go_nearest(&mut self, what: &str, is_target: impl Fn(AreaIdx) -> bool) -> Result<AreaIdx, PlanError> {
        let (to, path) = route::nearest(self.s.city, &self.s.blocked, self.at, is_target)
            .ok_or_else(|| self.no_path(what.into()))?;
        self.walk(path);
        Ok(to)
    }

    /// The agent's area's name.
    fn here(&self) -> String {
        self.name(self.at)
    }

    /// An action by the agent, on `args` (its parameters after the agent), acting on `on`.
    fn act(&mut self, name: &str, args: Vec<String>, on: Option<AreaIdx>) {
        let mut all = vec![self.me.clone()];
        all.extend(args);
        self.steps.push(PlanStep::new(name, all));
        self.areas.extend(on);
    }
}

/// The built-in plan of `agent` for `goal`, from what the centre knows (see the module docs).
pub fn plan(city: &City, centre: &CentreWorld, agent: u32, goal: &Goal) -> Result<Vec<PlanStep>, PlanError> {
    built_in(city, centre, None, agent, goal).map(|(_, steps, _)| steps)
}

/// [`plan`], with the roads as the centre keeps them, so that a city of 100,000 buildings is
/// not gone through again for every plan, nor searched whole for a place out of reach.
pub fn plan_knowing(
    city: &City,
    centre: &CentreWorld,
    roads: route::KnownRoads,
    agent: u32,
    goal: &Goal,
) -> Result<Vec<PlanStep>, PlanError> {
    built_in(city, centre, Some(roads), agent, goal).map(|(_, steps, _)| steps)
}

/// The situation, the built-in plan, and the areas the plan goes through or acts on.
pub(crate) fn built_in<'c>(
    city: &'c City,
    centre: &CentreWorld,
    roads: Option<route::KnownRoads<'c>>,
    agent: u32,
    goal: &Goal,
) -> Result<(Situation<'c>, Vec<PlanStep>, Vec<AreaIdx>), PlanError> {
    let s = Situation::new(city, centre, roads.map(|r| r.blocked), agent, goal)?;
    let me = pddl::agent_name(s.kind, agent);
    let reach = roads.map(|r| r.reach);
    let mut b = Builder { s: &s, reach, me, at: s.at, steps: Vec::new(), areas: vec![s.at] };
    let map = &city.map;
    match s.target {
        Target::Human { id, kind, area, buried, aboard } => {
            let deliver = matches!(s.goal, Goal::Rescue { deliver: true, .. });
            let h = pddl::human_name(kind, id);
            if deliver {
                if let Some(other) = s.carrying.filter(|&o| o != id) {
                    b.go_nearest("a refuge, to set down the civilian aboard", |a| city.is_refuge(a))?;
                    b.act("unload", vec![pddl::human_name(HumanKind::Civilian, other), b.here()], None);
                }
            }
            if !aboard && (buried || deliver) {
                b.go_to(area, &format!("{} {id}", kind.name()))?;
                if buried {
                    b.act("rescue", vec![h.clone(), b.here()], None);
                }
                if deliver && !city.is_refuge(area) {
                    b.act("load", vec![h.clone(), b.here()], None);
                }
            }
            if deliver && (aboard || !city.is_refuge(area)) {
                b.go_nearest("a refuge", |a| city.is_refuge(a))?;
                b.act("unload", vec![h, b.here()], None);
            }
        }
        Target::Road { road, debris: true } => {
            b.go_beside(&format!("road {} or beside it", map.area(road).id), road)?;
            b.act("clear", vec![b.here(), b.name(road)], Some(road));
        }
        Target::Building { building, burning: true } => {
            if s.water == 0 {
                let path = water(&s).ok_or_else(|| b.no_path("a refuge or hydrant".into()))?;
                b.walk(path);
                b.act("refill", vec![b.here()], None);
            }
            let what = format!("within reach of building {}", map.area(building).id);
            b.go_nearest(&what, |a| in_reach(city, a, building))?;
            b.act("extinguish", vec![b.here(), b.name(building)], Some(building));
        }
        Target::Area(area) => {
            b.go_beside(&format!("area {} or beside it", map.area(area).id), area)?;
            b.act("look", vec![b.here(), b.name(area)], Some(area));
        }
        // Known to hold already: nothing to do.
        Target::Road { debris: false, .. } | Target::Building { burning: false, .. } => {}
    }
    // The problem names the target's area even when there is nothing to do.
    let (steps, mut areas) = (b.steps, b.areas);
    areas.push(match s.target {
        Target::Human { area, .. } | Target::Area(area) => area,
        Target::Road { road, .. } => road,
        Target::Building { building, .. } => building,
    });
    Ok((s, steps, areas))
}

/// The way to the water source that fills an empty tank soonest: the nearest refuge or the
/// nearest hydrant, by the steps to walk there (`Params::move_distance` a step) and to fill up
/// (`fire.tank.refill_rate` a step in a refuge, `refill_hydrant_rate` on a hydrant: a hydrant
/// next door can take longer than a refuge down the road). A source known blocked is left out:
/// it could be entered, not left again.
fn water(s: &Situation) -> Option<Vec<AreaIdx>> {
    let (city, fire) = (s.city, &s.city.settings.fire);
    let usable = |a: AreaIdx| !s.blocked[a.index()] || a == s.at;
    let step = u64::from(city.params.move_distance.max(1));
    let options = [(true, fire.refill_rate), (false, fire.refill_hydrant_rate)].map(|(refuge, rate)| {
        let is = |a: AreaIdx| usable(a) && if refuge { city.is_refuge(a) } else { city.is_hydrant(a) };
        route::nearest(city, &s.blocked, s.at, is).map(|(_, path)| {
            let walk = route::length(city, s.at, &path).div_ceil(step);
            (walk + u64::from(fire.tank_maximum).div_ceil(u64::from(rate.max(1))), path)
        })
    });
    options.into_iter().flatten().min_by_key(|(steps, _)| *steps).map(|(_, path)| path)
}

/// Which planner expands goals.
#[derive(Debug, Clone, PartialEq)]
pub enum Planner {
    BuiltIn,
    External(external::External),
}

/// A goal expanded: its PDDL problem and a plan for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Expansion {
    pub problem: Problem,
    pub plan: Vec<PlanStep>,
}

/// Expands `goal` for `agent` with `planner`. An external planner is given the domain and
/// problem as files in its directory, and its plan is validated against the problem before it
/// is returned. The problem's areas come from the built-in route (see [`pddl`]), so a goal the
/// built-in planner finds no route for is not given to an external one either.
pub fn expand(
    city: &City,
    centre: &CentreWorld,
    agent: u32,
    goal: &Goal,
    planner: &Planner,
) -> Result<Expansion, PlanError> {
    let (s, plan, areas) = built_in(city, centre, None, agent, goal)?;
    let problem = pddl::problem_of(&s, &areas);
    match planner {
        Planner::BuiltIn => Ok(Expansion { problem, plan }),
        Planner::External(e) => {
            let (domain_path, problem_path) = pddl::write_files(&problem, &e.dir)?;
            let plan = external::plan(&e.command, &domain_path, &problem_path, e.timeout)?;
            validate(&pddl::domain(), &problem, &plan)
                .map_err(|invalid| PlanError::Invalid { command: e.command.clone(), invalid })?;
            Ok(Expansion { problem, plan })
        }
    }
}

/// Why a plan is not a plan of a problem: a step whose action, arguments or precondition fail
/// (`step` is its index), or a goal that does not hold at the end (`step` is `None`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {reason}", match (step, text) { (Some(i), Some(t)) => format!("step {i} {t}"), _ => "after the plan".to_string() })]
pub struct Invalid {
    pub step: Option<usize>,
    pub text: Option<String>,
    pub reason: String,
}

/// Checks a plan symbolically: from the problem's initial state, each step's action exists,
/// its arguments are objects of the right types and its preconditions hold; its effects are
/// applied (deletes, then adds, as STRIPS has it); at the end the goal holds.
pub fn validate(domain: &Domain, problem: &Problem, plan: &[PlanStep]) -> Result<(), Invalid> {
    let objects: HashMap<&str, &str> = problem.objects.iter().map(|o| (o.name.as_str(), o.ty.as_str())).collect();
    let mut state: HashSet<Atom> = problem.init.iter().cloned().collect();
    for (i, step) in plan.iter().enumerate() {
        let fail = |reason: String| Invalid { step: Some(i), text: Some(step.to_string()), reason };
        let schema =
            domain.action(&step.name).ok_or_else(|| fail(format!("the domain has no action {}", step.name)))?;
        if step.args.len() != schema.params.len() {
            return Err(fail(format!(
                "{} takes {} arguments, not {}",
                schema.name,
                schema.params.len(),
                step.args.len()
            )));
        }
        let mut binding: HashMap<&str, &str> = HashMap::new();
        for (p, a) in schema.params.iter().zip(&step.args) {
            let ty = objects.get(a.as_str()).ok_or_else(|| fail(format!("the problem has no object {a}")))?;
            if !domain.is_a(ty, &p.ty) {
                return Err(fail(format!("{a} is a {ty}, not a {}", p.ty)));
            }
            binding.insert(&p.name, a);
        }
        let ground = |atom: &Atom| Atom {
            predicate: atom.predicate.clone(),
            args: atom.args.iter().map(|v| binding.get(v.as_str()).map_or(v.clone(), |o| o.to_string())).collect(),
        };
        if let Some(missing) = schema.precondition.iter().map(ground).find(|p| !state.contains(p)) {
            return Err(fail(format!("its precondition {missing} does not hold")));
        }
        for d in &schema.delete {
            state.remove(&ground(d));
        }
        state.extend(schema.add.iter().map(ground));
    }
    match problem.goal.iter().find(|g| !state.contains(g)) {
        Some(g) => Err(Invalid { step: None, text: None, reason: format!("the goal {g} does not hold") }),
        None => Ok(()),
    }
}

/// A plan step as the simulator's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Move { to: AreaIdx },
    Rescue { human: u32 },
    Load { civilian: u32 },
    Unload { civilian: u32, at: AreaIdx },
    Extinguish { building: AreaIdx },
    Refill,
    Clear { road: AreaIdx },
    Look { area: AreaIdx },
}

impl Op {
    /// The step of `agent`, checked: its action and arity, its agent, its areas and humans.
    fn of(city: &City, agent: u32, step: &PlanStep) -> Result<Op, String> {
        let arity = match step.name.as_str() {
            "refill" => 2,
            "move" | "rescue" | "load" | "unload" | "extinguish" | "clear" | "look" => 3,
            other => return Err(format!("the domain has no action {other}")),
        };
        if step.args.len() != arity {
            return Err(format!("{} takes {arity} arguments, not {}", step.name, step.args.len()));
        }
        if step.agent() != Some(agent) {
            return Err(format!("it is not a step of agent {agent}"));
        }
        let area = |i: usize| pddl::parse_area(city, &step.args[i]).ok_or(format!("{} is no area", step.args[i]));
        let human = || pddl::parse_human(&step.args[1]).ok_or(format!("{} is no human", step.args[1]));
        Ok(match step.name.as_str() {
            "move" => Op::Move { to: area(2)? },
            "rescue" => Op::Rescue { human: human()? },
            "load" => Op::Load { civilian: human()? },
            "unload" => Op::Unload { civilian: human()?, at: area(2)? },
            "extinguish" => Op::Extinguish { building: area(2)? },
            "refill" => Op::Refill,
            "clear" => Op::Clear { road: area(2)? },
            _ => Op::Look { area: area(2)? },
        })
    }

    fn action(self, city: &City) -> Action {
        match self {
            Op::Move { to } => Action::Move { to },
            Op::Rescue { human } => Action::Rescue { human },
            Op::Load { civilian } => Action::Load { human: civilian },
            Op::Unload { .. } => Action::Unload,
            Op::Extinguish { building } => {
                Action::Extinguish { building, water: city.settings.fire.extinguish_max_sum }
            }
            Op::Clear { road } => Action::Clear { road },
            Op::Refill | Op::Look { .. } => Action::Rest,
        }
    }

    /// Whether the step's effect holds for `agent` as `view` sees the world; an error when it
    /// never will.
    fn holds(self, city: &City, view: &dyn View, agent: u32) -> Result<bool, String> {
        let me = view.agent(agent).ok_or(format!("nothing is known of agent {agent}"))?;
        let human = |id: u32| {
            let h = view.human(id).ok_or(format!("nothing is known of human {id}"))?;
            if h.alive {
                Ok(h)
            } else {
                Err(format!("human {id} died"))
            }
        };
        Ok(match self {
            Op::Move { to } => me.area == to,
            Op::Rescue { human: id } => human(id)?.buriedness == 0,
            Op::Load { civilian } => human(civilian)?.carried_by == Some(agent),
            Op::Unload { civilian, at } => {
                let h = human(civilian)?;
                h.carried_by.is_none() && h.area == at
            }
            Op::Extinguish { building } => match view.fieryness(building) {
                Some(fieryness::BURNT_OUT) => return Err(format!("building {} burnt out", city.map.area(building).id)),
                Some(level) if !fieryness::on_fire(level) => true,
                _ if me.water == 0 => {
                    return Err("the tank ran dry with the fire still burning: expand the goal again".into())
                }
                _ => false,
            },
            Op::Refill => me.water >= city.settings.fire.tank_maximum,
            Op::Clear { road } => view.debris(road) == Some(0),
            Op::Look { area } => in_view(city, me.area, area),
        })
    }
}

/// What judging a plan step needs to know of the world: the true world (for tests and
/// experiments) or the command centre's knowledge of it ([`CentreWorld`]), so that one
/// [`Dispatcher`] serves both.
pub trait View {
    /// An agent's place, water and passenger.
    fn agent(&self, id: u32) -> Option<AgentFacts>;
    fn human(&self, id: u32) -> Option<HumanFacts>;
    /// `None` while unknown.
    fn fieryness(&self, building: AreaIdx) -> Option<u8>;
    /// m² of debris on a road; `None` while unknown.
    fn debris(&self, road: AreaIdx) -> Option<u64>;

    /// Whether debris is known to make an area impassable (`Params::impassable_share`).
    fn blocked(&self, city: &City, area: AreaIdx) -> bool {
        self.debris(area).is_some_and(|d| city.impassable(area, d))
    }
}

/// What a view tells of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AgentFacts {
    pub area: AreaIdx,
    pub water: u32,
    /// The entity id of the human it carries.
    pub carrying: Option<u32>,
}

/// What a view tells of a human.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HumanFacts {
    pub alive: bool,
    pub buriedness: u32,
    pub area: AreaIdx,
    /// The entity id of the ambulance carrying it.
    pub carried_by: Option<u32>,
}

/// The true world, as a [`View`].
#[derive(Clone, Copy)]
pub struct Truth<'a> {
    pub city: &'a City,
    pub world: &'a World,
}

impl View for Truth<'_> {
    fn agent(&self, id: u32) -> Option<AgentFacts> {
        let w = self.world;
        let h = &w.humans[w.human_index(id)?];
        let carrying = h.carrying.and_then(|c| w.humans.get(c as usize)).map(|c| c.id);
        Some(AgentFacts { area: h.area, water: h.water, carrying })
    }

    fn human(&self, id: u32) -> Option<HumanFacts> {
        let w = self.world;
        let h = &w.humans[w.human_index(id)?];
        let carried_by = h.carried_by.and_then(|c| w.humans.get(c as usize)).map(|c| c.id);
        Some(HumanFacts { alive: h.alive(), buriedness: h.buriedness, area: h.area, carried_by })
    }

    fn fieryness(&self, building: AreaIdx) -> Option<u8> {
        self.city.slot(building).map(|s| self.world.building(s).fieryness)
    }

    fn debris(&self, road: AreaIdx) -> Option<u64> {
        (road.index() < self.city.map.areas().len()).then(|| u64::from(self.world.debris(road)))
    }
}

/// The command centre's knowledge, as a [`View`]: what it was last told.
impl View for CentreWorld {
    fn agent(&self, id: u32) -> Option<AgentFacts> {
        let own = &CentreWorld::agent(self, id)?.value;
        Some(AgentFacts { area: own.area, water: own.water, carrying: own.carrying })
    }

    fn human(&self, id: u32) -> Option<HumanFacts> {
        let h = &CentreWorld::human(self, id)?.value;
        Some(HumanFacts { alive: h.alive(), buriedness: h.buriedness, area: h.area, carried_by: h.carried_by })
    }

    fn fieryness(&self, building: AreaIdx) -> Option<u8> {
        self.building(building).map(|k| k.value.fieryness)
    }

    fn debris(&self, road: AreaIdx) -> Option<u64> {
        self.road(road).map(|k| k.value.debris())
    }
}

/// Why a plan can no longer be carried out: the goal is to be expanded again.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Broken {
    /// A road on the plan's way is known blocked.
    #[error("{0}")]
    Blocked(String),
    /// A step can no longer succeed: its human died, its building burnt out, the tank ran dry.
    #[error("{0}")]
    Impossible(String),
}

/// Carries a plan out step by step for one agent: each call gives the agent's command for the
/// world as a [`View`] sees it, skipping the steps whose effect holds. A run of moves is walked
/// along the plan's path, as far as one step goes (the agent may have got further: the areas
/// of the run it is in are skipped); macro-actions repeat until their effect holds.
#[derive(Debug, Clone)]
pub struct Dispatcher {
    agent: u32,
    /// Shared, so that a dispatcher is copied cheaply (a run under the trainer keeps every
    /// agent's before each step).
    plan: std::sync::Arc<[PlanStep]>,
    ops: std::sync::Arc<[Op]>,
    next: usize,
}

impl Dispatcher {
    /// Checks every step: an error when one is not this agent's step of the rescue domain.
    pub fn new(city: &City, agent: u32, plan: &[PlanStep]) -> Result<Dispatcher, PlanError> {
        let ops = plan
            .iter()
            .enumerate()
            .map(|(i, s)| Op::of(city, agent, s).map_err(|reason| s.bad(i, reason)))
            .collect::<Result<Vec<Op>, PlanError>>()?;
        Ok(Dispatcher { agent, plan: plan.into(), ops: ops.into(), next: 0 })
    }

    /// Plan steps whose effect was reached.
    pub fn done(&self) -> usize {
        self.next
    }

    pub fn plan(&self) -> &[PlanStep] {
        &self.plan
    }

    /// The command for this step: `Ok(None)` when the plan is carried out, an error (with the
    /// step) when a road on the way is known blocked or a step can no longer succeed.
    pub fn next(&mut self, city: &City, view: &dyn View) -> Result<Option<Action>, Broken> {
        let me = view
            .agent(self.agent)
            .ok_or_else(|| Broken::Impossible(format!("nothing is known of agent {}", self.agent)))?;
        while self.next < self.ops.len() {
            let i = self.next;
            if let Op::Move { .. } = self.ops[i] {
                let end = i + self.ops[i..].iter().take_while(|o| matches!(o, Op::Move { .. })).count() - 1;
                if let Some(k) = (i..=end).rev().find(|&k| self.ops[k] == Op::Move { to: me.area }) {
                    self.next = k + 1;
                    continue;
                }
                // A road on the way now known blocked (but the last, which may be entered)
                // makes the plan fail: the goal is to be expanded again around it.
                if let Some(Op::Move { to }) = self.ops[i..end].iter().find(|o| match o {
                    Op::Move { to } => view.blocked(city, *to),
                    _ => false,
                }) {
                    let id = city.map.area(*to).id;
                    return Err(Broken::Blocked(format!(
                        "plan step {i} {}: road {id} on the way is blocked",
                        self.plan[i]
                    )));
                }
                // Along the plan's own path, as far as one step walks: a road found blocked on
                // the way is then seen, and the goal can be expanded again around it.
                let mut at = me.area;
                let mut walked = 0;
                let mut to = i;
                for k in i..=end {
                    let Op::Move { to: next } = self.ops[k] else { break };
                    walked += route::length(city, at, &[next]);
                    if walked > u64::from(city.params.move_distance) && k > i {
                        break;
                    }
                    (at, to) = (next, k);
                }
                return Ok(Some(self.ops[to].action(city)));
            }
            match self.ops[i].holds(city, view, self.agent) {
                Ok(true) => self.next += 1,
                Ok(false) => return Ok(Some(self.ops[i].action(city))),
                Err(reason) => return Err(Broken::Impossible(format!("plan step {i} {}: {reason}", self.plan[i]))),
            }
        }
        Ok(None)
    }
}

/// What carrying out a plan did.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Execution {
    /// The goal holds in the true world at the end.
    pub achieved: bool,
    /// Plan steps whose effect was reached.
    pub done: usize,
    /// Simulation steps taken.
    pub steps: u32,
    /// Commands given.
    pub commands: u32,
    /// Commands the simulator refused (execution stops at the first).
    pub refusals: Vec<Refusal>,
    /// Why execution stopped before the plan's end.
    pub stopped: Option<String>,
}

/// Carries out `plan` for `agent` in `sim`, for at most `max_steps` simulation steps (see the
/// module docs). An error when a step is not one of this agent's steps of the rescue domain.
pub fn execute(
    sim: &mut Simulation,
    agent: u32,
    goal: &Goal,
    plan: &[PlanStep],
    max_steps: u32,
) -> Result<Execution, PlanError> {
    let city = sim.shared_city();
    let mut dispatcher = Dispatcher::new(&city, agent, plan)?;
    let me = sim.world().human_index(agent).ok_or(PlanError::UnknownAgent(agent))?;
    let mut ex = Execution::default();
    loop {
        let world = sim.world();
        if ex.steps >= max_steps {
            if dispatcher.done() < plan.len() {
                let i = dispatcher.done();
                ex.stopped = Some(format!("the limit of {max_steps} steps came at plan step {i} {}", plan[i]));
            }
            break;
        }
        if world.time < city.settings.kernel.ignore_until {
            // The kernel drops the commands of the first steps: wait them out.
            sim.step(&[]);
            ex.steps += 1;
            continue;
        }
        let h = &world.humans[me];
        if !h.can_act() {
            if dispatcher.done() < plan.len() {
                let why = if h.alive() { "buried" } else { "dead" };
                ex.stopped = Some(format!("agent {agent} can no longer act ({why})"));
            }
            break;
        }
        let action = match dispatcher.next(&city, &Truth { city: &city, world }) {
            Ok(Some(action)) => action,
            Ok(None) => break,
            Err(reason) => {
                ex.stopped = Some(reason.to_string());
                break;
            }
        };
        let refusals = sim.step(&[Command { agent, action }]);
        ex.steps += 1;
        ex.commands += 1;
        if let Some(r) = refusals.first() {
            let i = dispatcher.done();
            ex.stopped = Some(format!("the simulator refused plan step {i} {}: {}", plan[i], r.reason));
            ex.refusals = refusals;
            break;
        }
    }
    ex.done = dispatcher.done();
    ex.achieved = achieved(&city, sim.world(), agent, goal);
    Ok(ex)
}

/// Whether `goal` holds in the true world: the human alive and unburied (and in a refuge,
/// not aboard, with delivery), the road without debris, the building neither on fire nor
/// burnt out, the area in view of `agent`.
pub fn achieved(city: &City, world: &World, agent: u32, goal: &Goal) -> bool {
    let human = |id: u32| world.human_index(id).map(|i| &world.humans[i]);
    match *goal {
        Goal::Rescue { human: id, deliver } => human(id).is_some_and(|h| {
            h.alive() && h.buriedness == 0 && (!deliver || (h.carried_by.is_none() && city.is_refuge(h.area)))
        }),
        Goal::Clear { road } => road.index() < city.map.areas().len() && world.debris(road) == 0,
        Goal::Douse { building } => city.slot(building).is_some_and(|s| {
            let level = world.building(s).fieryness;
            !fieryness::on_fire(level) && level != fieryness::BURNT_OUT
        }),
        Goal::Scout { area } => human(agent).is_some_and(|h| in_view(city, h.area, area)),
    }
}
