//! Reads an RCRS `scenario.xml` (what stands where at time 0) and applies it to a [`Map`]:
//! refuges, centres and gas stations change their building's kind, hydrants mark roads, and the
//! fires, aftershocks and humans become a [`Scenario`]. The namespace is matched by URI, since
//! current files write it `scenario:` and older ones `rcr:`. As in the kernel (`GisScenario`),
//! repeated fires are one fire and a later aftershock at the same time replaces an earlier one;
//! unlike it, giving one building two different kinds is an error rather than last-wins, and an
//! unknown element in the scenario namespace is an error rather than ignored.

use super::model::{AreaIdx, BuildingKind, Map};
use super::xml::{self, Located};
use crate::error::Result;
use crate::settings::Gis;
use roxmltree::Node;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

/// The scenario namespace.
pub const SCENARIO_NS: &str = "urn:roborescue:map:scenario";

/// What the scenario adds beyond building kinds and hydrants. Humans are listed by start area
/// in file order; several may share an area. Entity ids for them are the simulator's business.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scenario {
    /// Buildings burning at time 0 (`ignition=true`), first mention order, without repeats.
    pub fires: Vec<AreaIdx>,
    /// Later collapse events, by time.
    pub aftershocks: Vec<Aftershock>,
    pub civilians: Vec<AreaIdx>,
    pub fire_brigades: Vec<AreaIdx>,
    pub police_forces: Vec<AreaIdx>,
    pub ambulance_teams: Vec<AreaIdx>,
}

/// An aftershock: at timestep `time`, an earthquake of `intensity`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aftershock {
    pub time: u32,
    pub intensity: f64,
}

/// Reads a scenario file and applies it to `map`; `gis` gives refuges' default capacities.
/// On error the map is left unchanged.
pub fn read_file(path: &Path, map: &mut Map, gis: &Gis) -> Result<Scenario> {
    parse(&xml::read(path)?, path, map, gis)
}

/// Reads scenario text (see [`read_file`]); `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path, map: &mut Map, gis: &Gis) -> Result<Scenario> {
    let text = xml::decode(bytes, path)?;
    let doc = xml::parse(text, path)?;
    let at = Located { doc: &doc, path };
    let root = doc.root_element();
    if !xml::is(root, SCENARIO_NS, "scenario") {
        let message = format!("the root element must be scenario (namespace {SCENARIO_NS})");
        return Err(at.invalid(root, xml::written_name(root), message));
    }

    let mut scenario = Scenario::default();
    let mut fires = HashSet::new();
    let mut aftershocks = BTreeMap::new();
    let mut kinds: HashMap<AreaIdx, (BuildingKind, Node)> = HashMap::new();
    let mut hydrants = Vec::new();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().namespace() == Some(SCENARIO_NS)) {
        let element = xml::written_name(node);
        let attribute = |name: &str| node.attribute((SCENARIO_NS, name)).or_else(|| node.attribute(name));
        let number = |name: &str, default: Option<u32>| -> Result<u32> {
            match (attribute(name), default) {
                (Some(text), _) => xml::parse_u32(text).ok_or_else(|| {
                    at.invalid(node, &element, format!("{name}={text:?} is not a non-negative integer"))
                }),
                (None, Some(default)) => Ok(default),
                (None, None) => Err(at.invalid(node, &element, format!("missing {name}"))),
            }
        };
        let name = node.tag_name().name();
        if name == "aftershock" {
            let time = number("time", None)?;
            let Some(text) = attribute("intensity") else {
                return Err(at.invalid(node, &element, "missing intensity"));
            };
            let Some(intensity) = text.trim().parse::<f64>().ok().filter(|v| v.is_finite()) else {
                return Err(at.invalid(node, &element, format!("intensity={text:?} is not a number")));
            };
            aftershocks.insert(time, intensity);
            continue;
        }
        let place = match name {
            "refuge" | "firestation" | "policeoffice" | "ambulancecentre" | "gasstation" | "fire" => Place::Building,
            "hydrant" => Place::Road,
            "civilian" | "firebrigade" | "policeforce" | "ambulanceteam" => Place::Any,
            _ => return Err(at.invalid(node, &element, "unknown scenario element")),
        };
        let id = number("location", None)?;
        let Some(area) = map.area_by_id(id) else {
            return Err(at.invalid(node, &element, format!("location {id} is not an area of the map")));
        };
        let is_building = map.area(area).is_building();
        match (place, is_building) {
            (Place::Building, false) => {
                let message = format!("location {id} is a road; a {name} must be a building");
                return Err(at.invalid(node, &element, message));
            }
            (Place::Road, true) => {
                let message = format!("location {id} is a building; a {name} must be a road");
                return Err(at.invalid(node, &element, message));
            }
            _ => {}
        }
        let kind = match name {
            "refuge" => BuildingKind::Refuge {
                bed_capacity: number("bedCapacity", Some(gis.refuge_bed_capacity))?,
                refill_capacity: number("refillCapacity", Some(gis.refuge_refill_capacity))?,
            },
            "firestation" => BuildingKind::FireStation,
            "policeoffice" => BuildingKind::PoliceOffice,
            "ambulancecentre" => BuildingKind::AmbulanceCentre,
            "gasstation" => BuildingKind::GasStation,
            _ => {
                match name {
                    "fire" => {
                        if fires.insert(area) {
                            scenario.fires.push(area);
                        }
                    }
                    "hydrant" => hydrants.push(area),
                    "civilian" => scenario.civilians.push(area),
                    "firebrigade" => scenario.fire_brigades.push(area),
                    "policeforce" => scenario.police_forces.push(area),
                    _ => scenario.ambulance_teams.push(area),
                }
                continue;
            }
        };
        if let Some((earlier, first)) = kinds.get(&area) {
            if std::mem::discriminant(earlier) != std::mem::discriminant(&kind) {
                let (line, _) = at.position(*first);
                let message = format!("building {id} is already a {} (line {line})", kind_name(*earlier));
                return Err(at.invalid(node, &element, message));
            }
        }
        kinds.insert(area, (kind, node));
    }
    scenario.aftershocks = aftershocks.into_iter().map(|(time, intensity)| Aftershock { time, intensity }).collect();

    // Everything checked: change the map.
    for (area, (kind, _)) in kinds {
        if let Some(building) = map.building_mut(area) {
            building.kind = kind;
            if kind == BuildingKind::GasStation {
                building.importance = 5;
            }
        }
    }
    for area in hydrants {
        map.set_hydrant(area, true);
    }
    Ok(scenario)
}

#[derive(Clone, Copy)]
enum Place {
    Building,
    Road,
    Any,
}

fn kind_name(kind: BuildingKind) -> &'static str {
    match kind {
        BuildingKind::Plain => "plain building",
        BuildingKind::Refuge { .. } => "refuge",
        BuildingKind::FireStation => "fire station",
        BuildingKind::PoliceOffice => "police office",
        BuildingKind::AmbulanceCentre => "ambulance centre",
        BuildingKind::GasStation => "gas station",
    }
}
