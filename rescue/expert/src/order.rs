//! The expert's goal order, over the goal classes' generic frames: rescues, clearings and
//! fires before scouting (the published order), the critically injured before other rescues,
//! and the ways to refuges before other clearings.

use crate::{Judgement, Test};

/// The goal classes as the expert knows them: each frame and the frame it is a case of.
pub const GOAL_FRAMES: [(&str, Option<&str>); 6] = [
    ("rescueGoal", None),
    ("criticalRescueGoal", Some("rescueGoal")),
    ("clearGoal", None),
    ("refugeClearGoal", Some("clearGoal")),
    ("douseGoal", None),
    ("scoutGoal", None),
];

/// Which comes first, and why.
const FIRST: [(&str, &str, &str); 5] = [
    ("rescueGoal", "scoutGoal", "save lives before searching"),
    ("clearGoal", "scoutGoal", "open roads before searching"),
    ("douseGoal", "scoutGoal", "stop fires before searching"),
    ("criticalRescueGoal", "rescueGoal", "the critically injured first"),
    ("refugeClearGoal", "clearGoal", "the ways to refuges first"),
];

fn is_a(frame: &str, class: &str) -> bool {
    frame == class || GOAL_FRAMES.iter().any(|&(f, parent)| f == frame && parent == Some(class))
}

/// Whether goals of class `a` should come before goals of class `b` (two goal frames). A
/// class is a case of its parent, so what comes before a rescue comes before a critical one
/// too; the order never puts a class before its own case.
pub fn before(a: &str, b: &str) -> Judgement {
    for (first, then, line) in FIRST {
        if is_a(a, first) && is_a(b, then) && !is_a(b, a) {
            return Judgement {
                wanted: "true",
                because: vec![Test::is("GoalA", first), Test::is("GoalB", then)],
                line,
            };
        }
    }
    Judgement { wanted: "false", because: vec![Test::is("GoalA", a), Test::is("GoalB", b)], line: "no other order" }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order() {
        assert_eq!(before("rescueGoal", "scoutGoal").wanted, "true");
        assert_eq!(before("criticalRescueGoal", "scoutGoal").because[0], Test::is("GoalA", "rescueGoal"));
        assert_eq!(before("criticalRescueGoal", "rescueGoal").wanted, "true");
        assert_eq!(before("rescueGoal", "criticalRescueGoal").wanted, "false");
        assert_eq!(before("refugeClearGoal", "clearGoal").wanted, "true");
        assert_eq!(before("refugeClearGoal", "scoutGoal").wanted, "true");
        assert_eq!(before("scoutGoal", "rescueGoal").wanted, "false");
        assert_eq!(before("rescueGoal", "douseGoal").wanted, "false");
    }
}
