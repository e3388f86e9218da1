//! The goal vocabulary, the one place that says what goals there are: the kinds of goal the
//! rules conclude ([`GoalKind`]) with the conclusion, the goal-order frame and the agent of
//! each, what a formulated goal is about ([`Target`], [`Aim`]), and what an agent is to
//! achieve for it ([`Goal`]). Everything above it (formulation, the goal order, assignment,
//! planning, dispatch) names goals only through these types.

use crate::known::CentreWorld;
use rescue_world::map::{Area, AreaIdx};
use rescue_world::sim::{City, HumanKind};
use std::fmt;

/// What a decided conclusion asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalKind {
    /// `unbury` of a human.
    Rescue,
    /// `douse` of a building.
    Douse,
    /// `unblock` of a road.
    Clear,
    /// `scout` of a building.
    Scout,
}

/// The goal kinds, in the order messages list them.
pub const GOAL_KINDS: [GoalKind; 4] = [GoalKind::Rescue, GoalKind::Clear, GoalKind::Douse, GoalKind::Scout];

impl GoalKind {
    /// Every kind.
    pub const ALL: [GoalKind; 4] = [GoalKind::Rescue, GoalKind::Douse, GoalKind::Clear, GoalKind::Scout];
    pub fn name(self) -> &'static str {
        match self {
            GoalKind::Rescue => "rescue",
            GoalKind::Douse => "douse",
            GoalKind::Clear => "clear",
            GoalKind::Scout => "scout",
        }
    }

    /// The kind a name ([`GoalKind::name`]) stands for.
    pub fn parse(name: &str) -> Option<GoalKind> {
        [GoalKind::Rescue, GoalKind::Douse, GoalKind::Clear, GoalKind::Scout].into_iter().find(|k| k.name() == name)
    }

    /// The kind of goal a rule's conclusion on an instance of `frame` asks for, if any.
    pub fn of_conclusion(frame: &str, conclusion: &str) -> Option<GoalKind> {
        match (frame, conclusion) {
            ("human", "unbury" | "carry") => Some(GoalKind::Rescue),
            ("building", "douse") => Some(GoalKind::Douse),
            ("building", "scout") => Some(GoalKind::Scout),
            ("road", "unblock") => Some(GoalKind::Clear),
            _ => None,
        }
    }

    /// The generic frame of the goal order (`docs/language.md`, the rescue example's goal
    /// order) this kind is an instance of.
    pub fn frame(self) -> &'static str {
        match self {
            GoalKind::Rescue => "rescueGoal",
            GoalKind::Douse => "douseGoal",
            GoalKind::Clear => "clearGoal",
            GoalKind::Scout => "scoutGoal",
        }
    }

    /// The kind of agent the goal needs (`None`: any).
    pub fn agent_kind(self) -> Option<HumanKind> {
        match self {
            GoalKind::Rescue => Some(HumanKind::AmbulanceTeam),
            GoalKind::Clear => Some(HumanKind::PoliceForce),
            GoalKind::Douse => Some(HumanKind::FireBrigade),
            GoalKind::Scout => None,
        }
    }

    /// Whether an agent of `kind` can pursue a goal of this kind.
    pub fn can_be_done_by(self, kind: HumanKind) -> bool {
        match self.agent_kind() {
            Some(needed) => kind == needed,
            None => kind.is_agent(),
        }
    }
}

impl fmt::Display for GoalKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The classes of goals the goal order ranks: each kind's generic frame, and the frames
/// below them that set a goal apart by the state of its target. A goal's class is the most
/// specific that holds of it ([`crate::formulate::Mirror::class_of`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalClass {
    /// `rescueGoal`: any rescue.
    Rescue,
    /// `criticalRescueGoal ako rescueGoal`: the human is critically injured.
    CriticalRescue,
    /// `clearGoal`: any clearing.
    Clear,
    /// `refugeClearGoal ako clearGoal`: the road is on the way to a refuge.
    RefugeClear,
    /// `douseGoal`.
    Douse,
    /// `scoutGoal`.
    Scout,
}

/// Every class, in a fixed order (the rows and columns of the goal order).
pub const GOAL_CLASSES: [GoalClass; 6] = [
    GoalClass::Rescue,
    GoalClass::CriticalRescue,
    GoalClass::Clear,
    GoalClass::RefugeClear,
    GoalClass::Douse,
    GoalClass::Scout,
];

impl GoalClass {
    /// The generic frame of the goal order.
    pub fn frame(self) -> &'static str {
        match self {
            GoalClass::CriticalRescue => "criticalRescueGoal",
            GoalClass::RefugeClear => "refugeClearGoal",
            other => other.kind().frame(),
        }
    }

    /// The class a frame name ([`GoalClass::frame`]) stands for.
    pub fn of_frame(frame: &str) -> Option<GoalClass> {
        GOAL_CLASSES.into_iter().find(|c| c.frame() == frame)
    }

    /// The kind of goal of this class.
    pub fn kind(self) -> GoalKind {
        match self {
            GoalClass::Rescue | GoalClass::CriticalRescue => GoalKind::Rescue,
            GoalClass::Clear | GoalClass::RefugeClear => GoalKind::Clear,
            GoalClass::Douse => GoalKind::Douse,
            GoalClass::Scout => GoalKind::Scout,
        }
    }

    /// The class it is a case of, if it is not a kind's own.
    pub fn parent(self) -> Option<GoalClass> {
        match self {
            GoalClass::CriticalRescue => Some(GoalClass::Rescue),
            GoalClass::RefugeClear => Some(GoalClass::Clear),
            _ => None,
        }
    }

    /// The class of a kind's own frame.
    pub fn of_kind(kind: GoalKind) -> GoalClass {
        match kind {
            GoalKind::Rescue => GoalClass::Rescue,
            GoalKind::Clear => GoalClass::Clear,
            GoalKind::Douse => GoalClass::Douse,
            GoalKind::Scout => GoalClass::Scout,
        }
    }

    /// Whether this class is `other` or a case of it.
    pub fn is_a(self, other: GoalClass) -> bool {
        self == other || self.parent() == Some(other)
    }

    /// In words, for reports: `rescue`, `critical rescue`, `clear`, `refuge clear`, ...
    pub fn name(self) -> &'static str {
        match self {
            GoalClass::CriticalRescue => "critical rescue",
            GoalClass::RefugeClear => "refuge clear",
            other => other.kind().name(),
        }
    }
}

