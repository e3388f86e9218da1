//! The goal lifecycle of a goal reasoner, independent of any domain: goals are formulated,
//! selected, expanded into a plan, committed to, dispatched and evaluated; they may be dropped,
//! deferred until conditions change, preempted by a more important goal, and re-expanded when
//! their plan fails; they are assigned to agents and re-assigned. After the goal lifecycle of
//! Roberts et al., "Iterative goal refinement for robotics" (ICAPS workshop on planning and
//! robotics, 2014), with the goal-reasoning vocabulary of the published rescue system.
//!
//! Every transition is recorded with its time and reason, so a goal's history can be asked
//! for. A transition the lifecycle does not allow is refused with an error that names the goal
//! and both states, and changes nothing.

use std::collections::HashMap;

/// A goal's number in its [`Goals`] book.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct GoalId(pub u32);

/// Where a goal is in its lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Known to be worth pursuing, not chosen yet.
    Formulated,
    /// Chosen to pursue.
    Selected,
    /// Has a plan.
    Expanded,
    /// Its plan and agent are fixed.
    Committed,
    /// Its plan is being carried out.
    Dispatched,
    /// Waits until conditions change (for instance a blocked path clears).
    Deferred,
    /// A more important goal took its agent; it may be selected again.
    Preempted,
    /// Done: what it wanted holds.
    Achieved,
    /// Done: it can no longer be achieved (a victim died, a building burnt out).
    Failed,
    /// Given up on purpose (no longer wanted).
    Dropped,
}

impl State {
    /// Achieved, failed or dropped: nothing more happens to the goal.
    pub fn is_final(self) -> bool {
        matches!(self, State::Achieved | State::Failed | State::Dropped)
    }

    /// Pursued now: selected, expanded, committed or dispatched.
    pub fn is_active(self) -> bool {
        matches!(self, State::Selected | State::Expanded | State::Committed | State::Dispatched)
    }

    /// Whether the lifecycle goes from `self` to `to`. Re-expansion is Expanded, Committed or
    /// Dispatched to Expanded; a deferred goal resumes as Formulated. A goal may be achieved
    /// from any state that is not final: what it wants can come to hold without it (another
    /// agent's work, a fire that burns out).
    pub fn allows(self, to: State) -> bool {
        use State::*;
        match (self, to) {
            (from, _) if from.is_final() => false,
            (_, Dropped | Failed | Achieved) => true,
            (Formulated, Selected | Deferred) => true,
            (Selected, Expanded | Formulated | Deferred | Preempted) => true,
            (Expanded, Expanded | Committed | Deferred | Preempted) => true,
            (Committed, Dispatched | Expanded | Preempted | Deferred) => true,
            (Dispatched, Expanded | Preempted | Deferred) => true,
            (Deferred, Formulated) => true,
            (Preempted, Selected | Formulated | Deferred) => true,
            _ => false,
        }
    }
}

/// One step of a goal's history.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Transition {
    pub time: u32,
    /// `None` for the goal's formulation.
    pub from: Option<State>,
    pub to: State,
    /// The agent pursuing it after the transition.
    pub agent: Option<String>,
    pub reason: String,
}

/// Another way to a goal than the plan its agent carries out, kept by EXPAND and COMMIT for
/// when that plan fails: what it does differently, its plan, its cost and how long it is
/// expected to take.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Alternative {
    /// What it does instead: `another refuge than building_960`, `another route, ...`.
    pub what: String,
    pub plan: Vec<String>,
    pub cost: u64,
    /// Steps of the run it is expected to take.
    pub duration: u32,
}

/// A goal: what is wanted of which entity (`rescue` of `civilian_977`), and its lifecycle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Goal {
    pub id: GoalId,
    /// What is wanted: the decided conclusion (`unbury`, `douse`, ...).
    pub kind: String,
    /// The entity it is about.
    pub target: String,
    pub state: State,
    pub agent: Option<String>,
    /// The plan's steps, as the planner wrote them.
    pub plan: Vec<String>,
    /// The other expansions kept for when the plan fails, the next one first.
    pub alternatives: Vec<Alternative>,
    /// What a deferred goal waits for.
    pub waiting_for: Option<String>,
    pub history: Vec<Transition>,
}

