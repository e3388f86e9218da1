//! The conclusions the centre does not formulate as goals for now, though the rules decide
//! them (`docs/centre.md`):
//!
//! - **settled**: a goal that was achieved or failed while the rules still decided it (a
//!   buried human known dead), until the rules stop deciding it;
//! - **given up**: a goal whose plans kept failing, until what they depended on changes (what
//!   the centre knows of the target, or a road known blocked that opens) or the rules stop
//!   deciding it.
//!
//! Every change is logged with its step, so that a rewind finds them as they stood.

use crate::formulate::Formulated;
use crate::goal::{GoalKind, Target};
use crate::known::CentreWorld;
use crate::plan::Facts;
use rescue_world::map::AreaIdx;
use std::collections::{HashMap, HashSet};

/// What the centre knows of a goal's target that its plans depend on: for a human, where it
/// is, whether it is buried, alive and carried (not its health, which falls every step while
/// it is buried); for an area, its fire and its debris.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TargetFacts {
    Human(Option<(AreaIdx, bool, bool, Option<u32>)>),
    Area(Option<u8>, Option<u64>),
}

impl TargetFacts {
    fn of(known: &CentreWorld, target: Target) -> TargetFacts {
        match target {
            Target::Human(id) => TargetFacts::Human(known.human(id).map(|k| {
                let h = &k.value;
                (h.area, h.buriedness > 0, h.alive(), h.carried_by)
            })),
            Target::Area(a) => TargetFacts::Area(known.fieryness(a), known.debris(a)),
        }
    }
}

/// A goal given up, as things stood then.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct GivenUp {
    facts: TargetFacts,
    /// Roads opened before it was given up.
    openings: usize,
}

#[derive(Debug, Clone)]
enum Change {
    Settle(GoalKind, String),
    GiveUp(GoalKind, String, GivenUp),
    Forget(GoalKind, String),
    RoadOpened,
}

/// The conclusions withheld, by kind and instance, and how they came to be.
#[derive(Debug, Clone, Default)]
pub(crate) struct Withheld {
    settled: HashMap<GoalKind, HashSet<String>>,
    given_up: HashMap<GoalKind, HashMap<String, GivenUp>>,
    /// Times a road known blocked came to be known passable: a route that did not exist can
    /// only appear then.
    openings: usize,
    log: Vec<(u32, Change)>,
}

impl Withheld {
    /// Forgets the conclusions the rules no longer decide (`decides` says which they do).
    pub fn keep_decided(&mut self, time: u32, decides: impl Fn(GoalKind, &str) -> bool) {
        let mut gone = Vec::new();
        for (&kind, instances) in &self.settled {
            gone.extend(instances.iter().filter(|i| !decides(kind, i)).map(|i| (kind, i.clone())));
        }
        for (&kind, instances) in &self.given_up {
            gone.extend(instances.keys().filter(|i| !decides(kind, i)).map(|i| (kind, i.clone())));
        }
        for (kind, instance) in gone {
            self.apply(time, Change::Forget(kind, instance));
        }
    }

    /// The instances of every conclusion withheld.
    pub fn instances(&self) -> impl Iterator<Item = &String> {
        self.settled.values().flatten().chain(self.given_up.values().flat_map(|i| i.keys()))
    }

    /// Whether the conclusion is withheld now, as [`Withheld::withholds`] last found.
    pub fn holds_back(&self, kind: GoalKind, instance: &str) -> bool {
        self.settled.get(&kind).is_some_and(|i| i.contains(instance))
            || self.given_up.get(&kind).is_some_and(|i| i.contains_key(instance))
    }

    /// Whether `f` is not to be formulated now. A goal given up whose target or roads have
    /// changed since is forgotten: it gets a fresh attempt.
    pub fn withholds(&mut self, time: u32, known: &CentreWorld, f: &Formulated) -> bool {
        if self.settled.get(&f.kind).is_some_and(|i| i.contains(&f.instance)) {
            return true;
        }
        let Some(was) = self.given_up.get(&f.kind).and_then(|i| i.get(&f.instance)) else { return false };
        if *was == (GivenUp { facts: TargetFacts::of(known, f.target), openings: self.openings }) {
            return true;
        }
        self.apply(time, Change::Forget(f.kind, f.instance.clone()));
        false
    }

    /// A goal ended while the rules still decide it.
    pub fn settle(&mut self, time: u32, kind: GoalKind, instance: String) {
        self.apply(time, Change::Settle(kind, instance));
    }

    /// A goal whose plans kept failing, with what the centre knows of its target now.
    pub fn give_up(&mut self, time: u32, known: &CentreWorld, kind: GoalKind, instance: String, target: Target) {
        let given_up = GivenUp { facts: TargetFacts::of(known, target), openings: self.openings };
        self.apply(time, Change::GiveUp(kind, instance, given_up));
    }

