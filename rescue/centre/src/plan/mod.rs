//! Planning: a goal of the centre expanded into a plan of ground PDDL actions for one agent,
//! and the plan carried out. From the bottom up: the domain's object names ([`names`]), a plan's
//! vocabulary ([`step`]), what the planner takes from the centre's world ([`situation`]), the
//! rescue domain and how its actions are carried out ([`domain`]), a step's problems over the
//! whole known road graph ([`problem`]), the step's plans through the PDDL planner over a
//! grounding kept from step to step ([`step_planner`]), the route search ([`built_in`]), the
//! corridor problems an external planner is given ([`pddl`]), an external PDDL planner
//! ([`external`]), the validator of those ([`validate`]), expansion by any planner
//! ([`expand`]), and a plan carried out step by step ([`dispatch`]).

pub mod alternatives;
pub mod built_in;
pub mod dispatch;
pub mod domain;
pub mod expand;
pub mod external;
pub mod names;
pub mod pddl;
pub mod problem;
pub mod situation;
pub mod step;
pub mod step_planner;
pub mod validate;

pub use built_in::{plan, plan_knowing};
pub use dispatch::{
    achieved, execute, execute_in, AgentFacts, Broken, Dispatcher, Execution, Facts, Hopeless, HumanFacts, Truth,
};
pub use domain::RescueDomain;
pub use expand::{expand, Expansion, Planner};
pub use step::{BadStepReason, Invalid, PlanError, PlanStep};
pub use validate::validate;