impl Goal {
    pub fn created(&self) -> u32 {
        self.history.first().map_or(0, |t| t.time)
    }
}

/// A transition the lifecycle refuses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GoalError {
    #[error("no goal {0}")]
    Unknown(u32),
    #[error("goal {id} ({kind} {target}) cannot go from {from:?} to {to:?}")]
    Transition { id: u32, kind: String, target: String, from: State, to: State },
    #[error("goal {id} ({kind} {target}) has no agent")]
    NoAgent { id: u32, kind: String, target: String },
}

/// Every goal of a run, and the counts a report needs.
#[derive(Debug, Clone, Default)]
pub struct Goals {
    goals: Vec<Goal>,
    /// The goal not yet final for each (kind, target): formulating it again finds this one.
    open: HashMap<String, HashMap<String, GoalId>>,
    /// The goals that became final, in the order they did.
    closed: Vec<GoalId>,
}

impl Goals {
    pub fn new() -> Goals {
        Goals::default()
    }

    /// The goal of `kind` for `target`: the open one if there is one, else a new one,
    /// formulated at `time`. Gives whether it is new.
    pub fn formulate(&mut self, time: u32, kind: &str, target: &str, reason: &str) -> (GoalId, bool) {
        if let Some(g) = self.find(kind, target) {
            return (g.id, false);
        }
        let id = GoalId(self.goals.len() as u32);
        self.goals.push(Goal {
            id,
            kind: kind.to_string(),
            target: target.to_string(),
            state: State::Formulated,
            agent: None,
            plan: Vec::new(),
            alternatives: Vec::new(),
            waiting_for: None,
            history: vec![Transition { time, from: None, to: State::Formulated, agent: None, reason: reason.into() }],
        });
        self.open.entry(kind.to_string()).or_default().insert(target.to_string(), id);
        (id, true)
    }

    pub fn get(&self, id: GoalId) -> Option<&Goal> {
        self.goals.get(id.0 as usize)
    }

    /// Every goal, in the order formulated.
    pub fn all(&self) -> &[Goal] {
        &self.goals
    }

    /// The open goal of `kind` for `target`.
    pub fn find(&self, kind: &str, target: &str) -> Option<&Goal> {
        self.open.get(kind).and_then(|t| t.get(target)).and_then(|&id| self.get(id))
    }

    /// The goals that became final, in the order they did: for one who follows what changed,
    /// those past the count it saw last.
    pub fn closed(&self) -> &[GoalId] {
        &self.closed
    }

    /// Goals not yet final.
    pub fn open(&self) -> impl Iterator<Item = &Goal> {
        self.goals.iter().filter(|g| !g.state.is_final())
    }

    /// The goal an agent pursues (active or committed), if any.
    pub fn of_agent(&self, agent: &str) -> Option<&Goal> {
        self.goals.iter().find(|g| g.state.is_active() && g.agent.as_deref() == Some(agent))
    }

    /// How many goals are in each state.
    pub fn count(&self, state: State) -> usize {
        self.goals.iter().filter(|g| g.state == state).count()
    }

    /// Moves a goal to `to`, recording why.
    pub fn transition(&mut self, time: u32, id: GoalId, to: State, reason: &str) -> Result<(), GoalError> {
        let g = self.goals.get_mut(id.0 as usize).ok_or(GoalError::Unknown(id.0))?;
        if !g.state.allows(to) {
            return Err(GoalError::Transition {
                id: id.0,
                kind: g.kind.clone(),
                target: g.target.clone(),
                from: g.state,
                to,
            });
        }
        let from = g.state;
        g.state = to;
        // A goal that gives up its agent: preempted, deferred, back to formulated, or done.
        if matches!(to, State::Preempted | State::Deferred | State::Formulated) || to.is_final() {
            g.agent = None;
            // Plans for an agent the goal no longer has.
            g.alternatives.clear();
        }
        if to != State::Deferred {
            g.waiting_for = None;
        }
        if to.is_final() {
            if let Some(targets) = self.open.get_mut(&g.kind) {
                targets.remove(&g.target);
            }
            self.closed.push(id);
        }
        let agent = g.agent.clone();
        g.history.push(Transition { time, from: Some(from), to, agent, reason: reason.into() });
        Ok(())
    }

