//! A plan's vocabulary: one step of a plan as a ground PDDL action ([`PlanStep`]), why a plan
//! could not be had or used ([`PlanError`]), and why a plan is not a plan of its problem
//! ([`Invalid`]).

use super::names;
use std::fmt;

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
        self.args.first().and_then(|a| names::parse_human(a))
    }

    pub(crate) fn bad(&self, index: usize, reason: BadStepReason) -> PlanError {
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
    #[error("the planner `{command}` failed ({status}){}", tail(.output))]
    Failed { command: String, status: String, output: String },
    #[error("the planner `{command}` gave no plan: none on its output and no plan file{}", tail(.output))]
    NoPlan { command: String, output: String },
    #[error("the planner `{command}` wrote a malformed plan step ({source_name}, line {line}): {text:?}")]
    Malformed { command: String, source_name: String, line: usize, text: String },
    #[error("plan step {index} {step}: {reason}")]
    BadStep { index: usize, step: String, reason: BadStepReason },
    #[error("the plan of `{command}` is not valid: {invalid}")]
    Invalid { command: String, invalid: Invalid },
    /// The domain and the step's problems could not be grounded or searched.
    #[error("the PDDL planner cannot plan: {0}")]
    Ground(String),
    #[error("the PDDL planner proved there is no plan, as the centre knows the world")]
    Unsolvable,
    #[error("the PDDL planner's plan is not valid: {0}")]
    NotValid(String),
}

/// Why a plan step is not a step of the rescue domain for its agent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BadStepReason {
    #[error("its first argument is no agent")]
    NoAgent,
    #[error("the domain has no action {0}")]
    NoSuchAction(String),
    #[error("{action} takes {arity} arguments, not {given}")]
    Arity { action: String, arity: usize, given: usize },
    #[error("it is not a step of agent {0}")]
    OtherAgent(u32),
    #[error("{0} is no area")]
    NoArea(String),
    #[error("{0} is no human")]
    NoHuman(String),
}

/// `an ambulance team`, `a police force`.
pub(crate) fn article(noun: &str) -> String {
    let an = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if an { "an" } else { "a" })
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

/// The end of a planner's output, for an error message: its last lines, or nothing.
fn tail(output: &str) -> String {
    let lines: Vec<&str> = output.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return String::new();
    }
    let last = &lines[lines.len().saturating_sub(5)..];
    format!("; it said:\n{}", last.join("\n"))
}
