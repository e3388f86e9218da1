//! Each slot's rules as the tree they form, for showing to the trainer: a rule's exceptions
//! are its children, and the rules of one chain (each the `else` of the one before) are
//! siblings, in source order. Rule numbers are those of explanations and traces.

use framescript::kb::{Chain, KnowledgeBase};
use serde::Serialize;

/// The rules of one slot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlotRules {
    /// The generic frame that declares the slot.
    pub frame: String,
    pub slot: String,
    /// The slot's parameters (`GoalA`, `GoalB` for a relation), empty for a plain slot.
    pub params: Vec<String>,
    /// The top chain: tried in turn until one's condition holds.
    pub rules: Vec<RuleNode>,
}

/// One rule and its exceptions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleNode {
    /// 1-based, in source order within the slot.
    pub number: usize,
    /// As the formatter prints it.
    pub text: String,
    /// The cornerstone case its `because` names, if it names one.
    pub cornerstone: Option<String>,
    /// Tried when this rule's condition holds; the first that holds overrides it.
    pub except: Vec<RuleNode>,
}

/// The rules of every slot that has them, frame by frame in declaration order.
pub fn rule_trees(kb: &KnowledgeBase) -> Vec<SlotRules> {
    let mut out = Vec::new();
    for frame in kb.frames.iter() {
        for slot in &frame.slots {
            let Some(rules) = &slot.rule else { continue };
            out.push(SlotRules {
                frame: frame.name.clone(),
                slot: slot.name.clone(),
                params: slot.params.iter().map(|(name, _)| name.clone()).collect(),
                rules: nodes(&rules.chain, &rules.rules),
            });
        }
    }
    out
}

fn nodes(chain: &Chain, info: &[framescript::kb::RuleInfo]) -> Vec<RuleNode> {
    chain
        .rules
        .iter()
        .map(|rule| {
            let i = &info[rule.id];
            RuleNode {
                number: i.number,
                text: i.text.clone(),
                cornerstone: i.cornerstone.clone(),
                except: rule.except.as_ref().map_or_else(Vec::new, |c| nodes(c, info)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Knowledge;

    #[test]
    fn exceptions_are_children_and_a_chain_is_siblings() {
        let text = "
building ako object with
    fieryness:
        range [unburnt, burning, burnt]
    goal:
        range [none, douse, scout]
        if_needed
            if true then none because b0
                except
                if this fieryness == burning then douse because b1
                    except
                    if this fieryness == burnt then none because b3
                else
                if this fieryness == unburnt then scout because b2
";
        let knowledge = Knowledge::parse("b.fs", text).unwrap();
        let trees = rule_trees(knowledge.kb());
        let shape: Vec<String> = trees.iter().map(|t| format!("{}.{}", t.frame, t.slot)).collect();
        assert_eq!(shape, ["building.goal"]);
        let top = &trees[0].rules;
        assert_eq!(top.len(), 1);
        assert_eq!((top[0].number, top[0].text.as_str()), (1, "if true then none because b0"));
        let except: Vec<(usize, &str, Option<&str>)> =
            top[0].except.iter().map(|r| (r.number, r.text.as_str(), r.cornerstone.as_deref())).collect();
        assert_eq!(
            except,
            [
                (2, "if this fieryness == burning then douse because b1", Some("b1")),
                (4, "if this fieryness == unburnt then scout because b2", Some("b2")),
            ]
        );
        assert_eq!(top[0].except[0].except[0].number, 3);
        assert!(top[0].except[1].except.is_empty());
    }
}
