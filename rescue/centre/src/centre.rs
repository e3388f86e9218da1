//! The command centre's step: the goal reasoner of the published system, driven by the
//! compiled rescue rules. Each step, from what the centre knows ([`CentreWorld`]) and nothing
//! else, in six phases:
//!
//! formulate ([`Mirror`]), evaluate, lose agents (no report for [`LOST_AFTER`] steps),
//! select and assign (`assign`), expand ([`plan::expand`]; through PDDL with alternatives,
//! of which [`commit`] chooses one), dispatch ([`Dispatcher`]; a failed plan falls back on the
//! next alternative, and a goal fails after [`MAX_REPLANS`] failed plans in a row). `docs/centre.md` ("One step") describes
//! each phase and the choices made in it, in the one place they are described.
//!
//! Goals are named in the [`Goals`] book by kind (`rescue`, `douse`, `clear`, `scout`) and the
//! instance the rules decided them for (`human_1200`, `building_955`, `road_4117`); agents by
//! their PDDL names (`ambulance1302`).

use crate::assign::{self, Candidate, WaitingGoal, AGENT_KINDS, RANKS};
use crate::commit::{self, Weighed};
use crate::formulate::{Changes, Mirror};
use crate::goal::{Aim, Goal, GoalClass, GoalKind};
use crate::known::CentreWorld;
use crate::order::Order;
use crate::plan::alternatives::Alternative;
use crate::plan::names;
use crate::plan::problem::StepProblems;
use crate::plan::step_planner::{StepGrounding, StepPlanner};
use crate::plan::{self, Dispatcher, Facts, PlanStep, Planner};
use crate::withheld::Withheld;
use framescript_runtime::goals::{GoalId, Goals, State};
use framescript_runtime::live::LiveError;
use rescue_world::sim::world::{fieryness, HumanKind};
use rescue_world::sim::{route, City, Command, Refusal, RefusalReason};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Steps without a report after which an agent counts as out of contact.
pub const LOST_AFTER: u32 = 10;
/// Plan failures in a row after which a goal fails.
pub const MAX_REPLANS: u32 = 3;
/// Steps a carried-out plan may wait for the centre's knowledge to show its goal holds before
/// it is expanded again.
const CONFIRM_STEPS: u32 = 3;
/// The most searches a step gives to the variations of its plans, the alternatives to fall
/// back on (at Kobe size about 4 ms: a variation costs about two first plans); and at least
/// one.
const VARIATIONS_PER_STEP: usize = 6;
/// The ground operators a step's searches, first plans and variations, may go over, summed:
/// a search costs about as many as the grounding has. At Kobe size (6,800) that is 29
/// searches, so a step planning for 28 agents or more varies one plan and a step planning for
/// 20 six, and the step's p99 stays within its 20 ms bound; a map twenty times Kobe's varies
/// one plan a step. Counted, not timed, so that a run does not depend on the machine's load.
const SEARCH_WORK: usize = 200_000;
/// The ground operators a step's first plans through PDDL may go over, summed, in the same
/// count: the goals after those are planned by the route search. At Kobe size that is some
/// thousand plans, and so every goal.
const FIRST_PLAN_WORK: usize = 10_000_000;
/// The instance the goal order is asked of.
pub const ORDER: &str = "order";
/// The deadline of a step by default: the kernel's think time.
pub const DEFAULT_DEADLINE: Duration = Duration::from_secs(1);
/// How much of its deadline a step aims to take by default, as a part of it: a quarter, 250
/// ms of the kernel's second. The step plans for what is left of that after it formulated,
/// evaluated and assigned (at least [`LEAST_PLANNING_PART_OF_DEADLINE`]); what it has not
/// planned by then waits for the next step, so that a step with more goals to plan than time
/// to plan them in is not late, and the steps of a large city stay well inside the second,
/// leaving the rest of it to the agents and the radio (`docs/centre.md`, "A step plans for a
/// bounded time").
pub const STEP_PART_OF_DEADLINE: u32 = 4;
/// The least time a step plans by default, as a part of its deadline: a twentieth, 50 ms of
/// the kernel's second, however long the phases before took.
pub const LEAST_PLANNING_PART_OF_DEADLINE: u32 = 20;
/// How much of the planning time a planner other than the route search has, in quarters:
/// past it, the route search plans the goals left (a hundredth of a PDDL search's time at
/// 100,000 buildings), so that a large city's agents do not wait for plans.
const SEARCHING_PART_OF_PLANNING: u32 = 3;

/// How a goal stands, as the centre knows the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Standing {
    Holds,
    Hopeless,
    Open,
}

fn standing(city: &City, known: &CentreWorld, aim: Aim) -> Standing {
    match aim.goal(known) {
        Goal::Rescue { human, deliver } => match Facts::human(known, human) {
            Some(h) if !h.alive => Standing::Hopeless,
            Some(h) if h.buriedness == 0 && (!deliver || (h.carried_by.is_none() && city.is_refuge(h.area))) => {
                Standing::Holds
            }
            _ => Standing::Open,
        },
        Goal::Clear { road } => match known.debris(road) {
            Some(0) => Standing::Holds,
            _ => Standing::Open,
        },
        Goal::Douse { building } => match known.fieryness(building) {
            Some(fieryness::BURNT_OUT) => Standing::Hopeless,
            Some(level) if !fieryness::on_fire(level) => Standing::Holds,
            _ => Standing::Open,
        },
        Goal::Scout { area } => {
            if known.searched(city, area) {
                Standing::Holds
            } else {
                Standing::Open
            }
        }
    }
}

/// Why a goal failed: the goal could no longer hold, or its plans failed [`MAX_REPLANS`] times
/// in a row, the last time for this reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The human is known dead.
    HumanDead,
    /// The building burnt out.
    BurntOut,
    /// A road on the plan's way was seen blocked.
    RoadBlocked,
    /// A step of the plan could no longer succeed.
    StepImpossible,
    /// The simulator refused a command of the plan.
    Refused,
    /// The plan was carried out, but its goal was not known to hold.
    NotConfirmed,
    /// The planner gave no plan that could be used.
    NoPlan,
}

impl Failure {
    /// The reason in words, as `rescue run` prints it.
    pub fn describe(self) -> &'static str {
        match self {
            Failure::HumanDead => "the human is known dead",
            Failure::BurntOut => "the building burnt out",
            Failure::RoadBlocked => "plans kept failing: a road on the way seen blocked",
            Failure::StepImpossible => "plans kept failing: a step could no longer succeed",
            Failure::Refused => "plans kept failing: the simulator refused a command",
            Failure::NotConfirmed => "plans kept failing: carried out, not known to hold",
            Failure::NoPlan => "plans kept failing: no usable plan",
        }
    }
}