    /// A road known blocked came to be known passable.
    pub fn road_opened(&mut self, time: u32) {
        self.apply(time, Change::RoadOpened);
    }

    /// As they stood at the start of step `time`.
    pub fn rewind(&mut self, time: u32) {
        let log = std::mem::take(&mut self.log);
        *self = Withheld::default();
        for (t, change) in log.into_iter().take_while(|(t, _)| *t < time) {
            self.apply(t, change);
        }
    }

    fn apply(&mut self, time: u32, change: Change) {
        match &change {
            Change::Settle(kind, instance) => {
                self.settled.entry(*kind).or_default().insert(instance.clone());
            }
            Change::GiveUp(kind, instance, given_up) => {
                self.given_up.entry(*kind).or_default().insert(instance.clone(), *given_up);
            }
            Change::Forget(kind, instance) => {
                if let Some(i) = self.settled.get_mut(kind) {
                    i.remove(instance);
                }
                if let Some(i) = self.given_up.get_mut(kind) {
                    i.remove(instance);
                }
            }
            Change::RoadOpened => self.openings += 1,
        }
        self.log.push((time, change));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rescue_world::sim::perception::SeenHuman;
    use rescue_world::sim::{City, HumanKind, Observation, Params};

    fn city() -> City {
        let spec = rescue_world::generate::Spec::new(20, 40, 2, 3, 1);
        let generated = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
        City::new(generated.map, generated.scenario, spec.settings(), Params::default())
    }

    /// The centre told, at `time`, of human 7 in area 0 with this buriedness and health.
    fn tell(known: &mut CentreWorld, time: u32, buriedness: u32, hp: u32) {
        let mut obs = Observation::empty(time, AreaIdx(0));
        let kind = HumanKind::PoliceForce;
        obs.humans.push(SeenHuman { id: 7, kind, area: AreaIdx(0), carried_by: None, hp, damage: 10, buriedness });
        known.merge(1, &obs);
    }

    fn rescue() -> Formulated {
        Formulated { instance: "human_7".into(), kind: GoalKind::Rescue, target: Target::Human(7) }
    }

    #[test]
    fn a_goal_given_up_waits_for_its_target_or_a_road_to_change() {
        let city = city();
        let mut known = CentreWorld::new(&city);
        tell(&mut known, 1, 40, 9000);
        let mut w = Withheld::default();
        let f = rescue();
        assert!(!w.withholds(1, &known, &f));
        w.give_up(2, &known, f.kind, f.instance.clone(), f.target);
        assert!(w.withholds(3, &known, &f));
        // Its health falls while it is buried: the same facts for its plans.
        tell(&mut known, 4, 40, 8000);
        assert!(w.withholds(4, &known, &f));
        // A road opens: a fresh attempt, and it is forgotten.
        w.road_opened(5);
        assert!(!w.withholds(5, &known, &f));
        assert!(!w.withholds(6, &known, &f));
        // Given up again, then dug out by someone: what is known of it changed.
        w.give_up(7, &known, f.kind, f.instance.clone(), f.target);
        assert!(w.withholds(8, &known, &f));
        tell(&mut known, 9, 0, 8000);
        assert!(!w.withholds(9, &known, &f));
        // Given up, then no longer decided: forgotten.
        w.give_up(10, &known, f.kind, f.instance.clone(), f.target);
        w.keep_decided(11, |_, _| false);
        assert!(!w.withholds(12, &known, &f));
    }

    #[test]
    fn a_rewind_finds_them_as_they_stood() {
        let city = city();
        let mut known = CentreWorld::new(&city);
        tell(&mut known, 1, 40, 9000);
        let mut w = Withheld::default();
        let f = rescue();
        let scout =
            Formulated { instance: "building_1".into(), kind: GoalKind::Scout, target: Target::Area(AreaIdx(1)) };
        w.give_up(2, &known, f.kind, f.instance.clone(), f.target);
        w.settle(3, scout.kind, scout.instance.clone());
        w.road_opened(4);
        assert!(!w.withholds(5, &known, &f) && w.withholds(5, &known, &scout));
        let mut at_3 = w.clone();
        at_3.rewind(3);
        assert!(at_3.withholds(3, &known, &f) && !at_3.withholds(3, &known, &scout));
        w.rewind(5);
        assert!(!w.withholds(5, &known, &f) && w.withholds(5, &known, &scout));
        w.rewind(0);
        assert!(!w.withholds(0, &known, &f) && !w.withholds(0, &known, &scout));
    }
}
