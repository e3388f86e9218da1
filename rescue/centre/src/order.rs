//! The goal order: which kinds of goals come before which, as the `before(GoalA, GoalB)`
//! relation of the rules says (the rescue example's goal order, `docs/language.md`). The relation is over kinds, so it is asked
//! once for every pair and kept until the rules change. It is a partial order: kinds it does
//! not order are equal, and selection breaks their ties by travel cost.

use crate::goal::GoalKind;
use framescript::kb::Value;
use framescript_runtime::live::{LiveError, LiveKb};

/// Every kind, in a fixed order (the rows and columns of [`Order`]).
pub const KINDS: [GoalKind; 4] = [GoalKind::Rescue, GoalKind::Clear, GoalKind::Douse, GoalKind::Scout];

/// `before[a][b]`: goals of kind a come before goals of kind b.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Order {
    before: [[bool; 4]; 4],
}

fn index(kind: GoalKind) -> usize {
    KINDS.iter().position(|&k| k == kind).unwrap_or(0)
}

impl Order {
    /// Asks the relation `before` of the instance `order` for every pair of kinds. A pair it
    /// gives no value for is unordered.
    pub fn ask(kb: &mut LiveKb, instance: &str) -> Result<Order, LiveError> {
        let mut before = [[false; 4]; 4];
        for (i, a) in KINDS.iter().enumerate() {
            for (j, b) in KINDS.iter().enumerate() {
                if i != j {
                    let answer = kb.ask(instance, "before", &[a.frame(), b.frame()])?;
                    before[i][j] = answer == Some(Value::Atom("true".into()));
                }
            }
        }
        Ok(Order { before })
    }

    /// No kind before another.
    pub fn none() -> Order {
        Order { before: [[false; 4]; 4] }
    }

    pub fn before(&self, a: GoalKind, b: GoalKind) -> bool {
        self.before[index(a)][index(b)]
    }

    /// How many kinds come before this one: goals of a lower rank are selected first.
    pub fn rank(&self, kind: GoalKind) -> usize {
        let k = index(kind);
        (0..4).filter(|&j| self.before[j][k]).count()
    }

    /// The pairs it orders, as `a < b` lines, for reports.
    pub fn pairs(&self) -> Vec<(GoalKind, GoalKind)> {
        let mut out = Vec::new();
        for (i, &a) in KINDS.iter().enumerate() {
            for (j, &b) in KINDS.iter().enumerate() {
                if self.before[i][j] {
                    out.push((a, b));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formulate::RULES;
    use framescript_runtime::Knowledge;

    #[test]
    fn the_built_in_order_puts_every_kind_before_scouting() {
        let mut kb = LiveKb::new(Knowledge::parse("rescue.fs", RULES).unwrap()).unwrap();
        let order = Order::ask(&mut kb, "order").unwrap();
        assert_eq!(
            order.pairs(),
            [
                (GoalKind::Rescue, GoalKind::Scout),
                (GoalKind::Clear, GoalKind::Scout),
                (GoalKind::Douse, GoalKind::Scout)
            ]
        );
        assert!(!order.before(GoalKind::Rescue, GoalKind::Douse), "a partial order");
        assert_eq!(KINDS.map(|k| order.rank(k)), [0, 0, 0, 3]);
        assert_eq!(Order::none().rank(GoalKind::Scout), 0);
    }

    #[test]
    fn an_unknown_order_instance_is_an_error() {
        let mut kb = LiveKb::new(Knowledge::parse("rescue.fs", RULES).unwrap()).unwrap();
        assert!(Order::ask(&mut kb, "no_such_order").is_err());
    }
}