/// Why a plan failed.
#[derive(Debug, Clone)]
struct PlanFailure {
    cause: Failure,
    why: String,
}

/// An agent's goal and the plan it carries out.
#[derive(Debug, Clone)]
struct Task {
    goal: GoalId,
    /// `None` until expanded, and again when the plan failed.
    dispatcher: Option<Dispatcher>,
    /// Plan failures in a row.
    failures: u32,
    /// Why the last plan failed.
    last_failure: Option<PlanFailure>,
    /// Steps since the plan was carried out without its goal known to hold.
    waiting: u32,
    /// The other expansions COMMIT kept, the next first: a failed plan falls back on them
    /// before the goal is planned again.
    alternatives: Vec<Weighed>,
}

impl Task {
    fn new(goal: GoalId) -> Task {
        Task { goal, dispatcher: None, failures: 0, last_failure: None, waiting: 0, alternatives: Vec::new() }
    }
}

/// What one step of the centre did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct StepReport {
    pub time: u32,
    /// Goals new this step.
    pub formulated: usize,
    /// Goals selected, expanded, committed or dispatched after the step.
    pub active: usize,
    /// Goals achieved, failed, dropped this step.
    pub achieved: usize,
    pub failed: usize,
    pub dropped: usize,
    /// The goals failed this step, by why.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub failed_by: BTreeMap<Failure, usize>,
    /// Goals deferred after the step.
    pub deferred: usize,
    /// Goals given an agent this step, and of those, taken from a lower goal.
    pub assigned: usize,
    pub preempted: usize,
    /// Plans made this step (first plans and new ones after a failure), and of the new ones,
    /// those that fell back on an expansion kept.
    pub expansions: usize,
    pub replans: usize,
    pub fallbacks: usize,
    /// Goals with an agent that the step's planning time left without a plan, to be planned
    /// next step in their order. Of the plans made through another planner, those made by the
    /// built-in route search in its stead: the planner had none by the end of its part of the
    /// step, or that part was gone.
    pub unplanned: usize,
    pub routed: usize,
    /// Agents lost this step.
    pub lost: usize,
    /// Slot values the mirror wrote.
    pub writes: usize,
    /// The step ran past its deadline.
    pub late: bool,
    /// Wall time of the step, µs, and of its parts.
    pub micros: u64,
    pub phases: Phases,
    /// One command per agent with something to do.
    #[serde(skip)]
    pub commands: Vec<Command>,
}

impl StepReport {
    fn fail(&mut self, why: Failure) {
        self.failed += 1;
        *self.failed_by.entry(why).or_default() += 1;
    }
}

/// Where a step's time went, µs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Phases {
    /// Mirroring the centre's world and deciding the goals.
    pub formulate: u64,
    /// Evaluating goals and losing agents.
    pub evaluate: u64,
    pub assign: u64,
    pub expand: u64,
    pub dispatch: u64,
}

