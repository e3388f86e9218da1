//! Goal expansion: the plan of one agent for one goal with its PDDL problem, by the built-in
//! planner ([`Planner::BuiltIn`]) or an external one ([`Planner::External`]), whose plan is
//! validated against the problem before it is used.

use super::built_in::built_in;
use super::external;
use super::pddl::{self, Problem};
use super::step::{PlanError, PlanStep};
use super::validate::validate;
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::sim::City;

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
