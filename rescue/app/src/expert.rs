//! The simulated expert at the trainer's place: it watches the command centre after every
//! step and, wherever the rules decide an entity's goal differently from what its policy
//! ([`rescue_expert`], `docs/expert.md`) wants, or the goal order ranks two classes of open goals
//! as the policy would not, it corrects the rules through knowledge acquisition
//! (`docs/language.md`), as a person at the screen would:
//!
//! - it replaces the decided value with the one it wants;
//! - from the differences the system offers, it picks those its policy tested to reach its
//!   judgement (for the goal order, a class's frame or a narrower one);
//! - it lets the system name the new cornerstone case;
//! - when the new rule would change the answer for stored cases, it judges each of them as
//!   it judges a live entity, and keeps the rule only if it wants every new answer.
//!
//! The expert reads what the centre knows of each entity (the values mirrored into it) and
//! what the rules decided; it never reads the rules. A correction it could not make (nothing
//! offered that its policy tests, or a stored case it would not see changed) is set aside
//! until the rules next change.

use framescript::kb::Value;
use framescript_runtime::acquire::{AcquireError, Proposal, Update};
use framescript_runtime::goals::State;
use framescript_runtime::live::{LiveError, LiveKb};
use rescue_centre::centre::{Centre, ORDER};
use rescue_centre::goal::GoalClass;
use rescue_centre::known::CentreWorld;
use rescue_expert::{Facts, Judgement, Test};
use std::collections::{BTreeMap, HashSet};

/// At most this many corrections a step: the rules are corrected again on the next step.
pub const MAX_PER_STEP: usize = 64;

/// One correction the expert made.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Correction {
    pub time: u32,
    /// The frame whose rules changed: `human`, `building`, `road` or `goal_order`.
    pub frame: String,
    /// The slot corrected: `goal`, or `before` for the goal order.
    pub slot: String,
    /// The instance corrected, or the pair of classes for the goal order.
    pub instance: String,
    /// What the rules decided.
    pub was: String,
    /// What the expert wanted.
    pub wanted: String,
    /// The differences it picked.
    pub picked: Vec<String>,
    /// The line of its policy (`docs/expert.md`).
    pub line: String,
    /// The new rule, as the formatter prints it.
    pub rule: String,
}

impl Correction {
    /// The correction as a line of a training session (`fsc train`).
    pub fn session_line(&self) -> String {
        let target = match self.slot.as_str() {
            "before" => format!("before({})", self.instance),
            slot => format!("{} {slot}", self.instance),
        };
        format!("correct {target} = {} pick {}", self.wanted, self.picked.join(" and "))
    }
}

/// A correction the expert wanted and could not make.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct SetAside {
    pub time: u32,
    pub instance: String,
    pub wanted: String,
    pub why: String,
}

/// Why the expert stopped: the knowledge base failed, not the expert's judgement.
#[derive(Debug, thiserror::Error)]
pub enum ExpertError {
    #[error("step {time}: correcting {instance}: {reason}")]
    Live { time: u32, instance: String, reason: Box<LiveError> },
}

/// The expert and what it did.
#[derive(Debug, Clone, Default)]
pub struct Expert {
    corrections: Vec<Correction>,
    set_aside: Vec<SetAside>,
    /// Instances (or class pairs) and the value wanted, set aside until the rules change.
    waiting: HashSet<(String, String)>,
    /// Steps watched.
    looks: usize,
}

/// A disagreement: the instance, what was decided, what is wanted and why.
struct Wrong {
    frame: &'static str,
    slot: &'static str,
    instance: String,
    args: Vec<&'static str>,
    was: String,
    judgement: Judgement,
}

impl Expert {
    pub fn new() -> Expert {
        Expert::default()
    }

    pub fn corrections(&self) -> &[Correction] {
        &self.corrections
    }

    /// Each correction set aside, once per step it was wanted and could not be made.
    pub fn set_aside(&self) -> &[SetAside] {
        &self.set_aside
    }

    /// How many steps it has watched.
    pub fn looks(&self) -> usize {
        self.looks
    }

    /// Starts watching another city: what it set aside on the last one was about its entities.
    pub fn new_city(&mut self) {
        self.waiting.clear();
    }

