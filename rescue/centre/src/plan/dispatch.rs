//! A [`Dispatcher`] gives an agent's command for each step from its plan, judging the plan's
//! steps by their [`Facts`]: the true world ([`Truth`]) or the command centre's knowledge
//! ([`CentreWorld`]). Each plan step is dispatched until its effect holds:
//! - a run of moves is walked along the plan's own path, as far as one step goes;
//! - the macro-actions `rescue`, `extinguish`, `refill` and `clear` are repeated until
//!   buriedness is 0, the fire is out, the tank is full, the debris is gone;
//! - `look` needs no command once the target is in facts.
//!
//! A plan fails when a road on its way is seen blocked, or when a step can no longer succeed:
//! the human died, the building burnt out, the tank ran dry with the fire still burning.
//! The goal is then to be expanded again. [`execute`] runs a dispatcher over the true world in
//! a [`Simulation`], up to a step limit, and reports whether the goal holds. Other agents get
//! no commands, and the kernel's first `kernel.agents.ignoreuntil` steps are waited out.

use super::domain::{RescueDomain, StepKind};
use super::names;
use super::situation::in_view;
use super::step::{BadStepReason, PlanError, PlanStep};
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::map::{AreaIdx, GmlId};
use rescue_world::sim::world::fieryness;
use rescue_world::sim::{route, Action, City, Command, Refusal, Simulation, World};

impl PlanStep {
    /// The simulator's action that carries the step out (once; see [`execute`] for repeats),
    /// as the shipped domain has it.
    pub fn action(&self, city: &City) -> Result<Action, PlanError> {
        let agent = self.agent().ok_or_else(|| self.bad(0, BadStepReason::NoAgent))?;
        Op::of(city, RescueDomain::shipped_ref(), agent, self)
            .map(|op| op.action(city))
            .map_err(|reason| self.bad(0, reason))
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
    /// The step of `agent`, checked against `domain`: its action and arity (the agent first,
    /// then the action's parameters), its agent, its areas and humans.
    fn of(city: &City, domain: &RescueDomain, agent: u32, step: &PlanStep) -> Result<Op, BadStepReason> {
        let no_such = || BadStepReason::NoSuchAction(step.name.clone());
        let kind = domain.kind(&step.name).ok_or_else(no_such)?;
        let arity = domain.arity(&step.name).ok_or_else(no_such)? + 1;
        if step.args.len() != arity {
            return Err(BadStepReason::Arity { action: step.name.clone(), arity, given: step.args.len() });
        }
        if step.agent() != Some(agent) {
            return Err(BadStepReason::OtherAgent(agent));
        }
        // Parameter `p` of the action is argument `p + 1` of the step.
        let arg = |p: usize| step.args.get(p + 1).map(String::as_str).unwrap_or_default();
        let area = |p: usize| names::parse_area(city, arg(p)).ok_or_else(|| BadStepReason::NoArea(arg(p).into()));
        let human = |p: usize| names::parse_human(arg(p)).ok_or_else(|| BadStepReason::NoHuman(arg(p).into()));
        Ok(match kind {
            StepKind::Move { to } => Op::Move { to: area(to)? },
            StepKind::Rescue { human: h } => Op::Rescue { human: human(h)? },
            StepKind::Load { civilian } => Op::Load { civilian: human(civilian)? },
            StepKind::Unload { civilian, at } => Op::Unload { civilian: human(civilian)?, at: area(at)? },
            StepKind::Extinguish { building } => Op::Extinguish { building: area(building)? },
            StepKind::Refill => Op::Refill,
            StepKind::Clear { road } => Op::Clear { road: area(road)? },
            StepKind::Look { area: a } => Op::Look { area: area(a)? },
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

    /// Whether the step's effect holds for `agent` as `facts` give the world; an error when it
    /// never will.
    fn holds(self, city: &City, facts: &dyn Facts, agent: u32) -> Result<bool, Hopeless> {
        let me = facts.agent(agent).ok_or(Hopeless::UnknownAgent(agent))?;
        let human = |id: u32| {
            let h = facts.human(id).ok_or(Hopeless::UnknownHuman(id))?;
            if h.alive {
                Ok(h)
            } else {
                Err(Hopeless::Died(id))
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
            Op::Extinguish { building } => match facts.fieryness(building) {
                Some(fieryness::BURNT_OUT) => return Err(Hopeless::BurntOut(city.map.area(building).id)),
                Some(level) if !fieryness::on_fire(level) => true,
                _ if me.water == 0 => return Err(Hopeless::TankDry),
                _ => false,
            },
            Op::Refill => me.water >= city.settings.fire.tank_maximum,
            Op::Clear { road } => facts.debris(road) == Some(0),
            Op::Look { area } => in_view(city, me.area, area),
        })
    }
}

/// What judging a plan step needs to know of the world: the true world (for tests and
/// experiments) or the command centre's knowledge of it ([`CentreWorld`]), so that one
/// [`Dispatcher`] serves both.
pub trait Facts {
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

/// What the facts tell of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AgentFacts {
    pub area: AreaIdx,
    pub water: u32,
    /// The entity id of the human it carries.
    pub carrying: Option<u32>,
}

/// What the facts tell of a human.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HumanFacts {
    pub alive: bool,
    pub buriedness: u32,
    pub area: AreaIdx,
    /// The entity id of the ambulance carrying it.
    pub carried_by: Option<u32>,
}

/// The true world's facts.
#[derive(Clone, Copy)]
pub struct Truth<'a> {
    pub city: &'a City,
    pub world: &'a World,
}

impl Facts for Truth<'_> {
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

/// The command centre's knowledge as facts: what it was last told.
impl Facts for CentreWorld {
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
    #[error("plan step {index} {step}: road {road} on the way is blocked")]
    Blocked { index: usize, step: String, road: GmlId },
    /// A step can no longer succeed.
    #[error("plan step {index} {step}: {why}")]
    Impossible { index: usize, step: String, why: Hopeless },
    /// The facts have lost the plan's agent.
    #[error("{0}")]
    AgentUnknown(Hopeless),
}

/// Why a plan step will never succeed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Hopeless {
    #[error("nothing is known of agent {0}")]
    UnknownAgent(u32),
    #[error("nothing is known of human {0}")]
    UnknownHuman(u32),
    #[error("human {0} died")]
    Died(u32),
    #[error("building {0} burnt out")]
    BurntOut(GmlId),
    #[error("the tank ran dry with the fire still burning: expand the goal again")]
    TankDry,
}

/// Carries a plan out step by step for one agent: each call gives the agent's command for the
/// world as the [`Facts`] sees it, skipping the steps whose effect holds. A run of moves is walked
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
    /// Checks every step: an error when one is not this agent's step of the shipped rescue
    /// domain.
    pub fn new(city: &City, agent: u32, plan: &[PlanStep]) -> Result<Dispatcher, PlanError> {
        Dispatcher::in_domain(city, RescueDomain::shipped_ref(), agent, plan)
    }