    pub fn select(&mut self, time: u32, id: GoalId, reason: &str) -> Result<(), GoalError> {
        self.transition(time, id, State::Selected, reason)
    }

    /// Gives the goal a plan: expands it, or re-expands it after its plan failed.
    pub fn expand(&mut self, time: u32, id: GoalId, plan: Vec<String>, reason: &str) -> Result<(), GoalError> {
        self.expand_with(time, id, plan, Vec::new(), reason)
    }

    /// Gives the goal a plan, and the other expansions to fall back on, in the order they are
    /// to be tried.
    pub fn expand_with(
        &mut self,
        time: u32,
        id: GoalId,
        plan: Vec<String>,
        alternatives: Vec<Alternative>,
        reason: &str,
    ) -> Result<(), GoalError> {
        self.transition(time, id, State::Expanded, reason)?;
        let g = &mut self.goals[id.0 as usize];
        g.plan = plan;
        g.alternatives = alternatives;
        Ok(())
    }

    pub fn commit(&mut self, time: u32, id: GoalId, reason: &str) -> Result<(), GoalError> {
        let g = self.get(id).ok_or(GoalError::Unknown(id.0))?;
        if g.agent.is_none() {
            return Err(GoalError::NoAgent { id: id.0, kind: g.kind.clone(), target: g.target.clone() });
        }
        self.transition(time, id, State::Committed, reason)
    }

    pub fn dispatch(&mut self, time: u32, id: GoalId, reason: &str) -> Result<(), GoalError> {
        self.transition(time, id, State::Dispatched, reason)
    }

    /// Evaluates a dispatched goal: achieved, failed, or still going (nothing recorded).
    pub fn evaluate(&mut self, time: u32, id: GoalId, outcome: Outcome, reason: &str) -> Result<(), GoalError> {
        match outcome {
            Outcome::Achieved => self.transition(time, id, State::Achieved, reason),
            Outcome::Failed => self.transition(time, id, State::Failed, reason),
            Outcome::Going => Ok(()),
        }
    }

    pub fn drop_goal(&mut self, time: u32, id: GoalId, reason: &str) -> Result<(), GoalError> {
        self.transition(time, id, State::Dropped, reason)
    }

    /// Defers a goal until `condition` changes.
    pub fn defer(&mut self, time: u32, id: GoalId, condition: &str) -> Result<(), GoalError> {
        self.transition(time, id, State::Deferred, &format!("waits until {condition}"))?;
        self.goals[id.0 as usize].waiting_for = Some(condition.to_string());
        Ok(())
    }

    /// A deferred goal whose condition changed is formulated again.
    pub fn resume(&mut self, time: u32, id: GoalId, reason: &str) -> Result<(), GoalError> {
        self.transition(time, id, State::Formulated, reason)
    }

    /// `higher` takes the agent of `lower`, which is preempted.
    pub fn preempt(&mut self, time: u32, lower: GoalId, higher: GoalId) -> Result<(), GoalError> {
        let (kind, target) = {
            let h = self.get(higher).ok_or(GoalError::Unknown(higher.0))?;
            (h.kind.clone(), h.target.clone())
        };
        let agent = self.get(lower).ok_or(GoalError::Unknown(lower.0))?.agent.clone();
        self.transition(time, lower, State::Preempted, &format!("preempted by goal {} ({kind} {target})", higher.0))?;
        if let Some(agent) = agent {
            self.assign(time, higher, &agent, &format!("taken from goal {}", lower.0))?;
        }
        Ok(())
    }

