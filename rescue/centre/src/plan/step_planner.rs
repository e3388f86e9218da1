//! A step's plans through PDDL: the step's problems ([`StepProblems`]) grounded once and the
//! search prepared once over that grounding's operators, each agent's plan searched (lazy greedy best-first search with h_FF and preferred operators)
//! until a deadline, checked by the validator against the agent's problem as written, and
//! written as plan steps with the agent first, as the dispatcher and the goals' histories name
//! them.

use super::alternatives::{self, Alternative, Variation};
use super::domain::RescueDomain;
use super::problem::{StepProblems, Variant};
use super::step::{PlanError, PlanStep};
use pddl_planner::ast::{Atom, Problem};
use pddl_planner::ground::{self, GroundError, GroundStats, Shared};
use pddl_planner::search::{self, Algorithm, HeuristicKind, Options, Outcome, Prepared, Stats};
use pddl_planner::task::OpId;
use pddl_planner::validate::{self, ReadProblem, Validator};
use rescue_world::sim::City;
use std::sync::Arc;
use std::time::Instant;

/// What the planner is called in errors.
const PLANNER: &str = "pddl-planner";

/// A step's problems grounded once for all their variants, and kept to be extended to the
/// next step's: the map (the problems' base) is grounded once, and then what each step adds
/// to it (its targets, the areas open) is reached on from there. The areas' `open` atoms are
/// kept as facts, so that an area found blocked needs no new grounding, and so are the
/// `in-view` atoms, written for each step's own targets.
pub struct StepGrounding {
    pub problems: StepProblems,
    shared: Shared,
    /// The base read for validation, once.
    base: ReadProblem,
    /// The grounding's counts, and whether this step's was grounded afresh.
    pub grounded: GroundStats,
    pub fresh: bool,
    /// The search prepared over the grounding's operators, extended as the grounding grows.
    prepared: Option<Prepared>,
}

/// The static predicates of the rescue domain whose atoms come and go between steps (the
/// areas not known blocked, where the step's areas to scout are seen from), or that a
/// variation of a plan leaves out for an agent ([`super::alternatives`]): the refuges and
/// water sources.
const KEPT_AS_FACTS: &[&str] = &["open", "in-view", "is-refuge", "water-source"];

impl StepGrounding {
    pub fn new(domain: &RescueDomain, problems: StepProblems) -> Result<StepGrounding, PlanError> {
        StepGrounding::reaching(domain, problems, &[])
    }

    /// The map grounded before the first step, for an agent of every kind anywhere
    /// ([`super::problem::anywhere`]): the first step's grounding then only adds its targets.
    pub fn for_map(domain: &RescueDomain, city: &City, base: Arc<Problem>) -> Result<StepGrounding, PlanError> {
        let anywhere = super::problem::anywhere(city, domain);
        StepGrounding::reaching(domain, StepProblems::none(base), &anywhere)
    }

    /// `problems` grounded, from their variants' initial atoms and from `also`.
    fn reaching(domain: &RescueDomain, problems: StepProblems, also: &[Atom]) -> Result<StepGrounding, PlanError> {
        let kept: Vec<&str> = KEPT_AS_FACTS.iter().copied().filter(|p| domain.declares(p)).collect();
        let (mut shared, _) =
            ground::ground_shared_keeping(&domain.ast, &problems.base, &[also], &kept).map_err(ground_error)?;
        let statics = problems.static_facts();
        shared.add_to_problem(&domain.ast, &[], &statics).map_err(ground_error)?;
        let p = &problems;
        let grounded = shared
            .extend_with(&domain.ast, &p.objects, &p.init, &p.without, &variant_atoms(p))
            .map_err(ground_error)?;
        let mut base = ReadProblem::new(&domain.ast, &problems.base);
        base.add(&[], &statics);
        Ok(StepGrounding { problems, shared, base, grounded, fresh: true, prepared: None })
    }

    /// The ground operators of every variant's task.
    pub fn operators(&self) -> usize {
        self.shared.current().operators.len()
    }

