//! What the trainer sees, as data for a viewer: the map's geometry once ([`MapView`]), and at
//! each step what the command centre knows with the goals it pursues ([`KnownView`]). Only
//! the centre's knowledge is shown, never the true world: the trainer corrects the decisions
//! the rules made from that knowledge. Coordinates are metres from the map's origin (its
//! nodes' lower left corner), rounded to 0.1 m; entities are named by their entity ids, goals by their book
//! numbers.

use framescript_runtime::goals::State;
use rescue_centre::centre::Centre;
use rescue_centre::CentreWorld;
use rescue_world::map::{AreaIdx, BuildingKind};
use rescue_world::sim::report::FIERYNESS;
use rescue_world::sim::{City, HumanKind};

/// mm from the map's origin as m, to 0.1 m.
fn metres(mm: i32) -> f64 {
    (f64::from(mm) / 100.0).round() / 10.0
}

/// The map's geometry.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapView {
    /// Width and height, m.
    pub width: f64,
    pub height: f64,
    pub areas: Vec<AreaView>,
}

/// One building or road.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AreaView {
    pub id: u32,
    /// `road`, `building`, `refuge`, `fire_station`, `police_office`, `ambulance_centre` or
    /// `gas_station`.
    pub kind: &'static str,
    /// Corners, m.
    pub polygon: Vec<[f64; 2]>,
}

fn kind_name(city: &City, a: AreaIdx) -> &'static str {
    match city.map.area(a).building().map(|b| b.kind) {
        None => "road",
        Some(BuildingKind::Plain) => "building",
        Some(BuildingKind::Refuge { .. }) => "refuge",
        Some(BuildingKind::FireStation) => "fire_station",
        Some(BuildingKind::PoliceOffice) => "police_office",
        Some(BuildingKind::AmbulanceCentre) => "ambulance_centre",
        Some(BuildingKind::GasStation) => "gas_station",
    }
}

impl MapView {
    pub fn of(city: &City) -> MapView {
        let b = city.map.bounds();
        let areas = city
            .map
            .area_indices()
            .map(|a| AreaView {
                id: city.map.area(a).id,
                kind: kind_name(city, a),
                polygon: city.map.area(a).polygon().map(|p| [metres(p.x), metres(p.y)]).collect(),
            })
            .collect();
        let round = |m: f64| (m * 10.0).round() / 10.0;
        MapView { width: round(b.max_x - b.min_x), height: round(b.max_y - b.min_y), areas }
    }
}

/// What the centre knows at a step, and its goals.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct KnownView {
    pub time: u32,
    /// Buildings with news: fieryness by name (`unburnt` .. `burnt out`), °C, when seen.
    pub buildings: Vec<BuildingView>,
    /// Roads with news: m² of debris known, whether it blocks the road, when seen.
    pub roads: Vec<RoadView>,
    /// Humans seen or reported, agents included.
    pub humans: Vec<HumanView>,
    /// The goals not yet final, and those that ended in the last step run.
    pub goals: Vec<GoalView>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BuildingView {
    pub id: u32,
    pub fieryness: &'static str,
    pub temperature: u32,
    pub known_at: u32,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RoadView {
    pub id: u32,
    /// m² of debris left on it, the sum of its blockades'.
    pub debris: u64,
    pub blocked: bool,
    /// Its blockades not yet cleared, as last seen.
    pub blockades: Vec<BlockadeView>,
    pub known_at: u32,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BlockadeView {
    pub id: u32,
    /// Where it lies, m.
    pub at: [f64; 2],
    /// m² left to clear.
    pub repair_cost: u32,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HumanView {
    pub id: u32,
    /// `civilian`, `fire_brigade`, `police_force` or `ambulance_team`.
    pub kind: &'static str,
    /// The area it was last known in (its entity id), and that area's centroid, m.
    pub area: u32,
    pub at: [f64; 2],
    pub hp: u32,
    pub buriedness: u32,
    pub known_at: u32,
}

/// A goal in a list: what it is for, where it is in its lifecycle, who pursues it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GoalView {
    pub id: u32,
    pub kind: String,
    /// The instance the rules decided it for (`human_1200`).
    pub target: String,
    pub state: State,
    pub agent: Option<String>,
}

impl KnownView {
    pub fn of(city: &City, known: &CentreWorld, centre: &Centre, time: u32) -> KnownView {
        let id = |a: AreaIdx| city.map.area(a).id;
        let buildings = known
            .buildings()
            .map(|(a, k)| BuildingView {
                id: id(a),
                fieryness: FIERYNESS.get(k.value.fieryness as usize).copied().unwrap_or("unknown"),
                temperature: k.value.temperature,
                known_at: k.known_at,
            })
            .collect();
        let roads = known
            .roads()
            .map(|(a, k)| RoadView {
                id: id(a),
                debris: k.value.debris(),
                blocked: city.impassable(a, k.value.debris()),
                blockades: k
                    .value
                    .blockades
                    .iter()
                    .map(|b| BlockadeView {
                        id: b.id,
                        at: [f64::from(b.x) / 1000.0, f64::from(b.y) / 1000.0],
                        repair_cost: b.repair_cost,
                    })
                    .collect(),
                known_at: k.known_at,
            })
            .collect();
        let humans = known
            .humans()
            .map(|(h, k)| {
                let p = city.position(k.value.area);
                HumanView {
                    id: h,
                    kind: match k.value.kind {
                        HumanKind::Civilian => "civilian",
                        HumanKind::FireBrigade => "fire_brigade",
                        HumanKind::PoliceForce => "police_force",
                        HumanKind::AmbulanceTeam => "ambulance_team",
                    },
                    area: id(k.value.area),
                    at: [metres(p.x), metres(p.y)],
                    hp: k.value.hp,
                    buriedness: k.value.buriedness,
                    known_at: k.known_at,
                }
            })
            .collect();
        // Step `time - 1` is the last one run: its transitions are stamped with it.
        let goals = centre
            .goals()
            .all()
            .iter()
            .filter(|g| !g.state.is_final() || g.history.last().is_some_and(|t| t.time + 1 == time))
            .map(GoalView::of)
            .collect();
        KnownView { time, buildings, roads, humans, goals }
    }
}

impl GoalView {
    pub fn of(g: &framescript_runtime::goals::Goal) -> GoalView {
        GoalView { id: g.id.0, kind: g.kind.clone(), target: g.target.clone(), state: g.state, agent: g.agent.clone() }
    }
}

/// Which goals the goals table lists: those not final, all, or those in one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Showing {
    Open,
    All,
    In(State),
}

impl Showing {
    /// `open`, `all`, or a state's name (`achieved`).
    pub fn parse(name: &str) -> Option<Showing> {
        match name {
            "open" => Some(Showing::Open),
            "all" => Some(Showing::All),
            _ => serde_json::from_value(serde_json::Value::String(name.into())).ok().map(Showing::In),
        }
    }

    pub fn admits(self, state: State) -> bool {
        match self {
            Showing::Open => !state.is_final(),
            Showing::All => true,
            Showing::In(s) => s == state,
        }
    }
}

/// Every state, in lifecycle order (the order of the goals table's counts).
pub const STATES: [State; 10] = [
    State::Formulated,
    State::Selected,
    State::Expanded,
    State::Committed,
    State::Dispatched,
    State::Deferred,
    State::Preempted,
    State::Achieved,
    State::Failed,
    State::Dropped,
];

/// The goals table: how many goals are in each state, and the first `limit` of those asked for,
/// from the first formulated, over the whole run (ended goals included).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GoalsView {
    /// (state, goals in it) for each state some goal is in, in lifecycle order.
    pub counts: Vec<(State, usize)>,
    /// How many goals are asked for; `goals` holds at most `limit` of them.
    pub matching: usize,
    pub goals: Vec<GoalView>,
}

