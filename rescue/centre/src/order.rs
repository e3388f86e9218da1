//! The goal order: which classes of goals come before which, as the `before(GoalA, GoalB)`
//! relation of the rules says (the rescue example's goal order, `docs/language.md`). A class
//! is a goal kind's generic frame or a frame below it ([`GoalClass`]); the relation is over
//! classes, so it is asked once for every pair and kept until the rules change. It is a partial
//! order: classes it does not order are equal, and selection breaks their ties by travel cost.
//!
//! Rules written before a class existed have no frame for it: such a class is asked as its
//! parent, so that saved knowledge keeps ordering what it ordered.

use crate::goal::{GoalClass, GOAL_CLASSES};
use framescript::kb::Value;
use framescript_runtime::live::{LiveError, LiveKb};

const N: usize = GOAL_CLASSES.len();

/// `before[a][b]`: goals of class a come before goals of class b.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Order {
    before: [[bool; N]; N],
}

fn index(class: GoalClass) -> usize {
    GOAL_CLASSES.iter().position(|&k| k == class).unwrap_or(0)
}

impl Order {
    /// Asks the relation `before` of the instance `order` for every pair of classes. A pair it
    /// gives no value for is unordered.
    pub fn ask(kb: &mut LiveKb, instance: &str) -> Result<Order, LiveError> {
        let frames = GOAL_CLASSES.map(|c| {
            let has = |c: GoalClass| kb.knowledge().kb().frame(c.frame()).is_some();
            match c.parent() {
                Some(p) if !has(c) => p.frame(),
                _ => c.frame(),
            }
        });
        let mut before = [[false; N]; N];
        for i in 0..N {
            for j in 0..N {
                if frames[i] != frames[j] {
                    let answer = kb.ask(instance, "before", &[frames[i], frames[j]])?;
                    before[i][j] = answer == Some(Value::Atom("true".into()));
                }
            }
        }
        Ok(Order { before })
    }

    /// No class before another.
    pub fn none() -> Order {
        Order { before: [[false; N]; N] }
    }

    pub fn before(&self, a: GoalClass, b: GoalClass) -> bool {
        self.before[index(a)][index(b)]
    }

    /// How many classes come before this one: goals of a lower rank are selected first.
    pub fn rank(&self, class: GoalClass) -> usize {
        let k = index(class);
        (0..N).filter(|&j| self.before[j][k]).count()
    }

    /// The pairs it orders, for reports.
    pub fn pairs(&self) -> Vec<(GoalClass, GoalClass)> {
        let mut out = Vec::new();
        for (i, &a) in GOAL_CLASSES.iter().enumerate() {
            for (j, &b) in GOAL_CLASSES.iter().enumerate() {
                if self.before[i][j] {
                    out.push((a, b));
                }
            }
        }
        out
    }
}

/// The most ranks there can be: one per class.
pub const RANKS: usize = N;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formulate::RULES;
    use framescript_runtime::Knowledge;
    use GoalClass::*;

    #[test]
    fn the_built_in_order_puts_every_class_before_scouting() {
        let mut kb = LiveKb::new(Knowledge::parse("rescue.fs", RULES).unwrap()).unwrap();
        let order = Order::ask(&mut kb, "order").unwrap();
        assert_eq!(
            order.pairs(),
            [(Rescue, Scout), (CriticalRescue, Scout), (Clear, Scout), (RefugeClear, Scout), (Douse, Scout)]
        );
        assert!(!order.before(Rescue, Douse), "a partial order");
        assert!(!order.before(CriticalRescue, Rescue), "the published order does not rank the critical first");
        assert_eq!(GOAL_CLASSES.map(|k| order.rank(k)), [0, 0, 0, 0, 0, 5]);
        assert_eq!(Order::none().rank(Scout), 0);
    }

    #[test]
    fn rules_without_a_class_frame_ask_it_as_its_parent() {
        let old = RULES.replace("criticalRescueGoal ako rescueGoal;", "").replace("refugeClearGoal ako clearGoal;", "");
        let mut kb = LiveKb::new(Knowledge::parse("old.fs", &old).unwrap()).unwrap();
        let order = Order::ask(&mut kb, "order").unwrap();
        assert!(order.before(CriticalRescue, Scout) && order.before(RefugeClear, Scout));
        assert!(!order.before(CriticalRescue, Rescue) && !order.before(Rescue, CriticalRescue));
    }

    #[test]
    fn an_unknown_order_instance_is_an_error() {
        let mut kb = LiveKb::new(Knowledge::parse("rescue.fs", RULES).unwrap()).unwrap();
        assert!(Order::ask(&mut kb, "no_such_order").is_err());
    }
}