    /// The grounding of a later step's `problems`, which keep this step's targets' static
    /// facts: this one extended, or grounded afresh when it cannot be (another base, a
    /// domain whose static facts change).
    pub fn advance(mut self, domain: &RescueDomain, problems: StepProblems) -> Result<StepGrounding, PlanError> {
        if !Arc::ptr_eq(&self.problems.base, &problems.base) {
            return StepGrounding::new(domain, problems);
        }
        let statics = problems.new_static_facts();
        let p = &problems;
        let extended = self
            .shared
            .add_to_problem(&domain.ast, &[], &statics)
            .and_then(|_| self.shared.extend_with(&domain.ast, &p.objects, &p.init, &p.without, &variant_atoms(p)));
        match extended {
            Ok(grounded) => {
                self.base.add(&[], &statics);
                self.grounded = grounded;
                self.problems = problems;
                self.fresh = false;
                Ok(self)
            }
            Err(GroundError::NotExtensible(_)) => StepGrounding::new(domain, problems),
            Err(e) => Err(ground_error(e)),
        }
    }
}

fn ground_error(e: GroundError) -> PlanError {
    PlanError::Ground(e.to_string())
}

fn variant_atoms(problems: &StepProblems) -> Vec<&[Atom]> {
    problems.variants.iter().flatten().map(|v| v.init.as_slice()).collect()
}

/// A step's grounding, ready to plan for each agent.
pub struct StepPlanner<'a> {
    problems: &'a StepProblems,
    shared: &'a mut Shared,
    /// Made at the first plan, for the operators every variant shares.
    prepared: &'a mut Option<Prepared>,
    validator: Validator<'a>,
    /// What the last search did.
    pub searched: Stats,
    /// How many variations the last expansion searched for.
    pub varied: usize,
}

