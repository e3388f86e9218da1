//! Deterministic, from the centre's world only: where the agent last reported itself, its
//! water and whom it carries, the target's last known state, and the roads known blocked
//! (debris over `Params::impassable_share` of the road's area; roads never seen count as
//! passable). Paths are the simulator's own searches ([`sim::route`](rescue_world::sim::route)) over
//! that knowledge: A* to one area, Dijkstra to the nearest of several. It answers well within a
//! step (the kernel's think time is 1 s; `docs/planning.md` has the figures). Per goal:
//!
//! - `rescue`: to the human's area, `rescue` if it is known buried, then, for a civilian to
//!   deliver, `load`, to the nearest refuge, `unload` (nothing to carry for one in a refuge
//!   already, and nowhere to go for one neither buried nor to deliver). An agent is dug out
//!   and left to act for itself: it is never loaded. An ambulance that must deliver
//!   but carries someone else first takes that one to the nearest refuge; one that already
//!   carries the civilian goes straight to a refuge.
//! - `clear`: to the nearest area from which the road can be cleared (the road or a
//!   neighbour), `clear`.
//! - `douse`: with an empty tank, to the refuge or hydrant that fills it soonest (walk and
//!   filling counted; one known blocked is left out, as it could not be left again), `refill`;
//!   then to the nearest road, refuge or centre within 50 m of the building (not a building
//!   that can burn: the fire spreads to its neighbours), `extinguish`.
//! - `scout`: to the nearest area from which the target is in view (itself or a neighbour),
//!   `look`.
//!
//! A goal that already holds as far as the centre knows (no debris known, no fire known, not
//! buried) gets the empty plan. Nothing here looks at the true world.

use super::names;
use super::situation::{in_reach, Situation, TargetState};
use super::step::{PlanError, PlanStep};
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::map::AreaIdx;
use rescue_world::sim::{route, City, HumanKind};

/// A plan being written: the steps, where the agent is after them, and the areas they touch.
struct Builder<'s, 'c> {
    s: &'s Situation<'c>,
    /// Who reaches what, when the centre keeps it.
    reach: Option<&'c route::Reach>,
    me: String,
    at: AreaIdx,
    steps: Vec<PlanStep>,
    areas: Vec<AreaIdx>,
}

impl Builder<'_, '_> {
    fn name(&self, a: AreaIdx) -> String {
        names::area_name(self.s.city, a)
    }

    fn walk(&mut self, path: Vec<AreaIdx>) {
        for next in path {
            let step = PlanStep::new("move", vec![self.me.clone(), self.name(self.at), self.name(next)]);
            self.steps.push(step);
            self.at = next;
            self.areas.push(next);
        }
    }

    fn no_path(&self, to: String) -> PlanError {
        PlanError::NoPath { from: self.s.city.map.area(self.at).id, to }
    }

    /// A* to one area.
    fn go_to(&mut self, to: AreaIdx, what: &str) -> Result<(), PlanError> {
        let path = route::path(self.s.city, &self.s.blocked, self.at, to)
            .ok_or_else(|| self.no_path(format!("{what} (area {})", self.s.city.map.area(to).id)))?;
        self.walk(path);
        Ok(())
    }

    /// The way to `target` or beside it (one of its neighbours). When the centre's reach shows
    /// that none of them can be reached, it says so without searching the city: a search
    /// reaches what shares a component with its start, and the start's neighbours.
    fn go_beside(&mut self, what: &str, target: AreaIdx) -> Result<AreaIdx, PlanError> {
        let map = &self.s.city.map;
        if let Some(reach) = self.reach {
            let from = self.at;
            let may = |t: AreaIdx| reach.reaches(from, t) || map.neighbours(from).contains(&t);
            if !may(target) && !map.neighbours(target).iter().any(|&t| may(t)) {
                return Err(self.no_path(what.into()));
            }
        }
        self.go_nearest(what, |a| a == target || map.neighbours(target).contains(&a))
    }

    /// Dijkstra to the nearest of several areas.
    fn go_nearest(&mut self, what: &str, is_target: impl Fn(AreaIdx) -> bool) -> Result<AreaIdx, PlanError> {
        let (to, path) = route::nearest(self.s.city, &self.s.blocked, self.at, is_target)
            .ok_or_else(|| self.no_path(what.into()))?;
        self.walk(path);
        Ok(to)
    }

    /// The agent's area's name.
    fn here(&self) -> String {
        self.name(self.at)
    }

    /// An action by the agent, on `args` (its parameters after the agent), acting on `on`.
    fn act(&mut self, name: &str, args: Vec<String>, on: Option<AreaIdx>) {
        let mut all = vec![self.me.clone()];
        all.extend(args);
        self.steps.push(PlanStep::new(name, all));
        self.areas.extend(on);
    }
}

/// The built-in plan of `agent` for `goal`, from what the centre knows (see the module docs).
pub fn plan(city: &City, centre: &CentreWorld, agent: u32, goal: &Goal) -> Result<Vec<PlanStep>, PlanError> {
    built_in(city, centre, None, agent, goal).map(|(_, steps, _)| steps)
}