    /// Looks at the centre after a step and corrects what it finds decided wrongly, one
    /// correction at a time, each seen by the next; gives how many it made. The new rules
    /// decide from the next step on.
    pub fn watch(&mut self, centre: &mut Centre, known: &CentreWorld, time: u32) -> Result<usize, ExpertError> {
        self.looks += 1;
        let mut made = 0;
        while made < MAX_PER_STEP {
            let Some(wrong) = self.first_wrong(centre, known) else { break };
            let key = (wrong.instance.clone(), wrong.judgement.wanted.to_string());
            let kb = centre.mirror_mut().kb_mut();
            match teach(kb, &wrong) {
                Ok((update, picked)) => {
                    let rule = update.rule_text.clone();
                    kb.commit(update).map_err(|reason| ExpertError::Live {
                        time,
                        instance: wrong.instance.clone(),
                        reason: Box::new(reason),
                    })?;
                    centre.rules_changed();
                    self.waiting.clear();
                    self.corrections.push(Correction {
                        time,
                        frame: wrong.frame.to_string(),
                        slot: wrong.slot.to_string(),
                        instance: wrong.instance,
                        was: wrong.was,
                        wanted: wrong.judgement.wanted.to_string(),
                        picked,
                        line: wrong.judgement.line.to_string(),
                        rule,
                    });
                    made += 1;
                }
                Err(why) => {
                    // Tried again after a later correction the same step, it counts once.
                    let again = self
                        .set_aside
                        .iter()
                        .rev()
                        .take_while(|s| s.time == time)
                        .any(|s| s.instance == key.0 && s.wanted == key.1);
                    if !again {
                        self.set_aside.push(SetAside { time, instance: wrong.instance, wanted: key.1.clone(), why });
                    }
                    self.waiting.insert(key);
                }
            }
        }
        Ok(made)
    }

    /// The first entity (humans, buildings, roads, each in creation order), then the first
    /// pair of open goal classes, that the rules decide otherwise than the expert wants.
    fn first_wrong(&self, centre: &mut Centre, known: &CentreWorld) -> Option<Wrong> {
        let kb = centre.mirror_mut().kb_mut();
        for frame in rescue_expert::FRAMES {
            for (instance, was) in decided(kb, frame) {
                let Some(judgement) = judgement_of(kb, frame, &instance) else { continue };
                if judgement.wanted != was && !self.waiting.contains(&(instance.clone(), judgement.wanted.to_string()))
                {
                    return Some(Wrong { frame, slot: "goal", instance, args: Vec::new(), was, judgement });
                }
            }
        }
        let mut open: Vec<GoalClass> = centre
            .goals()
            .open()
            .filter(|g| !matches!(g.state, State::Deferred))
            .filter_map(|g| centre.class_of(g.id, known))
            .collect();
        open.sort_unstable();
        open.dedup();
        for &a in &open {
            for &b in &open {
                if a == b {
                    continue;
                }
                let judgement = rescue_expert::before(a.frame(), b.frame());
                let was = if centre.order().before(a, b) { "true" } else { "false" };
                let instance = format!("{}, {}", a.frame(), b.frame());
                if judgement.wanted != was && !self.waiting.contains(&(instance.clone(), judgement.wanted.to_string()))
                {
                    return Some(Wrong {
                        frame: "goal_order",
                        slot: "before",
                        instance,
                        args: vec![a.frame(), b.frame()],
                        was: was.to_string(),
                        judgement,
                    });
                }
            }
        }
        None
    }
}

/// Every instance of `frame` with its goal as the rules decide it, in creation order.
pub fn decided(kb: &mut LiveKb, frame: &str) -> Vec<(String, String)> {
    let mut out: Vec<(u64, String, String)> = Vec::new();
    let _ = kb.decide_each(frame, "goal", |seq, name, v| out.push((seq, name.to_string(), atom_text(v))));
    out.sort_unstable();
    out.into_iter().map(|(_, name, v)| (name, v)).collect()
}

