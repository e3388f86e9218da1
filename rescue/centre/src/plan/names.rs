//! The PDDL object names of the rescue domain: areas by kind and entity id (`road255`,
//! `building300`), humans by kind and entity id (`ambulance1302`, `civilian1200`), and back.

use rescue_world::map::AreaIdx;
use rescue_world::sim::{City, HumanKind};

/// An area's object name: `road255`, `building300` (by entity id).
pub fn area_name(city: &City, area: AreaIdx) -> String {
    let a = city.map.area(area);
    format!("{}{}", if a.is_building() { "building" } else { "road" }, a.id)
}

/// The area an object name stands for.
pub fn parse_area(city: &City, name: &str) -> Option<AreaIdx> {
    let (building, id) =
        if let Some(id) = name.strip_prefix("building") { (true, id) } else { (false, name.strip_prefix("road")?) };
    let area = city.map.area_by_id(id.parse().ok()?)?;
    (city.map.area(area).is_building() == building).then_some(area)
}

/// The PDDL type of a human's kind.
pub fn agent_type(kind: HumanKind) -> &'static str {
    match kind {
        HumanKind::AmbulanceTeam => "ambulance",
        HumanKind::PoliceForce => "police",
        HumanKind::FireBrigade => "brigade",
        HumanKind::Civilian => "civilian",
    }
}

/// A human's object name: `ambulance1302`, `civilian1200` (by entity id).
pub fn human_name(kind: HumanKind, id: u32) -> String {
    format!("{}{id}", agent_type(kind))
}

/// An agent's object name: `ambulance1302`.
pub fn agent_name(kind: HumanKind, id: u32) -> String {
    human_name(kind, id)
}

/// The entity id in a human's object name (`ambulance1302`, `civilian1200`).
pub fn parse_human(name: &str) -> Option<u32> {
    let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    if digits.len() == name.len() {
        return None;
    }
    digits.parse().ok()
}