impl fmt::Display for GoalClass {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a goal is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// A human, by entity id.
    Human(u32),
    /// A building or road.
    Area(AreaIdx),
}

impl Target {
    /// Where an agent goes for it, as far as the centre knows.
    pub fn area(self, known: &CentreWorld) -> Option<AreaIdx> {
        match self {
            Target::Human(id) => known.human(id).map(|h| h.value.area),
            Target::Area(a) => Some(a),
        }
    }
}

/// A formulated goal in the domain's terms: its kind and what it is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Aim {
    pub kind: GoalKind,
    pub target: Target,
}

impl Aim {
    /// The planner's goal. Civilians are carried to a refuge after they are dug out; agents
    /// dug out go back to work.
    pub fn goal(self, known: &CentreWorld) -> Goal {
        match (self.kind, self.target) {
            (GoalKind::Rescue, Target::Human(id)) => {
                let civilian = known.human(id).is_some_and(|h| h.value.kind == HumanKind::Civilian);
                Goal::Rescue { human: id, deliver: civilian }
            }
            (GoalKind::Douse, Target::Area(a)) => Goal::Douse { building: a },
            (GoalKind::Clear, Target::Area(a)) => Goal::Clear { road: a },
            (_, Target::Area(a)) => Goal::Scout { area: a },
            (_, Target::Human(id)) => Goal::Rescue { human: id, deliver: false },
        }
    }
}

/// What an agent is to achieve.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Goal {
    /// An ambulance team digs out a buried human (entity id), civilian or agent, as RCRS
    /// allows; with `deliver` (civilians only), it then carries it to a refuge.
    Rescue { human: u32, deliver: bool },
    /// A police force clears a road's debris.
    Clear { road: AreaIdx },
    /// A fire brigade puts a building's fire out.
    Douse { building: AreaIdx },
    /// Any agent goes to see an area.
    Scout { area: AreaIdx },
}

impl Goal {
    pub fn kind(&self) -> GoalKind {
        match self {
            Goal::Rescue { .. } => GoalKind::Rescue,
            Goal::Clear { .. } => GoalKind::Clear,
            Goal::Douse { .. } => GoalKind::Douse,
            Goal::Scout { .. } => GoalKind::Scout,
        }
    }

    /// The kind of agent the goal needs (`None`: any).
    pub fn agent_kind(&self) -> Option<HumanKind> {
        self.kind().agent_kind()
    }

    /// A goal from its kind and its target's entity id (a human for `rescue`, a road for
    /// `clear`, a building for `douse`, any area for `scout`), as a command line gives them.
    pub fn parse(city: &City, kind: &str, target: u32, deliver: bool) -> Result<Goal, GoalParseError> {
        let area = |what: &'static str, ok: fn(&Area) -> bool| {
            let a = city.map.area_by_id(target).ok_or(GoalParseError::NoArea(target))?;
            if ok(city.map.area(a)) {
                Ok(a)
            } else {
                Err(GoalParseError::WrongArea { target, what })
            }
        };
        Ok(match kind {
            "rescue" => Goal::Rescue { human: target, deliver },
            "clear" => Goal::Clear { road: area("road", |a| a.is_road())? },
            "douse" => Goal::Douse { building: area("building", |a| a.is_building())? },
            "scout" => Goal::Scout { area: area("area", |_| true)? },
            _ => return Err(GoalParseError::UnknownKind(kind.to_string())),
        })
    }

    /// The goal in words, entities by their ids: `rescue civilian 1200 and deliver it`.
    pub fn describe(&self, city: &City) -> String {
        let id = |a: AreaIdx| city.map.area(a).id;
        match *self {
            Goal::Rescue { human, deliver: false } => format!("rescue human {human}"),
            Goal::Rescue { human, deliver: true } => format!("rescue civilian {human} and deliver it"),
            Goal::Clear { road } => format!("clear road {}", id(road)),
            Goal::Douse { building } => format!("douse building {}", id(building)),
            Goal::Scout { area } => format!("scout area {}", id(area)),
        }
    }
}

/// Why a goal given by its kind and target id is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GoalParseError {
    #[error("the map has no area {0}")]
    NoArea(u32),
    #[error("area {target} is not a {what}")]
    WrongArea { target: u32, what: &'static str },
    #[error("unknown goal kind {0:?} (known: {known})", known = GOAL_KINDS.map(GoalKind::name).join(", "))]
    UnknownKind(String),
}