    /// Assigns an agent (re-assigns, when it had another), recorded as a transition to the
    /// same state.
    pub fn assign(&mut self, time: u32, id: GoalId, agent: &str, reason: &str) -> Result<(), GoalError> {
        let g = self.goals.get_mut(id.0 as usize).ok_or(GoalError::Unknown(id.0))?;
        if g.state.is_final() {
            return Err(GoalError::Transition {
                id: id.0,
                kind: g.kind.clone(),
                target: g.target.clone(),
                from: g.state,
                to: g.state,
            });
        }
        let reason = match &g.agent {
            Some(old) if old != agent => format!("re-assigned from {old} to {agent}: {reason}"),
            _ => format!("assigned to {agent}: {reason}"),
        };
        g.agent = Some(agent.to_string());
        g.history.push(Transition { time, from: Some(g.state), to: g.state, agent: g.agent.clone(), reason });
        Ok(())
    }

    /// The book as it stood at the end of step `time`: goals formulated later (and any written
    /// after them) are forgotten,
    /// and every other goal's history ends at `time`, its state, agent and waiting condition
    /// those of its last transition then. For rewinding a run to a past step. A plan made
    /// later is forgotten too; one made by then is kept only if nothing was planned after.
    pub fn truncate(&mut self, time: u32) {
        // Numbers are places in the book: it is cut after the last goal formulated by then.
        let keep = self.goals.iter().position(|g| g.created() > time).unwrap_or(self.goals.len());
        self.goals.truncate(keep);
        for g in &mut self.goals {
            let replanned_later = g.history.iter().any(|t| t.time > time && t.to == State::Expanded);
            g.history.retain(|t| t.time <= time);
            let last = g.history.last().cloned().unwrap_or_else(|| unreachable!("formulated by then"));
            g.state = last.to;
            g.agent = last.agent;
            if replanned_later || !matches!(g.state, State::Expanded | State::Committed | State::Dispatched) {
                g.plan.clear();
                g.alternatives.clear();
            }
            if g.state != State::Deferred {
                g.waiting_for = None;
            } else if let Some(condition) = last.reason.strip_prefix("waits until ") {
                g.waiting_for = Some(condition.to_string());
            }
        }
        self.open.clear();
        for g in self.goals.iter().filter(|g| !g.state.is_final()) {
            self.open.entry(g.kind.clone()).or_default().insert(g.target.clone(), g.id);
        }
        let final_at = |id: &GoalId| self.goals[id.0 as usize].history.last().map_or(0, |t| t.time);
        let mut closed: Vec<GoalId> = self.goals.iter().filter(|g| g.state.is_final()).map(|g| g.id).collect();
        closed.sort_by_key(|id| (final_at(id), *id));
        self.closed = closed;
    }

    /// Gives a goal back the plan its agent carries out and the alternatives kept, as they
    /// stood before a later expansion replaced them (a rewind: [`Goals::truncate`] cannot know
    /// earlier plans).
    pub fn restore_plan(&mut self, id: GoalId, plan: Vec<String>, alternatives: Vec<Alternative>) {
        if let Some(g) = self.goals.get_mut(id.0 as usize) {
            g.plan = plan;
            g.alternatives = alternatives;
        }
    }

    /// The agent is lost (dead, buried, out of contact): its goals go back to be selected
    /// again, with no agent. Gives them.
    pub fn lose_agent(&mut self, time: u32, agent: &str, why: &str) -> Vec<GoalId> {
        let ids: Vec<GoalId> = self
            .goals
            .iter()
            .filter(|g| !g.state.is_final() && g.agent.as_deref() == Some(agent))
            .map(|g| g.id)
            .collect();
        for &id in &ids {
            let g = &mut self.goals[id.0 as usize];
            let from = g.state;
            g.agent = None;
            g.alternatives.clear();
            g.state = State::Preempted;
            g.history.push(Transition {
                time,
                from: Some(from),
                to: State::Preempted,
                agent: None,
                reason: format!("its agent {agent} is lost: {why}"),
            });
        }
        ids
    }
}