    /// Checks every step: an error when one is not this agent's step of `domain`.
    pub fn in_domain(
        city: &City,
        domain: &RescueDomain,
        agent: u32,
        plan: &[PlanStep],
    ) -> Result<Dispatcher, PlanError> {
        let ops = plan
            .iter()
            .enumerate()
            .map(|(i, s)| Op::of(city, domain, agent, s).map_err(|reason| s.bad(i, reason)))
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
    pub fn next(&mut self, city: &City, facts: &dyn Facts) -> Result<Option<Action>, Broken> {
        let me = facts.agent(self.agent).ok_or(Broken::AgentUnknown(Hopeless::UnknownAgent(self.agent)))?;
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
                    Op::Move { to } => facts.blocked(city, *to),
                    _ => false,
                }) {
                    let road = city.map.area(*to).id;
                    return Err(Broken::Blocked { index: i, step: self.plan[i].to_string(), road });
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
            match self.ops[i].holds(city, facts, self.agent) {
                Ok(true) => self.next += 1,
                Ok(false) => return Ok(Some(self.ops[i].action(city))),
                Err(why) => return Err(Broken::Impossible { index: i, step: self.plan[i].to_string(), why }),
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
    execute_in(sim, RescueDomain::shipped_ref(), agent, goal, plan, max_steps)
}

/// [`execute`], for a plan of `domain`.
pub fn execute_in(
    sim: &mut Simulation,
    domain: &RescueDomain,
    agent: u32,
    goal: &Goal,
    plan: &[PlanStep],
    max_steps: u32,
) -> Result<Execution, PlanError> {
    let city = sim.shared_city();
    let mut dispatcher = Dispatcher::in_domain(&city, domain, agent, plan)?;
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
