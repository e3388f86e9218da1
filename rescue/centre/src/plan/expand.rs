//! Goal expansion: the plan of one agent for one goal with its PDDL problem, by the PDDL planner
//! over the rescue domain ([`Planner::Pddl`], the centre's own and the default), the route search
//! ([`Planner::BuiltIn`]) or an external planner ([`Planner::External`]), whose plan is
//! validated against the problem before it is used.

use super::built_in::built_in;
use super::domain::RescueDomain;
use super::external;
use super::names;
use super::pddl::{self, Problem};
use super::problem::StepProblems;
use super::step::{PlanError, PlanStep};
use super::step_planner::{StepGrounding, StepPlanner};
use super::validate::validate;
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::sim::City;
use std::sync::Arc;

/// Which planner expands goals.
#[derive(Debug, Clone, PartialEq)]
pub enum Planner {
    /// The PDDL planner over a rescue domain: the shipped one (the default), or the user's.
    Pddl(Arc<RescueDomain>),
    /// The route search written for this domain, which the PDDL planner falls back on when out
    /// of time.
    BuiltIn,
    External(external::External),
}

impl Default for Planner {
    /// The PDDL planner over the shipped domain.
    fn default() -> Planner {
        Planner::pddl()
    }
}

impl Planner {
    /// The PDDL planner over the shipped domain.
    pub fn pddl() -> Planner {
        Planner::Pddl(Arc::new(RescueDomain::shipped_ref().clone()))
    }

    /// The domain its plans are steps of.
    pub fn domain(&self) -> &RescueDomain {
        match self {
            Planner::Pddl(d) => d,
            _ => RescueDomain::shipped_ref(),
        }
    }
}

/// A goal expanded: its PDDL problem and a plan for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Expansion {
    pub problem: Problem,
    pub plan: Vec<PlanStep>,
}

/// How long the PDDL planner may search for one goal expanded on its own.
pub const PDDL_SEARCH_LIMIT: std::time::Duration = std::time::Duration::from_secs(10);

/// One goal through the PDDL planner, as a step of its own. The problem given with the plan is
/// the corridor of the built-in route, as for an external planner.
fn pddl_expand(
    city: &City,
    centre: &CentreWorld,
    agent: u32,
    goal: &Goal,
    domain: &RescueDomain,
) -> Result<Expansion, PlanError> {
    let time = centre.agent(agent).map_or(0, |k| k.known_at);
    let problems = StepProblems::new(
        city,
        domain,
        std::sync::Arc::new(super::problem::base(city, domain)),
        centre,
        None,
        &[(agent, goal.clone())],
        time,
        &Default::default(),
    );
    if let Some(Err(e)) = problems.variants.first() {
        return Err(e.clone());
    }
    let mut grounding = StepGrounding::new(domain, problems)?;
    let mut planner = StepPlanner::new(domain, &mut grounding);
    let kind = centre.agent(agent).map(|k| k.value.kind).ok_or(PlanError::UnknownAgent(agent))?;
    let plan = planner.plan(0, &names::agent_name(kind, agent), std::time::Instant::now() + PDDL_SEARCH_LIMIT)?;
    let (s, _, areas) = built_in(city, centre, None, agent, goal)?;
    Ok(Expansion { problem: pddl::problem_of(&s, &areas), plan })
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
    if let Planner::Pddl(domain) = planner {
        return pddl_expand(city, centre, agent, goal, domain);
    }
    let (s, plan, areas) = built_in(city, centre, None, agent, goal)?;
    let problem = pddl::problem_of(&s, &areas);
    match planner {
        Planner::Pddl(_) => unreachable!("planned above"),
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