/// Why a step could not be taken: the rules could not be asked.
#[derive(Debug, thiserror::Error)]
pub enum CentreError {
    #[error("the rules cannot decide: {0}")]
    Rules(#[from] LiveError),
    #[error("the rules cannot be saved: {0}")]
    Store(#[from] framescript_runtime::store::StoreError),
    /// Neither the new rules nor the old could be written back: the file may hold either, so
    /// corrections are no longer journaled to it.
    #[error("the rules cannot be saved ({0}), nor the old ones written back: they are no longer kept in the file")]
    StoreLost(framescript_runtime::store::StoreError),
}

/// The command centre.
pub struct Centre {
    mirror: Mirror,
    order: Order,
    goals: Goals,
    /// What each goal is, by goal number.
    aims: Vec<Aim>,
    planner: Planner,
    deadline: Duration,
    /// How long a step plans, when set rather than what is left of the step's part of its
    /// deadline.
    planning: Option<Duration>,
    /// How long this step plans, from the start of its expansion.
    step_planning: Duration,
    tasks: BTreeMap<u32, Task>,
    /// Agents lost, by entity id, with the step they were lost at: a report made after it
    /// brings one back.
    lost: HashMap<u32, u32>,
    /// The conclusions not formulated again for now: goals settled while still decided, and
    /// goals given up.
    withheld: Withheld,
    /// The roads known blocked, as area flags.
    blocked: Vec<bool>,
    /// Who reaches where through the roads known passable; worked out again when they change.
    reach: Option<route::Reach>,
    late_steps: u32,
    /// The last PDDL grounding (of the map alone before the first step): the re-expansion of
    /// the plans that fail in dispatch plans over it, and the next step's grounding extends it.
    grounding: Option<StepGrounding>,
    /// Whether every step looks at every conclusion decided and every open goal, as a centre
    /// made afresh would, instead of only at what changed: to show that both come to the same.
    every_step_afresh: bool,
    /// The next step looks at everything: the mirror or the goals book was replaced.
    afresh: bool,
    /// How many goals had closed ([`Goals::closed`]) when the last step formulated.
    closed_seen: usize,
    /// Open goals the rules no longer decide, still at work: looked at every step, so that
    /// each is dropped once its agent stops.
    unwanted: BTreeSet<GoalId>,
    /// Goals deferred until the roads known blocked change.
    deferred: BTreeSet<GoalId>,
}

impl Centre {
    /// A centre deciding with the mirror's rules; the goal order is asked of the instance
    /// `order` when the rules have one, else no kind comes before another. It plans with the
    /// route search until given another planner ([`Centre::with_planner`]), which for PDDL
    /// grounds the map first.
    pub fn new(mirror: Mirror, city: &City) -> Centre {
        let mut centre = Centre {
            mirror,
            order: Order::none(),
            goals: Goals::new(),
            aims: Vec::new(),
            planner: Planner::BuiltIn,
            deadline: DEFAULT_DEADLINE,
            planning: None,
            step_planning: DEFAULT_DEADLINE / STEP_PART_OF_DEADLINE,
            tasks: BTreeMap::new(),
            lost: HashMap::new(),
            withheld: Withheld::default(),
            blocked: vec![false; city.map.areas().len()],
            reach: None,
            late_steps: 0,
            grounding: None,
            every_step_afresh: false,
            afresh: true,
            closed_seen: 0,
            unwanted: BTreeSet::new(),
            deferred: BTreeSet::new(),
        };
        centre.rules_changed();
        centre
    }

    /// Expands goals with this planner. Through PDDL, the city's map is grounded now, before
    /// the first step.
    pub fn with_planner(mut self, city: &City, planner: Planner) -> Centre {
        self.grounding = match &planner {
            Planner::Pddl(d) => StepGrounding::for_map(d, city, Arc::new(plan::problem::base(city, d))).ok(),
            _ => None,
        };
        self.planner = planner;
        self
    }

    /// Looks at every conclusion decided and every open goal each step, not only at what
    /// changed (`docs/centre.md`, "Following what changed"): the same steps, slower.
    pub fn set_every_step_afresh(&mut self, on: bool) {
        self.every_step_afresh = on;
    }

    pub fn with_deadline(mut self, deadline: Duration) -> Centre {
        self.deadline = deadline;
        self
    }

    /// Plans for `planning` each step (at most its deadline), instead of what is left of the
    /// step's part of its deadline ([`STEP_PART_OF_DEADLINE`]).
    pub fn with_planning(mut self, planning: Duration) -> Centre {
        self.planning = Some(planning);
        self
    }

    /// The most a step plans: the planning time set, else the step's part of its deadline.
    pub fn planning(&self) -> Duration {
        self.planning_after(Duration::ZERO)
    }

    /// How long a step plans whose phases before the expansion took `before`: the planning
    /// time set, else what is left of the step's part of its deadline, and at least its least.
    pub fn planning_after(&self, before: Duration) -> Duration {
        let aim = self.deadline / STEP_PART_OF_DEADLINE;
        let least = self.deadline / LEAST_PLANNING_PART_OF_DEADLINE;
        self.planning.unwrap_or_else(|| aim.saturating_sub(before).max(least)).min(self.deadline)
    }

    /// Asks the goal order again: after the rules changed. The order is asked of the instance
    /// `order` of `goal_order`, made here when the rules have the frame but not the instance
    /// (saved knowledge holds no instances); rules without the frame order nothing.
    pub fn rules_changed(&mut self) {
        let kb = self.mirror.kb_mut();
        let has = |kb: &framescript_runtime::live::LiveKb| {
            kb.instances_of("goal_order").is_ok_and(|i| i.iter().any(|n| n == ORDER))
        };
        if !has(kb) && kb.instances_of("goal_order").is_ok() {
            let _ = kb.create(ORDER, &["goal_order"], &[]);
        }
        self.order = if has(kb) { Order::ask(kb, ORDER).unwrap_or_else(|_| Order::none()) } else { Order::none() };
    }

    pub fn goals(&self) -> &Goals {
        &self.goals
    }

    pub fn order(&self) -> &Order {
        &self.order
    }

    pub fn mirror(&self) -> &Mirror {
        &self.mirror
    }

    pub fn mirror_mut(&mut self) -> &mut Mirror {
        &mut self.mirror
    }

    /// Steps that ran past the deadline so far.
    pub fn late_steps(&self) -> u32 {
        self.late_steps
    }

    /// The kind of a goal formulated here.
    pub fn kind_of(&self, goal: GoalId) -> Option<GoalKind> {
        self.aims.get(goal.0 as usize).map(|a| a.kind)
    }

    /// The class of a goal formulated here, as the goal order ranks it now.
    pub fn class_of(&self, goal: GoalId, known: &CentreWorld) -> Option<GoalClass> {
        self.aims.get(goal.0 as usize).map(|&a| self.mirror.class_of(a, known))
    }

    /// The goal an agent pursues, by entity id.
    pub fn task_of(&self, agent: u32) -> Option<GoalId> {
        self.tasks.get(&agent).map(|t| t.goal)
    }

    /// Each agent with a task, its goal and the plan it carries out (`None` while the goal
    /// waits for a plan), by entity id: what a centre that cannot command directly tells its
    /// agents.
    pub fn plans(&self) -> impl Iterator<Item = (u32, GoalId, Option<&[PlanStep]>)> + '_ {
        self.tasks.iter().map(|(&agent, t)| (agent, t.goal, t.dispatcher.as_ref().map(|d| d.plan())))
    }

    /// Decides with other rules from now on (a knowledge base loaded by the trainer): the
    /// mirror is built again from `known` with them, and the goal order asked again. The goals
    /// book goes on; goals the new rules no longer decide are dropped at the next step. When
    /// the rules are kept in a file, the new ones are saved to it first; if they cannot be,
    /// nothing changes.
    pub fn use_rules(
        &mut self,
        knowledge: framescript_runtime::Knowledge,
        city: &City,
        known: &CentreWorld,
    ) -> Result<(), CentreError> {
        let mut mirror = Mirror::of(knowledge, city, known)?;
        if let Some(mut store) = self.mirror.kb_mut().take_store() {
            if let Err(e) = store.save(mirror.kb().knowledge()) {
                // The file may hold the new rules by now: the old ones go back, or the store
                // goes, so that no correction is journaled against text it was not made on.
                if store.save(self.mirror.kb().knowledge()).is_err() {
                    return Err(CentreError::StoreLost(e));
                }
                self.mirror.kb_mut().keep_in(store);
                return Err(e.into());
            }
            mirror.kb_mut().keep_in(store);
        }
        self.install(mirror);
        Ok(())
    }

    /// Decides with `mirror` from now on, journaling where the old one did, with the same back
    /// end.
    fn install(&mut self, mut mirror: Mirror) {
        if let Some(store) = self.mirror.kb_mut().take_store() {
            mirror.kb_mut().keep_in(store);
        }
        let backend = self.mirror.kb().backend();
        if mirror.kb().backend() != backend {
            mirror.kb_mut().set_backend(backend);
        }
        self.mirror = mirror;
        self.afresh = true;
        self.rules_changed();
    }

    /// What a rewind to the start of the next step needs that the goals book and what the
    /// centre knows do not hold: each agent's task (its plan, how far it went, its failures)
    /// and the agents lost.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint { tasks: self.tasks.clone(), lost: self.lost.clone() }
    }

    /// Goes back to the start of step `time`, with `known` what the centre knew then and
    /// `kept` its checkpoint from then: the goals book as it stood after step `time - 1`
    /// ([`Goals::truncate`]), the agents' tasks and the conclusions withheld as they stood, the
    /// roads known blocked from `known`, and the mirror rebuilt from `known` with the rules as
    /// they are now, so that a correction uses the world as the centre saw it then.
    pub fn rewind(&mut self, city: &City, known: &CentreWorld, time: u32, kept: Checkpoint) -> Result<(), CentreError> {
        self.install(Mirror::of(self.mirror.kb().knowledge().clone(), city, known)?);
        match time.checked_sub(1) {
            Some(before) => self.goals.truncate(before),
            None => self.goals = Goals::new(),
        }
        self.aims.truncate(self.goals.all().len());
        self.tasks = kept.tasks;
        for task in self.tasks.values() {
            if let Some(d) = &task.dispatcher {
                let kept = task.alternatives.iter().map(Weighed::recorded).collect();
                self.goals.restore_plan(task.goal, d.plan().iter().map(|s| s.to_string()).collect(), kept);
            }
        }
        self.lost = kept.lost;
        self.withheld.rewind(time);
        // As the last step left them: from what the centre knew then.
        self.blocked = vec![false; city.map.areas().len()];
        for a in known.blocked_roads(city) {
            self.blocked[a.index()] = true;
        }
        self.reach = None;
        Ok(())
    }