impl GoalsView {
    pub fn of(
        goals: &framescript_runtime::goals::Goals,
        showing: Showing,
        kind: Option<&str>,
        limit: usize,
    ) -> GoalsView {
        let mut counts = [0; STATES.len()];
        for g in goals.all() {
            counts[STATES.iter().position(|&s| s == g.state).unwrap_or(0)] += 1;
        }
        let counts = STATES.iter().zip(counts).filter(|(_, n)| *n > 0).map(|(&s, n)| (s, n)).collect();
        let asked = || goals.all().iter().filter(|g| showing.admits(g.state) && kind.is_none_or(|k| g.kind == k));
        GoalsView { counts, matching: asked().count(), goals: asked().take(limit).map(GoalView::of).collect() }
    }
}

/// An instance as the trainer selects it: its slots as the centre's knowledge set them, and
/// why its goal is what it is (the rules tried, the rule that fired, its cornerstone case).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InstanceView {
    pub instance: String,
    /// The generic frame: `human`, `building` or `road`.
    pub frame: String,
    /// Every slot of the frame but `goal`, with its value (`None`: no value).
    pub slots: Vec<(String, Option<String>)>,
    pub goal: framescript_runtime::explain::Explanation,
    /// The values the goal may take, for a correction.
    pub goals: Vec<String>,
}

impl InstanceView {
    /// The instance `name` (`human_1200`, `building_955`, `road_4117`) of the centre's mirror.
    pub fn of(centre: &mut Centre, name: &str) -> Result<InstanceView, framescript_runtime::live::LiveError> {
        let frame = ["human", "building", "road"]
            .into_iter()
            .find(|f| name.strip_prefix(f).is_some_and(|rest| rest.starts_with('_')))
            .ok_or_else(|| framescript_runtime::live::LiveError::UnknownInstance(name.to_string()))?;
        let kb = centre.mirror_mut().kb_mut();
        let (names, goals): (Vec<String>, Vec<String>) = {
            let k = kb.knowledge().kb();
            let f = k.frame(frame).ok_or_else(|| framescript_runtime::live::LiveError::UnknownInstance(name.into()))?;
            let slots = k.visible_slots(f);
            let goals = slots
                .iter()
                .find(|(_, s)| s.name == "goal")
                .and_then(|(_, s)| match &s.range {
                    framescript::kb::Range::Enum(values) => Some(values.to_vec()),
                    _ => None,
                })
                .unwrap_or_default();
            (slots.into_iter().map(|(_, s)| s.name.clone()).filter(|s| s != "goal").collect(), goals)
        };
        let mut slots = Vec::new();
        for slot in names {
            let value = kb.get(name, &slot)?.map(|v| v.to_string());
            slots.push((slot, value));
        }
        let goal = kb.explain(name, "goal", &[])?;
        Ok(InstanceView { instance: name.to_string(), frame: frame.to_string(), slots, goal, goals })
    }
}
