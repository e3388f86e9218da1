//! What the planner takes from the centre's world for one agent and goal ([`Situation`]): the
//! agent's last report, the roads known blocked, and the goal's target as the centre knows it
//! ([`TargetState`]); an agent that cannot act, or a target that is unknown or of the wrong
//! kind, is refused here.

use super::step::{article, PlanError};
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::map::AreaIdx;
use rescue_world::sim::city::distance;
use rescue_world::sim::perception::OwnState;
use rescue_world::sim::world::fieryness;
use rescue_world::sim::{City, HumanKind};

/// What the planner takes from the centre's world for one agent and goal.
pub(crate) struct Situation<'a> {
    pub city: &'a City,
    pub goal: Goal,
    pub agent: u32,
    pub kind: HumanKind,
    /// Where the agent last reported itself.
    pub at: AreaIdx,
    pub water: u32,
    pub carrying: Option<u32>,
    /// Per area: known to be impassable.
    pub blocked: std::borrow::Cow<'a, [bool]>,
    pub target: TargetState,
    /// The step of the agent's last report.
    pub time: u32,
}

/// The goal's target as the centre knows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TargetState {
    /// A human to dig out or deliver. `aboard`: this agent carries it (then `area` is the
    /// agent's).
    Human {
        id: u32,
        kind: HumanKind,
        area: AreaIdx,
        buried: bool,
        aboard: bool,
    },
    Road {
        road: AreaIdx,
        debris: bool,
    },
    Building {
        building: AreaIdx,
        burning: bool,
    },
    Area(AreaIdx),
}

impl<'a> Situation<'a> {
    /// `known_blocked`: the roads known blocked as area flags, when the caller keeps them
    /// (else worked out from `centre`).
    pub(crate) fn new(
        city: &'a City,
        centre: &CentreWorld,
        known_blocked: Option<&'a [bool]>,
        agent: u32,
        goal: &Goal,
    ) -> Result<Situation<'a>, PlanError> {
        let own = centre.agent(agent).ok_or(PlanError::UnknownAgent(agent))?;
        let (time, own) = (own.known_at, own.value);
        if own.hp == 0 {
            return Err(PlanError::AgentCannotAct { agent, why: "dead" });
        }
        if own.buriedness > 0 {
            return Err(PlanError::AgentCannotAct { agent, why: "buried" });
        }
        if let Some(needs) = goal.agent_kind().filter(|&k| k != own.kind) {
            return Err(PlanError::WrongAgent {
                agent,
                kind: own.kind.name(),
                goal: goal.kind().name(),
                needs: needs.name(),
            });
        }
        let n = city.map.areas().len();
        let target = target_state(city, centre, agent, &own, goal)?;
        let blocked = match known_blocked {
            Some(b) if b.len() == n => std::borrow::Cow::Borrowed(b),
            _ => {
                let mut blocked = vec![false; n];
                for r in centre.blocked_roads(city) {
                    blocked[r.index()] = true;
                }
                std::borrow::Cow::Owned(blocked)
            }
        };
        Ok(Situation {
            city,
            goal: goal.clone(),
            agent,
            kind: own.kind,
            at: own.area,
            water: own.water,
            carrying: own.carrying,
            blocked,
            target,
            time,
        })
    }
}

/// Whether a brigade in area `x` reaches building `b` with its hose (the simulator's test),
/// from a road or a building that does not burn (a refuge, a centre): a fire spreads to the
/// buildings near it, and standing in a burning building hurts.
pub(crate) fn in_reach(city: &City, x: AreaIdx, b: AreaIdx) -> bool {
    let flammable = city.slot(x).is_some_and(|s| city.buildings[s as usize].flammable);
    !flammable && distance(city.position(x), city.position(b)) <= f64::from(city.settings.fire.extinguish_max_distance)
}

/// Whether an agent in `at` sees `area` whatever the walls: its own area and its neighbours.
pub(crate) fn in_view(city: &City, at: AreaIdx, area: AreaIdx) -> bool {
    at == area || city.map.neighbours(at).contains(&area)
}

/// The goal's target as the centre knows it, checked: known, of the right kind, still there to
/// be helped.
fn target_state(
    city: &City,
    centre: &CentreWorld,
    agent: u32,
    own: &OwnState,
    goal: &Goal,
) -> Result<TargetState, PlanError> {
    let n = city.map.areas().len();
    let valid = |a: AreaIdx| {
        if a.index() < n {
            Ok(a)
        } else {
            Err(PlanError::Target(format!("the map has no area index {}", a.0)))
        }
    };
    Ok(match *goal {
        Goal::Rescue { human, .. } if own.carrying == Some(human) => {
            TargetState::Human { id: human, kind: HumanKind::Civilian, area: own.area, buried: false, aboard: true }
        }
        Goal::Rescue { human, deliver } => {
            let h = centre
                .human(human)
                .ok_or_else(|| PlanError::Target(format!("the centre knows nothing of human {human}")))?
                .value;
            if deliver && h.kind != HumanKind::Civilian {
                return Err(PlanError::Target(format!(
                    "{human} is {}: only civilians are carried to a refuge",
                    article(h.kind.name())
                )));
            }
            if !h.alive() {
                return Err(PlanError::Target(format!("human {human} is dead, as last known")));
            }
            match h.carried_by {
                Some(by) if by != agent => {
                    return Err(PlanError::Target(format!("civilian {human} is aboard ambulance {by}")));
                }
                // Seen aboard this agent by another, but not in its own newer report: the
                // agent's own report says what it carries.
                _ => TargetState::Human {
                    id: human,
                    kind: h.kind,
                    area: h.area,
                    buried: h.buriedness > 0,
                    aboard: false,
                },
            }
        }
        Goal::Clear { road } => {
            if !city.map.area(valid(road)?).is_road() {
                return Err(PlanError::Target(format!("area {} is not a road", city.map.area(road).id)));
            }
            TargetState::Road { road, debris: centre.road(road).is_some_and(|k| k.value.debris() > 0) }
        }
        Goal::Douse { building } => {
            if city.slot(valid(building)?).is_none() {
                return Err(PlanError::Target(format!("area {} is not a building", city.map.area(building).id)));
            }
            let burning = centre.building(building).is_some_and(|k| fieryness::on_fire(k.value.fieryness));
            TargetState::Building { building, burning }
        }
        Goal::Scout { area } => TargetState::Area(valid(area)?),
    })
}