    /// The simulator refused these commands: their plans are made again next step. An agent
    /// refused because it cannot act (dead or buried) is lost, and its goal waits for another.
    pub fn refused(&mut self, time: u32, refusals: &[Refusal]) {
        for r in refusals {
            let agent = r.command.agent;
            if let RefusalReason::AgentUnable(inability) = r.reason {
                if let Some(task) = self.tasks.remove(&agent) {
                    let name = self.goals.get(task.goal).and_then(|g| g.agent.clone()).unwrap_or_default();
                    self.goals.lose_agent(time, &name, &inability.to_string());
                }
                self.lost.insert(agent, time);
            } else if let Some(task) = self.tasks.get_mut(&agent) {
                task.dispatcher = None;
                task.failures += 1;
                task.last_failure = Some(PlanFailure {
                    cause: Failure::Refused,
                    why: format!("the simulator refused the command: {}", r.reason),
                });
            }
        }
    }

    /// One step at `time`, from what the centre knows.
    pub fn step(&mut self, city: &City, known: &CentreWorld, time: u32) -> Result<StepReport, CentreError> {
        let start = Instant::now();
        let mut lap = start;
        let mut took = || {
            let now = Instant::now();
            let micros = (now - lap).as_micros() as u64;
            lap = now;
            micros
        };
        let mut report = StepReport { time, ..StepReport::default() };
        report.writes = self.mirror.update(city, known)?;
        let changes = self.mirror.take_changes()?;
        let afresh = self.every_step_afresh || std::mem::take(&mut self.afresh);
        let looked_at = self.formulate(known, time, &changes, afresh, &mut report);
        report.phases.formulate = took();
        let blocked_changed = self.note_blocked(city, known, time);
        let open = match afresh {
            true => self.goals.open().map(|g| g.id).collect(),
            false => self.to_evaluate(looked_at, blocked_changed),
        };
        self.evaluate(city, known, time, open, afresh, blocked_changed, &mut report);
        self.lose_agents(known, time, &mut report);
        report.phases.evaluate = took();
        self.assign(city, known, time, &mut report);
        report.phases.assign = took();
        // The step's planning time runs from here, for the expansion and for the plans that
        // fail in dispatch.
        let planning_start = Instant::now();
        self.step_planning = self.planning_after(planning_start - start);
        self.expand(city, known, time, planning_start, &mut report);
        report.phases.expand = took();
        report.commands = self.dispatch(city, known, time, planning_start, &mut report);
        report.phases.dispatch = took();
        report.active = self.goals.open().filter(|g| g.state.is_active()).count();
        report.deferred = self.goals.count(State::Deferred);
        report.late |= start.elapsed() > self.deadline;
        if report.late {
            self.late_steps += 1;
        }
        report.micros = start.elapsed().as_micros() as u64;
        Ok(report)
    }

    /// A goal for every decided conclusion not withheld that has none open. Looks at the
    /// conclusions that may have changed since the last step (all of them `afresh`): those
    /// that came to be decided, those withheld, and those whose goal closed since. Gives the
    /// open goals of the conclusions it looked at and of those no longer decided, whose
    /// standing may have changed with them.
    fn formulate(
        &mut self,
        known: &CentreWorld,
        time: u32,
        changes: &Changes,
        afresh: bool,
        report: &mut StepReport,
    ) -> Vec<GoalId> {
        let mirror = &self.mirror;
        self.withheld.keep_decided(time, |kind, instance| mirror.decides(kind, instance));
        let closed = &self.goals.closed()[self.closed_seen.min(self.goals.closed().len())..];
        let decided = if afresh {
            self.mirror.all_decided().cloned().collect()
        } else {
            let mut instances: Vec<String> = changes.appeared.iter().map(|f| f.instance.clone()).collect();
            instances.extend(self.withheld.instances().cloned());
            instances.extend(closed.iter().filter_map(|&id| self.goals.get(id)).map(|g| g.target.clone()));
            self.mirror.decided_among(instances)
        };
        self.closed_seen = self.goals.closed().len();
        let mut looked_at = Vec::with_capacity(decided.len());
        for f in &decided {
            if self.withheld.withholds(time, known, f) {
                continue;
            }
            // Found again: no reason to write.
            if let Some(g) = self.goals.find(f.kind.name(), &f.instance) {
                looked_at.push(g.id);
                continue;
            }
            let reason = format!("the rules decide {} for {}", f.kind.name(), f.instance);
            let (id, new) = self.goals.formulate(time, f.kind.name(), &f.instance, &reason);
            if new {
                self.aims.push(Aim { kind: f.kind, target: f.target });
                report.formulated += 1;
            }
            looked_at.push(id);
        }
        looked_at.extend(changes.gone.iter().filter_map(|f| self.goals.find(f.kind.name(), &f.instance)).map(|g| g.id));
        looked_at
    }

    /// Whether the rules decide the conclusion of goal `id` now and it is not withheld: the
    /// goals formulation found or made this step.
    fn wanted(&self, id: GoalId) -> bool {
        let kind = self.aims[id.0 as usize].kind;
        self.goals
            .get(id)
            .is_some_and(|g| self.mirror.decides(kind, &g.target) && !self.withheld.holds_back(kind, &g.target))
    }

    /// The open goals whose standing may have changed since the last step: those formulation
    /// looked at, those of targets reported or searched, those not wanted that are still at
    /// work, and when the roads known blocked changed, those deferred until they do.
    fn to_evaluate(&self, looked_at: Vec<GoalId>, blocked_changed: bool) -> BTreeSet<GoalId> {
        let mut ids: BTreeSet<GoalId> = looked_at.into_iter().collect();
        ids.extend(&self.unwanted);
        if blocked_changed {
            ids.extend(&self.deferred);
        }
        for &target in self.mirror.updated() {
            let Some(instance) = self.mirror.instance_of(target) else { continue };
            for kind in GoalKind::ALL {
                if let Some(g) = self.goals.find(kind.name(), &instance) {
                    ids.insert(g.id);
                }
            }
        }
        ids
    }

    /// Updates the roads known blocked; whether they changed.
    fn note_blocked(&mut self, city: &City, known: &CentreWorld, time: u32) -> bool {
        let mut now = vec![false; city.map.areas().len()];
        for a in known.blocked_roads(city) {
            now[a.index()] = true;
        }
        let changed = now != self.blocked;
        if changed {
            if self.blocked.iter().zip(&now).any(|(&was, &is)| was && !is) {
                self.withheld.road_opened(time);
            }
            self.blocked = now;
            self.reach = None;
        }
        changed
    }