impl<'a> StepPlanner<'a> {
    pub fn new(domain: &'a RescueDomain, grounding: &'a mut StepGrounding) -> StepPlanner<'a> {
        let problems = &grounding.problems;
        let validator = Validator::over(&domain.ast, &grounding.base).with_additions(
            &problems.objects,
            &problems.init,
            &problems.without,
        );
        StepPlanner {
            problems: &grounding.problems,
            shared: &mut grounding.shared,
            prepared: &mut grounding.prepared,
            validator,
            searched: Stats::default(),
            varied: 0,
        }
    }

    /// The ground operators every variant's task has.
    pub fn operators(&self) -> usize {
        self.shared.current().operators.len()
    }

    /// The variant of `agent` pursuing `goal`, if the step's problems have it.
    pub fn variant_of(&self, agent: u32, goal: &crate::goal::Goal) -> Option<usize> {
        self.problems.goals.iter().position(|(a, g)| *a == agent && g == goal)
    }

    /// The plan of variant `i`, its steps named with `me` first; by `deadline` or out of time.
    pub fn plan(&mut self, i: usize, me: &str, deadline: Instant) -> Result<Vec<PlanStep>, PlanError> {
        let variant = self.variant(i)?;
        let ops = self.search(variant, &[], deadline)?;
        self.checked(variant, &ops, me).map(|(steps, _)| steps)
    }

    /// The expansions of variant `i`: its plan by `deadline` first, then those of the
    /// variations of it ([`alternatives::variations`]) that the planner finds, at most
    /// `searches` of them searched for (not past `deadline`), each validated against the
    /// variant as it stands; a variation with no plan, or with the same plan, is left out. An
    /// error only when there is no first plan. [`StepPlanner::varied`] says how many were
    /// searched for.
    pub fn expand(
        &mut self,
        domain: &RescueDomain,
        i: usize,
        me: &str,
        deadline: Instant,
        searches: usize,
    ) -> Result<Vec<Alternative>, PlanError> {
        self.varied = 0;
        let variant = self.variant(i)?;
        let ops = self.search(variant, &[], deadline)?;
        let (first, cost) = self.checked(variant, &ops, me)?;
        let start = variant.init.iter().find(|a| a.predicate.text == "at").and_then(|a| a.args.first());
        let start = start.map(|t| t.name().text.clone()).unwrap_or_default();
        let ways = alternatives::variations(domain, self.shared.current(), &ops, &start);
        let mut out = vec![Alternative { variation: Variation::First, steps: first, cost }];
        for way in ways.into_iter().take(searches) {
            self.varied += 1;
            let Ok(ops) = self.search(variant, &way.atoms, deadline) else { continue };
            match self.checked(variant, &ops, me) {
                Ok((steps, cost)) if out.iter().all(|a| a.steps != steps) => {
                    out.push(Alternative { variation: way.variation, steps, cost })
                }
                _ => {}
            }
        }
        Ok(out)
    }

    /// The shortest end of `plan` (steps named with the agent first) that reaches variant
    /// `i`'s goal from its initial state, with where it starts; or why not even the whole plan
    /// does. For a plan made at an earlier step, from where the agent is now.
    pub fn resume(&self, i: usize, plan: &[PlanStep]) -> Result<(usize, Vec<PlanStep>), String> {
        let variant = self.variant(i).map_err(|e| e.to_string())?;
        if let Some(s) = plan.iter().find(|s| s.agent() != Some(variant.agent)) {
            return Err(format!("{s} is not a step of agent {}", variant.agent));
        }
        let steps: Vec<validate::Step> = plan
            .iter()
            .enumerate()
            .map(|(line, s)| validate::Step {
                action: s.name.clone(),
                args: s.args.iter().skip(1).cloned().collect(),
                line: line + 1,
            })
            .collect();
        let check = |from: usize| self.validator.validate_variant(&variant.init, &variant.goal, &steps[from..]);
        // An empty end would mean the goal holds already: the goal's evaluation says so.
        for from in (1..steps.len()).rev() {
            if check(from).is_ok() {
                return Ok((from, plan[from..].to_vec()));
            }
        }
        check(0).map(|_| (0, plan.to_vec())).map_err(|e| e.to_string())
    }

    fn variant(&self, i: usize) -> Result<&'a Variant, PlanError> {
        match self.problems.variants.get(i) {
            Some(Ok(v)) => Ok(v),
            Some(Err(e)) => Err(e.clone()),
            None => Err(PlanError::Ground(format!("the step has no problem {i}"))),
        }
    }

    /// A plan of `variant` with `left_out` taken out of its initial state, loops removed; by
    /// `deadline` or out of time.
    fn search(&mut self, variant: &Variant, left_out: &[Atom], deadline: Instant) -> Result<Vec<OpId>, PlanError> {
        let start = Instant::now();
        let task = self
            .shared
            .task_leaving_out(&variant.init, left_out, &variant.goal)
            .map_err(|e| PlanError::Ground(e.to_string()))?;
        let options = Options {
            algorithm: Algorithm::Gbfs,
            heuristic: HeuristicKind::Ff,
            deadline: Some(deadline),
            lookahead: true,
        };
        let prepared = match self.prepared {
            // The grounding only grows: what it gained is taken in.
            Some(p) => {
                p.extend(task).map_err(|e| PlanError::Ground(e.to_string()))?;
                p
            }
            None => {
                let prepared = Prepared::with_relaxation(task).map_err(|e| PlanError::Ground(e.to_string()))?;
                self.prepared.insert(prepared)
            }
        };
        let searched = prepared.search(task, &options).map_err(|e| PlanError::Ground(e.to_string()))?;
        self.searched = searched.stats;
        match searched.outcome {
            Outcome::Plan(ops) => Ok(search::without_loops(task, &ops)),
            Outcome::Unsolvable => Err(PlanError::Unsolvable),
            Outcome::OutOfTime => {
                let seconds = deadline.saturating_duration_since(start).as_secs_f64();
                Err(PlanError::Timeout { command: PLANNER.into(), seconds })
            }
        }
    }

    /// The plan `ops` of the task last searched, validated against `variant` as written, its
    /// steps named with `me` first, and its cost.
    fn checked(&self, variant: &Variant, ops: &[OpId], me: &str) -> Result<(Vec<PlanStep>, u64), PlanError> {
        let task = self.shared.current();
        let text: Vec<&str> = ops.iter().map(|&op| task.operator(op).name.as_str()).collect();
        let steps = validate::read_plan(&text.join("\n")).map_err(|e| PlanError::NotValid(e.to_string()))?;
        let cost = self
            .validator
            .validate_variant(&variant.init, &variant.goal, &steps)
            .map_err(|e| PlanError::NotValid(e.to_string()))?;
        let steps = steps
            .into_iter()
            .map(|s| {
                let mut args = Vec::with_capacity(s.args.len() + 1);
                args.push(me.to_string());
                args.extend(s.args);
                PlanStep { name: s.action, args }
            })
            .collect();
        Ok((steps, cost))
    }
}
