//! The scripted trainer of the published experiment: it watches the command centre after every
//! step, as the trainer of the paper watched the Expert GUI, and when the rules decide a goal
//! it knows to be wrong it stops and corrects it through knowledge acquisition (`docs/language.md`, knowledge acquisition):
//! it replaces the instance's `goal` with the right one, picks the differences its lesson
//! names, and names the new cornerstone case. When two kinds of goals are open that the goal
//! order leaves unordered and its lesson orders, it says which comes first. Each lesson is
//! taught once, at the first step its situation arises: what the rules learn depends on what
//! the city shows.
//!
//! The lessons are the building rules, the road rules and the goal order of the rescue example
//! (`docs/language.md`); their case names are the published ones.
//! On the first map (the test city) the trainer teaches the building rules, the first road
//! rule and the goal order; on a second map, after the rules were saved and imported, the
//! second road rule (blocked roads with civilians beside them), and whatever the first map
//! did not show.

use framescript::kb::Value;
use framescript_runtime::acquire::AcquireError;
use framescript_runtime::goals::State;
use framescript_runtime::live::LiveError;
use rescue_centre::centre::Centre;
use rescue_centre::goal::GoalKind;
use std::collections::HashSet;

/// "When an instance of `frame` has these slot values and its goal is not `goal`, make it
/// `goal`, picking these very differences."
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lesson {
    pub frame: &'static str,
    pub when: &'static [(&'static str, &'static str)],
    pub goal: &'static str,
    pub case: &'static str,
}

/// "Goals of kind `first` come before goals of kind `then`."
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OrderLesson {
    pub first: GoalKind,
    pub then: GoalKind,
}

/// The lessons of the rescue example (`docs/language.md`): the building rules, the first road
/// rule and the goal order, in the order they are checked each step.
pub const FIRST_MAP: [Lesson; 5] = [
    Lesson { frame: "building", when: &[("scouted", "no")], goal: "scout", case: "building1" },
    Lesson { frame: "building", when: &[("fieryness", "heating")], goal: "douse", case: "case_building_1" },
    Lesson { frame: "building", when: &[("fieryness", "burning")], goal: "douse", case: "case_building_2" },
    Lesson { frame: "building", when: &[("fieryness", "inferno")], goal: "douse", case: "case_building_3" },
    Lesson { frame: "road", when: &[("requested", "yes"), ("blocked", "yes")], goal: "unblock", case: "case_road_1" },
];

/// The second road rule of the rescue example (`docs/language.md`), taught on the second map.
pub const SECOND_MAP: [Lesson; 1] = [Lesson {
    frame: "road",
    when: &[("has_civilians", "yes"), ("blocked", "yes")],
    goal: "unblock",
    case: "case_road_2",
}];

/// The goal order of the rescue example (`docs/language.md`): rescuing, clearing and dousing
/// before scouting.
pub const ORDER: [OrderLesson; 3] = [
    OrderLesson { first: GoalKind::Rescue, then: GoalKind::Scout },
    OrderLesson { first: GoalKind::Clear, then: GoalKind::Scout },
    OrderLesson { first: GoalKind::Douse, then: GoalKind::Scout },
];

/// One correction the trainer made, as a line of a training session (`fsc train`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Taught {
    pub time: u32,
    pub line: String,
}

/// Why the trainer could not teach: the knowledge base refused a correction.
#[derive(Debug, thiserror::Error)]
#[error("step {time}: `{line}` was refused: {reason}")]
pub struct CorrectionRefused {
    pub time: u32,
    pub line: String,
    #[source]
    pub reason: Box<TeachError>,
}