    /// Goals achieved, failed or dropped among the open goals `open`, in the order of their
    /// numbers; a deferred goal resumed when the roads known blocked changed. `afresh`, the
    /// goals not wanted and deferred are found again among them.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &mut self,
        city: &City,
        known: &CentreWorld,
        time: u32,
        open: BTreeSet<GoalId>,
        afresh: bool,
        blocked_changed: bool,
        report: &mut StepReport,
    ) {
        if afresh {
            self.unwanted.clear();
            self.deferred.clear();
        }
        for id in open {
            let Some(state) = self.goals.get(id).map(|g| g.state).filter(|s| !s.is_final()) else {
                self.unwanted.remove(&id);
                self.deferred.remove(&id);
                continue;
            };
            let aim = self.aims[id.0 as usize];
            let wanted = self.wanted(id);
            let done = match standing(city, known, aim) {
                Standing::Holds => {
                    report.achieved += 1;
                    self.goals.transition(time, id, State::Achieved, "holds as the centre knows it")
                }
                Standing::Hopeless => {
                    let failure = match aim.kind {
                        GoalKind::Rescue => Failure::HumanDead,
                        _ => Failure::BurntOut,
                    };
                    report.fail(failure);
                    self.goals.transition(time, id, State::Failed, failure.describe())
                }
                Standing::Open if !wanted && !state.is_active() => {
                    report.dropped += 1;
                    self.goals.drop_goal(time, id, "the rules no longer decide it")
                }
                Standing::Open => {
                    if state == State::Deferred && blocked_changed {
                        let _ = self.goals.resume(time, id, "the roads known blocked changed");
                    }
                    let state = self.goals.get(id).map_or(state, |g| g.state);
                    set_membership(&mut self.unwanted, id, !wanted);
                    set_membership(&mut self.deferred, id, state == State::Deferred);
                    continue;
                }
            };
            debug_assert!(done.is_ok(), "{done:?}");
            self.unwanted.remove(&id);
            self.deferred.remove(&id);
            if wanted {
                let target = self.goals.get(id).map(|g| g.target.clone()).unwrap_or_default();
                self.withheld.settle(time, aim.kind, target);
            }
            self.tasks.retain(|_, t| t.goal != id);
        }
    }

    fn lose_agents(&mut self, known: &CentreWorld, time: u32, report: &mut StepReport) {
        for (id, k) in known.agents() {
            let own = &k.value;
            let why = if own.hp == 0 {
                Some("dead".to_string())
            } else if own.buriedness > 0 {
                Some("buried".to_string())
            } else if time.saturating_sub(k.known_at) > LOST_AFTER {
                Some(format!("no report for {} steps", time - k.known_at))
            } else {
                None
            };
            match why {
                Some(why) if !self.lost.contains_key(&id) => {
                    self.lost.insert(id, time);
                    report.lost += 1;
                    self.goals.lose_agent(time, &names::agent_name(own.kind, id), &why);
                    self.tasks.remove(&id);
                }
                Some(_) => {}
                None => {
                    if self.lost.get(&id).is_some_and(|&at| k.known_at > at) {
                        self.lost.remove(&id);
                    }
                }
            }
        }
    }

    fn rank(&self, id: GoalId, known: &CentreWorld) -> usize {
        self.order.rank(self.mirror.class_of(self.aims[id.0 as usize], known))
    }

    /// Gives free agents, and agents on goals ranked below a waiting one, the nearest waiting
    /// goal of the best rank they can do (see the module docs).
    ///
    /// For each kind of agent and each rank, the pairs of (goal, agent) to weigh come from
    /// searches along the known-passable roads, from whichever side has fewer that reach the
    /// other: from each goal to its nearest agents when those goals are fewer, else from each
    /// agent to its nearest goals.
    /// Who can reach what is counted by component first ([`route::Reach`]), so that a search
    /// stops at its last candidate instead of exploring the city, and none starts when nothing
    /// is within reach. Pairs are then taken greedily by (rank, path length).
    fn assign(&mut self, city: &City, known: &CentreWorld, time: u32, report: &mut StepReport) {
        let waiting: Vec<WaitingGoal> = self
            .goals
            .open()
            .filter(|g| matches!(g.state, State::Formulated | State::Preempted))
            .map(|g| {
                let aim = self.aims[g.id.0 as usize];
                WaitingGoal { id: g.id, kind: aim.kind, rank: self.rank(g.id, known), area: aim.target.area(known) }
            })
            .collect();
        if waiting.is_empty() {
            return;
        }
        let agents = self.candidates(known, &waiting);
        if agents.is_empty() {
            return;
        }
        let reach = match self.reach.take() {
            Some(r) => r,
            None => route::Reach::new(city, &self.blocked),
        };
        let roads = route::KnownRoads { blocked: &self.blocked, reach: &reach };
        for choice in assign::choose(city, roads, &waiting, agents) {
            self.give(time, choice.agent, choice.kind, choice.goal, choice.length, report);
        }
        self.reach = Some(reach);
    }

    /// The agents that may take a goal: able to act, not lost, free or on a goal of a rank
    /// some waiting goal they could do is below.
    fn candidates(&self, known: &CentreWorld, waiting: &[WaitingGoal]) -> Vec<Candidate> {
        let best_for = assign::best_rank_for(waiting);
        let mut agents = Vec::new();
        for (id, k) in known.agents() {
            let Some(class) = AGENT_KINDS.iter().position(|&a| a == k.value.kind) else { continue };
            let current = self.tasks.get(&id).map_or(RANKS, |t| self.rank(t.goal, known));
            if !self.lost.contains_key(&id) && best_for[class] < current {
                agents.push(Candidate { id, class, area: k.value.area, current });
            }
        }
        agents
    }

    /// Selects `goal` for `agent`, preempting the agent's current goal if it has one.
    fn give(&mut self, time: u32, agent: u32, kind: HumanKind, goal: GoalId, length: u64, report: &mut StepReport) {
        let name = names::agent_name(kind, agent);
        let reason = format!("the nearest able agent, {:.0} m away", length as f64 / 1000.0);
        let selected = self.goals.select(time, goal, "the best waiting goal by the goal order and travel");
        let assigned = match self.tasks.get(&agent).map(|t| t.goal) {
            Some(lower) => {
                report.preempted += 1;
                selected.and_then(|_| self.goals.preempt(time, lower, goal))
            }
            None => selected.and_then(|_| self.goals.assign(time, goal, &name, &reason)),
        };
        debug_assert!(assigned.is_ok(), "{assigned:?}");
        report.assigned += 1;
        self.tasks.insert(agent, Task::new(goal));
    }

    /// Plans for every task without a plan, best goals first, for the step's planning time
    /// from `start`. Through PDDL, the first goals in the order (as many as a step's first
    /// plans may cost), their problems grounded once for all of them; the route search plans
    /// the others, and those the PDDL planner has no plan for by the end of its part of the
    /// planning time.
    fn expand(&mut self, city: &City, known: &CentreWorld, time: u32, start: Instant, report: &mut StepReport) {
        let mut todo: Vec<Unplanned> = self
            .tasks
            .iter()
            .filter(|(_, t)| t.dispatcher.is_none())
            .map(|(&agent, t)| Unplanned { rank: self.rank(t.goal, known), goal: t.goal, agent })
            .collect();
        todo.sort_unstable();
        let mut jobs: Vec<(GoalId, u32, Goal)> = Vec::with_capacity(todo.len());
        for Unplanned { goal, agent, .. } in todo {
            let Some(task) = self.tasks.get(&agent) else { continue };
            if task.failures >= MAX_REPLANS {
                let last = task.last_failure.clone();
                let (cause, why) = last.map_or((Failure::NoPlan, String::new()), |f| (f.cause, f.why));
                let _ = self.goals.transition(
                    time,
                    goal,
                    State::Failed,
                    &format!("its plan failed {MAX_REPLANS} times: {why}"),
                );
                report.fail(cause);
                self.tasks.remove(&agent);
                let (aim, instance) = (self.aims[goal.0 as usize], self.goals.get(goal).map(|g| g.target.clone()));
                self.withheld.give_up(time, known, aim.kind, instance.unwrap_or_default(), aim.target);
                continue;
            }
            jobs.push((goal, agent, self.aims[goal.0 as usize].goal(known)));
        }
        if jobs.is_empty() {
            return;
        }
        // A clone of the planner is an `Arc`'s for PDDL; the domain is borrowed from it, not copied.
        let planner = self.planner.clone();
        let domain = planner.domain();
        // Through PDDL, the first goals in the order, as many as a step's first plans may cost
        // (counted, not timed). The route search plans the others first, since its plans cost
        // little and a PDDL search much: so that no agent waits on the planner's time.
        let capacity = match (&planner, &self.grounding) {
            (Planner::Pddl(_), Some(g)) => FIRST_PLAN_WORK / g.operators().max(1),
            _ => usize::MAX,
        };
        let searched = capacity.clamp(1, jobs.len());
        let planning = self.step_planning;
        let mut routing = jobs.split_off(searched);
        // A step grounds once: when it has, its goals the grounding lacks (a plan failed in
        // dispatch on a large city) are the route search's too.
        if let Some(g) = self.grounding.as_ref().filter(|g| g.problems.time == time && !g.problems.goals.is_empty()) {
            let (kept, lacking): (Vec<_>, Vec<_>) =
                jobs.into_iter().partition(|(_, a, t)| g.problems.have(time, *a, t));
            jobs = kept;
            routing.extend(lacking);
        }
        self.route_all(city, domain, known, time, routing, start, planning, report);
        if jobs.is_empty() {
            return;
        }
        let searching = planning * SEARCHING_PART_OF_PLANNING / 4;
        // The step's grounding and the first search's preparation cannot stop halfway, and on
        // a large city take more than the least planning time: with less than that left of
        // the planner's part, the route search plans these too.
        let least = self.deadline / LEAST_PLANNING_PART_OF_DEADLINE;
        if matches!(planner, Planner::Pddl(_)) && searching.saturating_sub(start.elapsed()) < least {
            self.route_all(city, domain, known, time, jobs, start, planning, report);
            return;
        }
        if start.elapsed() >= planning {
            report.unplanned += jobs.len();
            return;
        }
        // Their problems, grounded once a step; when PDDL could plan them all, with those of
        // every agent with a goal, so that plans failing in dispatch are planned again over the
        // same grounding.
        let mut grounding = match &planner {
            Planner::Pddl(d) => Some(self.step_grounding(city, d, known, time, &jobs, self.tasks.len() <= capacity)),
            _ => None,
        };
        let mut step_planner = match (&planner, grounding.as_mut()) {
            (Planner::Pddl(d), Some(Ok(g))) => Some(Ok(StepPlanner::new(d, g))),
            (Planner::Pddl(_), Some(Err(e))) => Some(Err(e.clone())),
            _ => None,
        };
        // The searches a step gives to the variations of its plans: the goals first in the
        // order get them, and a step with many plans to make is not slowed by them.
        let mut varying = match step_planner.as_ref() {
            Some(Ok(p)) => (SEARCH_WORK / p.operators().max(1)).saturating_sub(searched).clamp(1, VARIATIONS_PER_STEP),
            _ => 0,
        };
        let count = jobs.len();
        for (n, (goal, agent, target)) in jobs.into_iter().enumerate() {
            let elapsed = start.elapsed();
            let left = searching.saturating_sub(elapsed);
            if elapsed >= planning {
                // The step's planning time is gone: the rest wait, in this order, for the next.
                report.unplanned += count - n;
                break;
            }
            if !self.tasks.contains_key(&agent) {
                continue;
            }
            // A failed plan falls back on the expansions kept, from where the agent is now.
            let mut passed_over = String::new();
            if let Some(Ok(p)) = step_planner.as_ref() {
                match p.variant_of(agent, &target).map(|i| self.fall_back(city, domain, p, i, time, agent, report)) {
                    Some(Ok(())) => continue,
                    Some(Err(why)) => passed_over = why,
                    None => {}
                }
            }
            let mut expansion = match (&planner, step_planner.as_mut()) {
                // Past the planner's part of the step: the route search.
                (Planner::Pddl(_) | Planner::External(_), _) if left.is_zero() => {
                    report.routed += 1;
                    self.route_search(city, known, agent, &target)
                }
                (Planner::Pddl(_), Some(Ok(p))) => {
                    let me = names::agent_name(known_kind(known, agent), agent);
                    // Variations while the step's share for them lasts and half its planning
                    // time is left.
                    let others = (varying > 0 && left >= searching / 2).then_some(varying);
                    let deadline = Instant::now() + left;
                    let expanded = match (p.variant_of(agent, &target), others) {
                        (Some(i), Some(searches)) => p.expand(domain, i, &me, deadline, searches),
                        (Some(i), None) => p.plan(i, &me, deadline).map(|s| vec![Alternative::first(s)]),
                        (None, _) => Err(plan::PlanError::Ground(format!("agent {agent} was not grounded for"))),
                    };
                    varying = varying.saturating_sub(std::mem::take(&mut p.varied));
                    expanded
                }
                (Planner::Pddl(_), Some(Err(e))) => Err(e.clone()),
                (Planner::External(e), _) => {
                    let external = Planner::External(crate::plan::external::External {
                        timeout: e.timeout.min(left),
                        ..e.clone()
                    });
                    plan::expand(city, known, agent, &target, &external).map(|e| vec![Alternative::first(e.plan)])
                }
                _ => self.route_search(city, known, agent, &target),
            };
            if matches!(expansion, Err(plan::PlanError::Timeout { .. })) {
                // No plan in the planner's part of the step: the built-in planner's is the best
                // found so far, and the goal does not wait for a search that may never fit.
                report.routed += 1;
                expansion = self.route_search(city, known, agent, &target);
            }
            self.take_expansion(city, domain, time, goal, agent, known, expansion, &passed_over, report);
        }
        drop(step_planner);
        if let Some(Ok(g)) = grounding {
            self.grounding = Some(g);
        }
    }

    /// Plans `jobs` by the route search, in order, while the step's planning time lasts; the
    /// rest wait for the next step.
    #[allow(clippy::too_many_arguments)]
    fn route_all(
        &mut self,
        city: &City,
        domain: &plan::RescueDomain,
        known: &CentreWorld,
        time: u32,
        jobs: Vec<(GoalId, u32, Goal)>,
        start: Instant,
        planning: Duration,
        report: &mut StepReport,
    ) {
        let count = jobs.len();
        for (n, (goal, agent, target)) in jobs.into_iter().enumerate() {
            if start.elapsed() >= planning {
                report.unplanned += count - n;
                break;
            }
            if !self.tasks.contains_key(&agent) {
                continue;
            }
            let expansion = self.route_search(city, known, agent, &target);
            report.routed += 1;
            self.take_expansion(city, domain, time, goal, agent, known, expansion, "", report);
        }
    }

    /// `agent`'s plan for `target` by the route search, over the roads known passable.
    fn route_search(
        &mut self,
        city: &City,
        known: &CentreWorld,
        agent: u32,
        target: &Goal,
    ) -> Result<Vec<Alternative>, plan::PlanError> {
        let reach = self.reach.get_or_insert_with(|| route::Reach::new(city, &self.blocked));
        let roads = route::KnownRoads { blocked: &self.blocked, reach };
        plan::plan_knowing(city, known, roads, agent, target).map(|s| vec![Alternative::first(s)])
    }

    /// The step's grounding: the one made earlier this step when it has every job's problem,
    /// else the jobs' problems (with `others`, those of every agent with a goal), grounded by
    /// extending the last grounding.
    fn step_grounding(
        &mut self,
        city: &City,
        domain: &plan::RescueDomain,
        known: &CentreWorld,
        time: u32,
        jobs: &[(GoalId, u32, Goal)],
        others: bool,
    ) -> Result<StepGrounding, plan::PlanError> {
        let last = self.grounding.take();
        if let Some(g) = &last {
            if !g.problems.goals.is_empty() && jobs.iter().all(|(_, a, t)| g.problems.have(time, *a, t)) {
                return Ok(last.expect("it is there"));
            }
        }
        let mut goals: Vec<(u32, Goal)> = jobs.iter().map(|(_, a, g)| (*a, g.clone())).collect();
        for (&agent, task) in self.tasks.iter().filter(|_| others) {
            let target = self.aims[task.goal.0 as usize].goal(known);
            if !goals.iter().any(|(a, _)| *a == agent) {
                goals.push((agent, target));
            }
        }
        // The last grounding's targets are kept, so that it extends to this step.
        let earlier = last.as_ref().map(|g| g.problems.statics.clone()).unwrap_or_default();
        let base = match &last {
            Some(g) => g.problems.base.clone(),
            None => Arc::new(plan::problem::base(city, domain)),
        };
        let problems = StepProblems::new(city, domain, base, known, Some(&self.blocked), &goals, time, &earlier);
        match last {
            Some(g) => g.advance(domain, problems),
            None => StepGrounding::new(domain, problems),
        }
    }

    /// Takes the next of the expansions kept for `agent`'s goal, variant `i` of the step's
    /// problems, that still reaches the goal from where the agent is now: the shortest end of
    /// it that does, checked by `planner`'s validator. Says why each one passed over does not,
    /// when none does.
    #[allow(clippy::too_many_arguments)]
    fn fall_back(
        &mut self,
        city: &City,
        domain: &plan::RescueDomain,
        planner: &StepPlanner,
        i: usize,
        time: u32,
        agent: u32,
        report: &mut StepReport,
    ) -> Result<(), String> {
        let Some(task) = self.tasks.get_mut(&agent) else { return Err(String::new()) };
        let failed = task.last_failure.as_ref().map_or_else(String::new, |f| f.why.clone());
        let mut passed_over = Vec::new();
        while !task.alternatives.is_empty() {
            let next = task.alternatives.remove(0);
            let what = next.alternative.variation.to_string();
            let (from, steps) = match planner.resume(i, &next.alternative.steps) {
                Ok(resumed) => resumed,
                Err(why) => {
                    passed_over.push(format!("{what} no longer holds ({why})"));
                    continue;
                }
            };
            let dispatcher = match Dispatcher::in_domain(city, domain, agent, &steps) {
                Ok(d) => d,
                Err(why) => {
                    passed_over.push(format!("{what} cannot be carried out ({why})"));
                    continue;
                }
            };
            let mut why = format!("its plan failed ({failed}): falls back on {what}");
            if from > 0 {
                why.push_str(&format!(" from its step {} of {}", from + 1, next.alternative.steps.len()));
            }
            why.push_str(", checked from where the agent is now");
            for p in &passed_over {
                why.push_str(&format!("; {p}"));
            }
            let plan = steps.iter().map(PlanStep::to_string).collect();
            let kept = task.alternatives.iter().map(Weighed::recorded).collect();
            let taken = self.goals.expand_with(time, task.goal, plan, kept, &why);
            let taken = taken.and_then(|_| self.goals.commit(time, task.goal, "its agent takes the plan"));
            debug_assert!(taken.is_ok(), "{taken:?}");
            task.dispatcher = Some(dispatcher);
            task.waiting = 0;
            report.expansions += 1;
            report.replans += 1;
            report.fallbacks += 1;
            return Ok(());
        }
        Err(passed_over.join("; "))
    }

    /// Commits the goal to one of its expansions ([`commit::choose`]), keeps the others, and
    /// gives the agent its dispatcher, or says why there is none. `passed_over`: why the
    /// expansions kept from before did not do, if any.
    #[allow(clippy::too_many_arguments)]
    fn take_expansion(
        &mut self,
        city: &City,
        domain: &plan::RescueDomain,
        time: u32,
        goal: GoalId,
        agent: u32,
        known: &CentreWorld,
        expansion: Result<Vec<Alternative>, plan::PlanError>,
        passed_over: &str,
        report: &mut StepReport,
    ) {
        let replan = self.tasks.get(&agent).is_some_and(|t| t.failures > 0);
        match expansion {
            Ok(alternatives) if !alternatives.is_empty() => {
                let weighed = commit::weigh(city, domain, known, agent, alternatives);
                let deadline = commit::deadline(known, &self.aims[goal.0 as usize].goal(known));
                let commitment = commit::choose(weighed, deadline);
                let plan = &commitment.chosen.alternative.steps;
                let steps: Vec<String> = plan.iter().map(|s| s.to_string()).collect();
                let mut why = String::from(if replan { "planned again after its plan failed" } else { "planned" });
                if !passed_over.is_empty() {
                    why.push_str(&format!(": none of the expansions kept does: {passed_over}"));
                }
                let recorded = commitment.kept.iter().map(Weighed::recorded).collect();
                let kept = self.goals.expand_with(time, goal, steps, recorded, &why);
                let kept = kept.and_then(|_| self.goals.commit(time, goal, &commitment.reason));
                debug_assert!(kept.is_ok(), "{kept:?}");
                match Dispatcher::in_domain(city, domain, agent, plan) {
                    Ok(d) => {
                        report.expansions += 1;
                        report.replans += usize::from(replan);
                        if let Some(t) = self.tasks.get_mut(&agent) {
                            t.dispatcher = Some(d);
                            t.waiting = 0;
                            t.alternatives = commitment.kept;
                        }
                    }
                    Err(e) => self.fail_plan(agent, PlanFailure { cause: Failure::NoPlan, why: e.to_string() }),
                }
            }
            Ok(_) => self.fail_plan(agent, PlanFailure { cause: Failure::NoPlan, why: "no plan".into() }),
            Err(plan::PlanError::NoPath { to, .. }) => {
                let _ = self.goals.defer(time, goal, &format!("a path to {to} opens (the roads known blocked change)"));
                self.deferred.insert(goal);
                self.tasks.remove(&agent);
            }
            Err(plan::PlanError::Unsolvable) => {
                let _ = self.goals.defer(time, goal, "the PDDL planner finds a plan (the roads known blocked change)");
                self.deferred.insert(goal);
                self.tasks.remove(&agent);
            }
            Err(e @ (plan::PlanError::UnknownAgent(_) | plan::PlanError::AgentCannotAct { .. })) => {
                let _ =
                    self.goals.lose_agent(time, &names::agent_name(known_kind(known, agent), agent), &e.to_string());
                self.tasks.remove(&agent);
            }
            Err(e) => self.fail_plan(agent, PlanFailure { cause: Failure::NoPlan, why: e.to_string() }),
        }
    }

    fn fail_plan(&mut self, agent: u32, failure: PlanFailure) {
        if let Some(t) = self.tasks.get_mut(&agent) {
            t.dispatcher = None;
            t.failures += 1;
            t.last_failure = Some(failure);
        }
    }

    /// One command per agent with a plan; plans that fail are expanded again at once while
    /// the step's planning time from `start` lasts, else next step.
    fn dispatch(
        &mut self,
        city: &City,
        known: &CentreWorld,
        time: u32,
        start: Instant,
        report: &mut StepReport,
    ) -> Vec<Command> {
        let mut commands = Vec::new();
        if time < city.settings.kernel.ignore_until {
            // The kernel drops the commands of the first steps: plans wait for them to pass.
            return commands;
        }
        let mut failed = Vec::new();
        let agents: Vec<u32> = self.tasks.keys().copied().collect();
        for agent in agents {
            let Some(task) = self.tasks.get_mut(&agent) else { continue };
            let Some(dispatcher) = task.dispatcher.as_mut() else { continue };
            let goal = task.goal;
            match dispatcher.next(city, known) {
                Ok(Some(action)) => {
                    task.waiting = 0;
                    if self.goals.get(goal).is_some_and(|g| g.state == State::Committed) {
                        let _ = self.goals.dispatch(time, goal, "its first command is sent");
                    }
                    commands.push(Command { agent, action });
                }
                Ok(None) => {
                    // Carried out; the goal holds once the centre hears of it.
                    task.waiting += 1;
                    if task.waiting > CONFIRM_STEPS {
                        let why = "carried out, but its goal is not known to hold".to_string();
                        failed.push((agent, PlanFailure { cause: Failure::NotConfirmed, why }));
                    }
                }
                Err(broken) => {
                    let cause = match broken {
                        plan::Broken::Blocked { .. } => Failure::RoadBlocked,
                        plan::Broken::Impossible { .. } | plan::Broken::AgentUnknown(_) => Failure::StepImpossible,
                    };
                    failed.push((agent, PlanFailure { cause, why: broken.to_string() }));
                }
            }
        }
        if failed.is_empty() {
            return commands;
        }
        for (agent, failure) in failed {
            self.fail_plan(agent, failure);
        }
        // Plan the failed ones again now, and send their first command, when planning time
        // is left.
        if start.elapsed() < self.step_planning {
            self.expand(city, known, time, start, report);
            for (&agent, task) in self.tasks.iter_mut() {
                if commands.iter().any(|c| c.agent == agent) {
                    continue;
                }
                let Some(d) = task.dispatcher.as_mut().filter(|d| d.done() == 0) else { continue };
                if let Ok(Some(action)) = d.next(city, known) {
                    if self.goals.get(task.goal).is_some_and(|g| g.state == State::Committed) {
                        let _ = self.goals.dispatch(time, task.goal, "its first command is sent");
                    }
                    commands.push(Command { agent, action });
                }
            }
        }
        commands.sort_by_key(|c| c.agent);
        commands
    }
}

/// The agents' tasks and the agents lost, before a step: see [`Centre::checkpoint`].
#[derive(Debug, Clone)]
pub struct Checkpoint {
    tasks: BTreeMap<u32, Task>,
    lost: HashMap<u32, u32>,
}

/// A task waiting for its plan: planned in this order, best rank first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Unplanned {
    rank: usize,
    goal: GoalId,
    agent: u32,
}

/// Puts `id` in `set` or takes it out.
fn set_membership(set: &mut BTreeSet<GoalId>, id: GoalId, member: bool) {
    if member {
        set.insert(id);
    } else {
        set.remove(&id);
    }
}

/// An agent's kind as last reported (fire brigade when unknown: names only).
fn known_kind(known: &CentreWorld, agent: u32) -> HumanKind {
    known.agent(agent).map_or(HumanKind::FireBrigade, |k| k.value.kind)
}
