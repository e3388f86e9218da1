//! The simulated expert: a policy, written apart from the rules, that says what goal a
//! competent trainer wants for each entity the command centre knows, and which classes of
//! goals it wants done first (`docs/expert.md` gives each judgement and its reason).
//!
//! The policy reads an entity as its [`Facts`]: the values of the slots the centre mirrors
//! (`type`, `buriedness`, `health`, `place` of a human; `scouted`, `fieryness` of a building;
//! `blocked`, `requested`, `has_civilians`, `to_refuge` of a road), which are what the centre
//! knows, not what any rule decided. Each [`Judgement`] names the tests the policy made to
//! reach it, so that a trainer acting for the expert can pick, among the differences knowledge
//! acquisition offers, those its policy tested. This crate depends on no rule engine: it
//! cannot read the rules it judges.

mod entities;
mod order;

pub use entities::{judge, FRAMES};
pub use order::{before, GOAL_FRAMES};

use std::fmt;

/// What the centre knows of one entity: slot and value, as the rules' atoms.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Facts {
    values: Vec<(String, String)>,
}

impl Facts {
    pub fn new<S: Into<String>, V: Into<String>>(values: impl IntoIterator<Item = (S, V)>) -> Facts {
        Facts { values: values.into_iter().map(|(s, v)| (s.into(), v.into())).collect() }
    }

    /// The value of a slot, if known.
    pub fn get(&self, slot: &str) -> Option<&str> {
        self.values.iter().find(|(s, _)| s == slot).map(|(_, v)| v.as_str())
    }
}

/// One test of the policy, in the words of knowledge acquisition's differences.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Test {
    /// `SLOT == value`.
    Is(String, String),
    /// `SLOT != value`.
    IsNot(String, String),
}

impl Test {
    pub fn is(slot: &str, value: &str) -> Test {
        Test::Is(slot.to_string(), value.to_string())
    }

    pub fn is_not(slot: &str, value: &str) -> Test {
        Test::IsNot(slot.to_string(), value.to_string())
    }

    pub fn slot(&self) -> &str {
        match self {
            Test::Is(s, _) | Test::IsNot(s, _) => s,
        }
    }
}

impl fmt::Display for Test {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Test::Is(s, v) => write!(f, "{s} == {v}"),
            Test::IsNot(s, v) => write!(f, "{s} != {v}"),
        }
    }
}

/// What the expert wants, and why.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Judgement {
    /// The value wanted: a goal conclusion, or `true`/`false` for the goal order.
    pub wanted: &'static str,
    /// The tests that led to it, each true of the entity.
    pub because: Vec<Test>,
    /// The line of the policy that decided it (`docs/expert.md`).
    pub line: &'static str,
}