/// Why knowledge acquisition refused a lesson's correction.
#[derive(Debug, thiserror::Error)]
pub enum TeachError {
    #[error(transparent)]
    Acquire(#[from] AcquireError),
    #[error(transparent)]
    Live(#[from] LiveError),
}

/// The scripted trainer and what it still has to teach.
#[derive(Debug, Clone)]
pub struct ScriptedTrainer {
    lessons: Vec<Lesson>,
    order: Vec<OrderLesson>,
    taught: Vec<Taught>,
}

impl ScriptedTrainer {
    pub fn new(lessons: &[Lesson], order: &[OrderLesson]) -> ScriptedTrainer {
        ScriptedTrainer { lessons: lessons.to_vec(), order: order.to_vec(), taught: Vec::new() }
    }

    /// The trainer of the first map.
    pub fn first_map() -> ScriptedTrainer {
        ScriptedTrainer::new(&FIRST_MAP, &ORDER)
    }

    /// The trainer of the second map: its own lesson, and what `first` left untaught.
    pub fn second_map(first: &ScriptedTrainer) -> ScriptedTrainer {
        let mut lessons = first.lessons.clone();
        lessons.extend(SECOND_MAP);
        ScriptedTrainer { lessons, order: first.order.clone(), taught: Vec::new() }
    }

    /// Lessons not taught yet (rules, then orders), for reports.
    pub fn untaught(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .lessons
            .iter()
            .map(|l| format!("{} goal = {} when {}", l.frame, l.goal, picks(l).join(" and ")))
            .collect();
        out.extend(self.order.iter().map(order_line));
        out
    }

    /// The corrections made so far.
    pub fn taught(&self) -> &[Taught] {
        &self.taught
    }

    /// Looks at the centre after a step and teaches every lesson whose situation it sees
    /// decided wrongly; gives how many corrections it made. The new rules decide from the
    /// next step on.
    pub fn watch(&mut self, centre: &mut Centre, time: u32) -> Result<usize, CorrectionRefused> {
        let mut made = 0;
        let mut left = Vec::new();
        for lesson in std::mem::take(&mut self.lessons) {
            match wrongly_decided(centre, &lesson) {
                Some(instance) => {
                    let line = correction_line(&instance, &lesson);
                    teach(centre, &instance, &lesson).map_err(|reason| CorrectionRefused {
                        time,
                        line: line.clone(),
                        reason: Box::new(reason),
                    })?;
                    self.taught.push(Taught { time, line });
                    made += 1;
                }
                None => left.push(lesson),
            }
        }
        self.lessons = left;
        let open: HashSet<&str> =
            centre.goals().open().filter(|g| !matches!(g.state, State::Deferred)).map(|g| g.kind.as_str()).collect();
        let seen: Vec<OrderLesson> = self
            .order
            .iter()
            .copied()
            .filter(|o| open.contains(o.first.name()) && open.contains(o.then.name()))
            .collect();
        for o in seen {
            if !centre.order().before(o.first, o.then) {
                let line = order_line(&o);
                teach_order(centre, &o).map_err(|reason| CorrectionRefused {
                    time,
                    line: line.clone(),
                    reason: Box::new(reason),
                })?;
                self.taught.push(Taught { time, line });
                made += 1;
            }
            self.order.retain(|x| *x != o);
        }
        if made > 0 {
            centre.rules_changed();
        }
        Ok(made)
    }
}

/// The first instance (in creation order) in the lesson's situation whose goal is not the
/// lesson's.
fn wrongly_decided(centre: &mut Centre, lesson: &Lesson) -> Option<String> {
    let kb = centre.mirror_mut().kb_mut();
    let mut candidates: Vec<(u64, String)> = Vec::new();
    kb.decide_each(lesson.frame, "goal", |seq, name, value| {
        if !matches!(value, Some(Value::Atom(a)) if a == lesson.goal) {
            candidates.push((seq, name.to_string()));
        }
    })
    .ok()?;
    candidates.sort();
    candidates.into_iter().map(|(_, name)| name).find(|name| {
        lesson.when.iter().all(|(slot, v)| matches!(kb.get(name, slot), Ok(Some(Value::Atom(a))) if a == *v))
    })
}

fn picks(lesson: &Lesson) -> Vec<String> {
    lesson.when.iter().map(|(slot, v)| format!("{slot} == {v}")).collect()
}

fn correction_line(instance: &str, lesson: &Lesson) -> String {
    format!("correct {instance} goal = {} pick {} because {}", lesson.goal, picks(lesson).join(" and "), lesson.case)
}

fn order_line(o: &OrderLesson) -> String {
    format!(
        "correct before({}, {}) = true pick GoalA == {} and GoalB == {}",
        o.first.frame(),
        o.then.frame(),
        o.first.frame(),
        o.then.frame()
    )
}

fn teach(centre: &mut Centre, instance: &str, lesson: &Lesson) -> Result<(), TeachError> {
    let kb = centre.mirror_mut().kb_mut();
    let proposal = kb.correct(instance, "goal", &[], Value::Atom(lesson.goal.into()))?;
    let picked = picks(lesson).iter().map(|p| proposal.find(p)).collect::<Result<Vec<_>, _>>()?;
    // The scripted trainer accepts the changes to stored cases that a rule brings: its lessons
    // are the published ones.
    let update = kb.apply(&proposal, &picked, Some(lesson.case))?;
    Ok(kb.commit(update)?)
}

/// Says that goals of kind `o.first` come before goals of kind `o.then`, through knowledge
/// acquisition on the goal order (the rescue example's goal order, `docs/language.md`), picking the two kinds; the centre's order
/// is asked again.
pub fn teach_order(centre: &mut Centre, o: &OrderLesson) -> Result<(), TeachError> {
    let kb = centre.mirror_mut().kb_mut();
    let (a, b) = (o.first.frame(), o.then.frame());
    let proposal = kb.correct(rescue_centre::centre::ORDER, "before", &[a, b], Value::Atom("true".into()))?;
    let wanted = [format!("GoalA == {a}"), format!("GoalB == {b}")];
    let picked = wanted.iter().map(|p| proposal.find(p)).collect::<Result<Vec<_>, _>>()?;
    let update = kb.apply(&proposal, &picked, None)?;
    kb.commit(update)?;
    centre.rules_changed();
    Ok(())
}