/// What the expert wants of a live instance of `frame`, from the values stored in it: what
/// the centre knows, never what a rule decides.
pub fn judgement_of(kb: &LiveKb, frame: &str, instance: &str) -> Option<Judgement> {
    rescue_expert::judge(frame, &facts(&kb.stored(instance).ok()?))
}

/// The correction, not yet kept, and the differences picked; or why the expert would not
/// make it.
fn teach(kb: &mut LiveKb, wrong: &Wrong) -> Result<(Update, Vec<String>), String> {
    let wanted = Value::Atom(wrong.judgement.wanted.to_string());
    let proposal = match wrong.slot {
        "before" => kb.correct(ORDER, "before", &wrong.args, wanted),
        slot => kb.correct(&wrong.instance, slot, &[], wanted),
    }
    .map_err(|e: AcquireError| e.to_string())?;
    let picks = choose(&proposal, &wrong.judgement.because);
    if picks.is_empty() {
        let offered: Vec<&str> = proposal.differences.iter().map(|d| d.text.as_str()).collect();
        return Err(format!(
            "none of the differences offered ({}) is what it tested ({})",
            offered.join(", "),
            wrong.judgement.because.iter().map(Test::to_string).collect::<Vec<_>>().join(", ")
        ));
    }
    let update = kb.apply(&proposal, &picks, None).map_err(|e| e.to_string())?;
    for change in &update.changes {
        let judged = judge_case(kb, wrong.frame, &change.case);
        let after = atom_text(change.after.as_ref());
        if judged.as_deref() != Some(after.as_str()) {
            return Err(format!(
                "the rule would give stored case `{}` {after}, where it wants {}",
                change.case,
                judged.unwrap_or_else(|| "no judgement".into())
            ));
        }
    }
    let picked = picks.iter().map(|&i| proposal.differences[i].text.clone()).collect();
    Ok((update, picked))
}

/// The differences offered that the expert's tests name; for the goal order, when a tested
/// class is not offered, a narrower one that is (the pair's own classes).
fn choose(proposal: &Proposal, tests: &[Test]) -> Vec<usize> {
    let mut picks: Vec<usize> = tests.iter().filter_map(|t| proposal.find(&t.to_string()).ok()).collect();
    for t in tests {
        if let Test::Is(param, class) = t {
            if param != "GoalA" && param != "GoalB" {
                continue;
            }
            if proposal.find(&t.to_string()).is_ok() {
                continue;
            }
            let narrower = rescue_expert::GOAL_FRAMES
                .iter()
                .filter(|(_, parent)| *parent == Some(class.as_str()))
                .find_map(|(frame, _)| proposal.find(&format!("{param} == {frame}")).ok());
            picks.extend(narrower);
        }
    }
    picks.sort_unstable();
    picks.dedup();
    picks
}

/// What the expert wants of a stored cornerstone case, judged like a live entity: a case of
/// the goal order is its pair, `before(A, B)`.
fn judge_case(kb: &LiveKb, frame: &str, case: &str) -> Option<String> {
    if frame == "goal_order" {
        let pair = case.strip_prefix("before(")?.strip_suffix(')')?;
        let (a, b) = pair.split_once(',')?;
        return Some(rescue_expert::before(a.trim(), b.trim()).wanted.to_string());
    }
    let values = kb.knowledge().kb().case(case).map(|c| c.values.clone()).unwrap_or_default();
    rescue_expert::judge(frame, &facts(&values)).map(|j| j.wanted.to_string())
}

fn facts(values: &[(String, Value)]) -> Facts {
    Facts::new(values.iter().filter_map(|(slot, v)| match v {
        Value::Atom(a) => Some((slot.clone(), a.clone())),
        _ => None,
    }))
}

fn atom_text(v: Option<&Value>) -> String {
    match v {
        Some(Value::Atom(a)) => a.clone(),
        Some(other) => other.to_string(),
        None => "none".to_string(),
    }
}

/// Corrections counted by what they changed: (frame, slot, value wanted) → count.
pub fn tally(corrections: &[Correction]) -> BTreeMap<(String, String, String), usize> {
    let mut out = BTreeMap::new();
    for c in corrections {
        *out.entry((c.frame.clone(), c.slot.clone(), c.wanted.clone())).or_insert(0) += 1;
    }
    out
}