/// [`plan`], with the roads as the centre keeps them, so that a city of 100,000 buildings is
/// not gone through again for every plan, nor searched whole for a place out of reach.
pub fn plan_knowing(
    city: &City,
    centre: &CentreWorld,
    roads: route::KnownRoads,
    agent: u32,
    goal: &Goal,
) -> Result<Vec<PlanStep>, PlanError> {
    built_in(city, centre, Some(roads), agent, goal).map(|(_, steps, _)| steps)
}

/// The situation, the built-in plan, and the areas the plan goes through or acts on.
pub(crate) fn built_in<'c>(
    city: &'c City,
    centre: &CentreWorld,
    roads: Option<route::KnownRoads<'c>>,
    agent: u32,
    goal: &Goal,
) -> Result<(Situation<'c>, Vec<PlanStep>, Vec<AreaIdx>), PlanError> {
    let s = Situation::new(city, centre, roads.map(|r| r.blocked), agent, goal)?;
    let me = names::agent_name(s.kind, agent);
    let reach = roads.map(|r| r.reach);
    let mut b = Builder { s: &s, reach, me, at: s.at, steps: Vec::new(), areas: vec![s.at] };
    let map = &city.map;
    match s.target {
        TargetState::Human { id, kind, area, buried, aboard } => {
            let deliver = matches!(s.goal, Goal::Rescue { deliver: true, .. });
            let h = names::human_name(kind, id);
            if deliver {
                if let Some(other) = s.carrying.filter(|&o| o != id) {
                    b.go_nearest("a refuge, to set down the civilian aboard", |a| city.is_refuge(a))?;
                    b.act("unload", vec![names::human_name(HumanKind::Civilian, other), b.here()], None);
                }
            }
            if !aboard && (buried || deliver) {
                b.go_to(area, &format!("{} {id}", kind.name()))?;
                if buried {
                    b.act("rescue", vec![h.clone(), b.here()], None);
                }
                if deliver && !city.is_refuge(area) {
                    b.act("load", vec![h.clone(), b.here()], None);
                }
            }
            if deliver && (aboard || !city.is_refuge(area)) {
                b.go_nearest("a refuge", |a| city.is_refuge(a))?;
                b.act("unload", vec![h, b.here()], None);
            }
        }
        TargetState::Road { road, debris: true } => {
            b.go_beside(&format!("road {} or beside it", map.area(road).id), road)?;
            b.act("clear", vec![b.here(), b.name(road)], Some(road));
        }
        TargetState::Building { building, burning: true } => {
            if s.water == 0 {
                let path = water(&s).ok_or_else(|| b.no_path("a refuge or hydrant".into()))?;
                b.walk(path);
                b.act("refill", vec![b.here()], None);
            }
            let what = format!("within reach of building {}", map.area(building).id);
            b.go_nearest(&what, |a| in_reach(city, a, building))?;
            b.act("extinguish", vec![b.here(), b.name(building)], Some(building));
        }
        TargetState::Area(area) => {
            b.go_beside(&format!("area {} or beside it", map.area(area).id), area)?;
            b.act("look", vec![b.here(), b.name(area)], Some(area));
        }
        // Known to hold already: nothing to do.
        TargetState::Road { debris: false, .. } | TargetState::Building { burning: false, .. } => {}
    }
    // The problem names the target's area even when there is nothing to do.
    let (steps, mut areas) = (b.steps, b.areas);
    areas.push(match s.target {
        TargetState::Human { area, .. } | TargetState::Area(area) => area,
        TargetState::Road { road, .. } => road,
        TargetState::Building { building, .. } => building,
    });
    Ok((s, steps, areas))
}

/// The way to the water source that fills an empty tank soonest: the nearest refuge or the
/// nearest hydrant, by the steps to walk there (`Params::move_distance` a step) and to fill up
/// (`fire.tank.refill_rate` a step in a refuge, `refill_hydrant_rate` on a hydrant: a hydrant
/// next door can take longer than a refuge down the road). A source known blocked is left out:
/// it could be entered, not left again.
fn water(s: &Situation) -> Option<Vec<AreaIdx>> {
    let (city, fire) = (s.city, &s.city.settings.fire);
    let usable = |a: AreaIdx| !s.blocked[a.index()] || a == s.at;
    let step = u64::from(city.params.move_distance.max(1));
    let options = [(true, fire.refill_rate), (false, fire.refill_hydrant_rate)].map(|(refuge, rate)| {
        let is = |a: AreaIdx| usable(a) && if refuge { city.is_refuge(a) } else { city.is_hydrant(a) };
        route::nearest(city, &s.blocked, s.at, is).map(|(_, path)| {
            let walk = route::length(city, s.at, &path).div_ceil(step);
            (walk + u64::from(fire.tank_maximum).div_ceil(u64::from(rate.max(1))), path)
        })
    });
    options.into_iter().flatten().min_by_key(|(steps, _)| *steps).map(|(_, path)| path)
}
