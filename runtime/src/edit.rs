//! An edit of the knowledge: one new rule at a place in a slot's rule tree, and the cornerstone
//! case it comes with. Knowledge acquisition produces edits, the journal stores them, and
//! loading replays them, all through [`Knowledge::apply`].

use crate::knowledge::{Knowledge, Rejected};
use framescript::syntax::ast::{Chain, FacetKind, InstanceDecl, Item, Rule};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Where a new rule goes, relative to the rule evaluated last (numbered from 1 in source order
/// within the slot, as in traces).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// The last rule of the rule's except chain (its first one if it has none).
    ExceptOf(usize),
    /// The rule's else: the next rule of its chain.
    ElseOf(usize),
}

impl fmt::Display for Placement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Placement::ExceptOf(n) => write!(f, "an exception of rule {n}"),
            Placement::ElseOf(n) => write!(f, "the else of rule {n}"),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Edit {
    /// The generic frame that declares the slot.
    pub frame: String,
    pub slot: String,
    pub placement: Placement,
    pub rule: Rule,
    /// The new cornerstone case, when the rule names one.
    pub case: Option<InstanceDecl>,
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum EditError {
    /// The frame, the slot, its rules or the rule numbered do not exist.
    #[error("{0}")]
    NoPlace(String),
    /// The knowledge with the edit does not check.
    #[error("the edited knowledge base does not check:\n{0}")]
    Check(Rejected),
}

impl Edit {
    /// The new rule as the formatter prints it.
    pub fn rule_text(&self) -> String {
        let mut text = String::new();
        framescript::format::format_chain(&mut text, &Chain { rules: vec![self.rule.clone()] }, 0);
        text.trim_end().to_string()
    }

    /// The correction in a line: the slot, the rule with its conclusion and cornerstone:
    /// `building goal: if this fieryness == heating then douse because case_building_1`.
    pub fn describe(&self) -> String {
        format!("{} {}: {}", self.frame, self.slot, self.rule_text())
    }
}

impl Knowledge {
    /// The knowledge with the edit made; `self` is unchanged.
    pub fn apply(&self, edit: &Edit) -> Result<Knowledge, EditError> {
        let mut program = (*self.program()).clone();
        let chain = program
            .items
            .iter_mut()
            .find_map(|item| match item {
                Item::Frame(f) if f.name.text == edit.frame => Some(f),
                _ => None,
            })
            .ok_or_else(|| EditError::NoPlace(format!("no generic frame `{}`", edit.frame)))?
            .slots
            .iter_mut()
            .find(|s| s.name.text == edit.slot)
            .ok_or_else(|| EditError::NoPlace(format!("`{}` has no slot `{}`", edit.frame, edit.slot)))?
            .facets
            .iter_mut()
            .find_map(|facet| match &mut facet.kind {
                FacetKind::IfNeeded(chain) => Some(chain),
                _ => None,
            })
            .ok_or_else(|| EditError::NoPlace(format!("slot `{}` of `{}` has no rules", edit.slot, edit.frame)))?;
        let (n, except) = match edit.placement {
            Placement::ExceptOf(n) => (n, true),
            Placement::ElseOf(n) => (n, false),
        };
        let (chain, position) = locate(chain, n)
            .ok_or_else(|| EditError::NoPlace(format!("slot `{}` of `{}` has no rule {n}", edit.slot, edit.frame)))?;
        if except {
            chain.rules[position]
                .except
                .get_or_insert_with(|| Chain { rules: Vec::new() })
                .rules
                .push(edit.rule.clone());
        } else {
            chain.rules.insert(position + 1, edit.rule.clone());
        }
        if let Some(case) = &edit.case {
            program.items.push(Item::Instance(case.clone()));
        }
        Knowledge::from_edit("the edited knowledge base", program).map_err(EditError::Check)
    }
}

/// The chain that holds rule `n` (numbered from 1 in pre-order, as the checker numbers them)
/// and the rule's position in it.
pub fn locate(chain: &mut Chain, n: usize) -> Option<(&mut Chain, usize)> {
    let path = path_to(chain, n)?;
    let (&last, outer) = path.split_last()?;
    let mut chain = chain;
    for &i in outer {
        chain = chain.rules[i].except.as_mut()?;
    }
    Some((chain, last))
}

/// Rule `n` of a chain (numbered from 1 in pre-order).
pub fn rule_at(chain: &Chain, n: usize) -> Option<&Rule> {
    let path = path_to(chain, n)?;
    let (&last, outer) = path.split_last()?;
    let mut chain = chain;
    for &i in outer {
        chain = chain.rules[i].except.as_ref()?;
    }
    chain.rules.get(last)
}

/// The positions that lead to rule `n`: in the chain, then in that rule's except chain, and so
/// on. A loop along each chain, so long else chains cost no stack.
fn path_to(chain: &Chain, n: usize) -> Option<Vec<usize>> {
    let mut path = Vec::new();
    let mut chain = chain;
    let mut first = 1;
    'descend: loop {
        for (i, rule) in chain.rules.iter().enumerate() {
            if first == n {
                path.push(i);
                return Some(path);
            }
            let inside = rule.except.as_ref().map_or(0, count);
            if n <= first + inside {
                path.push(i);
                chain = rule.except.as_ref()?;
                first += 1;
                continue 'descend;
            }
            first += 1 + inside;
        }
        return None;
    }
}

/// Rules in a chain, exceptions included.
pub fn count(chain: &Chain) -> usize {
    chain.rules.iter().map(|r| 1 + r.except.as_ref().map_or(0, count)).sum()
}