/// What evaluating a dispatched goal found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Achieved,
    Failed,
    Going,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_goal_goes_through_its_lifecycle_and_keeps_its_history() {
        let mut goals = Goals::new();
        let (g, new) = goals.formulate(3, "unbury", "civilian_977", "rule 2 of goal");
        assert!(new);
        assert_eq!(goals.formulate(4, "unbury", "civilian_977", "again"), (g, false), "one open goal per target");
        goals.select(4, g, "first by the goal order").unwrap();
        goals.assign(4, g, "ambulance_984", "nearest").unwrap();
        goals.expand(4, g, vec!["(move a1 b1)".into(), "(rescue a1 c1)".into()], "planned").unwrap();
        goals.commit(4, g, "the plan fits the step").unwrap();
        goals.dispatch(5, g, "first action sent").unwrap();
        goals.expand(7, g, vec!["(move a1 b2)".into()], "the road is blocked: re-expanded").unwrap();
        goals.commit(7, g, "again").unwrap();
        goals.dispatch(7, g, "again").unwrap();
        goals.evaluate(9, g, Outcome::Going, "digging").unwrap();
        goals.evaluate(12, g, Outcome::Achieved, "unburied").unwrap();
        let goal = goals.get(g).unwrap();
        let path: Vec<State> = goal.history.iter().map(|t| t.to).collect();
        use State::*;
        assert_eq!(
            path,
            [
                Formulated, Selected, Selected, Expanded, Committed, Dispatched, Expanded, Committed, Dispatched,
                Achieved
            ]
        );
        assert_eq!(goal.history[2].reason, "assigned to ambulance_984: nearest");
        assert_eq!(goal.agent, None, "a finished goal frees its agent");
        assert!(goals.find("unbury", "civilian_977").is_none());
        let (again, new) = goals.formulate(20, "unbury", "civilian_977", "buried again");
        assert!(new && again != g, "a finished goal is not reopened");
    }

    #[test]
    fn alternatives_stay_with_the_plan_and_go_with_the_agent() {
        let mut goals = Goals::new();
        let (g, _) = goals.formulate(0, "rescue", "civilian_1", "");
        goals.select(0, g, "").unwrap();
        goals.assign(0, g, "ambulance_1", "").unwrap();
        let other = Alternative {
            what: "another refuge than building_2".into(),
            plan: vec!["(move a b)".into()],
            cost: 1,
            duration: 2,
        };
        goals.expand_with(0, g, vec!["(move a c)".into()], vec![other.clone()], "planned").unwrap();
        goals.commit(0, g, "").unwrap();
        goals.dispatch(1, g, "").unwrap();
        assert_eq!(goals.get(g).unwrap().alternatives, std::slice::from_ref(&other));
        // The plan failed: the next alternative is taken, and none is left.
        goals.expand_with(3, g, other.plan.clone(), vec![], "the next alternative").unwrap();
        assert!(goals.get(g).unwrap().alternatives.is_empty());
        // Rewound to before: the book cannot know them, the caller gives them back.
        goals.truncate(2);
        let rewound = goals.get(g).unwrap();
        assert_eq!((rewound.state, rewound.plan.len(), rewound.alternatives.len()), (State::Dispatched, 0, 0));
        goals.restore_plan(g, vec!["(move a c)".into()], vec![other.clone()]);
        assert_eq!(goals.get(g).unwrap().alternatives, [other]);
        // An agent lost takes its plans with it.
        goals.lose_agent(4, "ambulance_1", "buried");
        assert!(goals.get(g).unwrap().alternatives.is_empty());
    }

    #[test]
    fn refused_transitions_change_nothing() {
        let mut goals = Goals::new();
        let (g, _) = goals.formulate(0, "douse", "building_12", "rule 1");
        let before = goals.get(g).unwrap().clone();
        let err = goals.dispatch(1, g, "too soon").unwrap_err();
        assert_eq!(err.to_string(), "goal 0 (douse building_12) cannot go from Formulated to Dispatched");
        goals.select(1, g, "").unwrap();
        goals.expand(1, g, vec![], "").unwrap();
        assert_eq!(goals.commit(1, g, "").unwrap_err().to_string(), "goal 0 (douse building_12) has no agent");
        goals.drop_goal(2, g, "burnt out").unwrap();
        assert!(goals.select(3, g, "").is_err());
        assert!(goals.assign(3, g, "fire_982", "").is_err());
        assert_eq!(goals.get(g).unwrap().history.len(), before.history.len() + 3);
        assert_eq!(goals.transition(0, GoalId(7), State::Selected, "").unwrap_err(), GoalError::Unknown(7));
    }

    #[test]
    fn preemption_moves_the_agent_and_a_lost_agent_frees_its_goals() {
        let mut goals = Goals::new();
        let (low, _) = goals.formulate(0, "scout", "building_3", "");
        let (high, _) = goals.formulate(1, "unbury", "civilian_1", "");
        goals.select(1, low, "").unwrap();
        goals.assign(1, low, "ambulance_1", "").unwrap();
        goals.select(2, high, "").unwrap();
        goals.preempt(2, low, high).unwrap();
        assert_eq!(goals.get(low).unwrap().state, State::Preempted);
        assert_eq!(goals.get(high).unwrap().agent.as_deref(), Some("ambulance_1"));
        assert_eq!(goals.of_agent("ambulance_1").unwrap().id, high);
        assert_eq!(goals.lose_agent(3, "ambulance_1", "buried"), vec![high]);
        let h = goals.get(high).unwrap();
        assert_eq!((h.state, h.agent.clone()), (State::Preempted, None));
        assert_eq!(h.history.last().unwrap().reason, "its agent ambulance_1 is lost: buried");
        goals.select(4, high, "re-selected").unwrap();
        goals.assign(4, high, "ambulance_2", "").unwrap();
        goals.assign(5, high, "ambulance_3", "nearer").unwrap();
        assert_eq!(
            goals.get(high).unwrap().history.last().unwrap().reason,
            "re-assigned from ambulance_2 to ambulance_3: nearer"
        );
    }

    #[test]
    fn a_deferred_goal_waits_for_its_condition() {
        let mut goals = Goals::new();
        let (g, _) = goals.formulate(0, "unblock", "road_7", "");
        goals.select(0, g, "").unwrap();
        goals.defer(1, g, "road_6 is clear").unwrap();
        assert_eq!(goals.get(g).unwrap().waiting_for.as_deref(), Some("road_6 is clear"));
        assert!(goals.select(2, g, "").is_err(), "deferred goals resume first");
        goals.resume(3, g, "road_6 is clear").unwrap();
        assert_eq!(goals.get(g).unwrap().waiting_for, None);
        goals.select(3, g, "").unwrap();
        assert_eq!(goals.count(State::Selected), 1);
    }

    #[test]
    fn truncating_gives_the_book_as_it_was() {
        let mut goals = Goals::new();
        let (a, _) = goals.formulate(0, "scout", "building_3", "");
        goals.select(1, a, "").unwrap();
        goals.assign(1, a, "brigade_1", "nearest").unwrap();
        goals.expand(1, a, vec!["(look brigade_1 road_2 building_3)".into()], "").unwrap();
        let at_one = goals.get(a).unwrap().clone();
        goals.commit(2, a, "").unwrap();
        goals.dispatch(2, a, "").unwrap();
        goals.evaluate(4, a, Outcome::Achieved, "seen").unwrap();
        let (b, _) = goals.formulate(3, "douse", "building_4", "");
        goals.truncate(1);
        assert_eq!(goals.all().len(), 1, "the goal formulated at 3 is forgotten");
        assert_eq!(goals.get(a).unwrap(), &at_one);
        assert_eq!(goals.find("scout", "building_3").map(|g| g.id), Some(a), "open again");
        assert!(goals.get(b).is_none());
        // A goal can be formulated again for what was forgotten, and the book goes on.
        let (again, new) = goals.formulate(2, "douse", "building_4", "");
        assert!(new && again == b);
        goals.truncate(0);
        let g = goals.get(a).unwrap();
        assert_eq!((g.state, g.agent.clone(), g.plan.len()), (State::Formulated, None, 0));
    }
}
