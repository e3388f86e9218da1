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
    let mut read = Read::default();
    for node in root.children().filter(|c| c.is_element() && c.tag_name().namespace() == Some(SCENARIO_NS)) {
        read.entry(&Entry { at: &at, node, element: xml::written_name(node) }, map, gis)?;
    }
    Ok(read.apply(map))
}

/// One element of the scenario, with what its errors need.
struct Entry<'a, 'd, 'i> {
    at: &'a Located<'d, 'i>,
    node: Node<'d, 'i>,
    element: String,
}

impl Entry<'_, '_, '_> {
    fn name(&self) -> &str {
        self.node.tag_name().name()
    }

    fn attribute(&self, name: &str) -> Option<&str> {
        self.node.attribute((SCENARIO_NS, name)).or_else(|| self.node.attribute(name))
    }

    /// An attribute's non-negative integer; `default` when it is missing, if there is one.
    fn number(&self, name: &str, default: Option<u32>) -> Result<u32> {
        match (self.attribute(name), default) {
            (Some(text), _) => xml::parse_u32(text)
                .ok_or_else(|| self.invalid(format!("{name}={text:?} is not a non-negative integer"))),
            (None, Some(default)) => Ok(default),
            (None, None) => Err(self.invalid(format!("missing {name}"))),
        }
    }

    fn invalid(&self, message: impl Into<String>) -> crate::error::Error {
        self.at.invalid(self.node, &self.element, message)
    }
}

/// What the scenario read so far: nothing of the map changes until every element is checked.
#[derive(Default)]
struct Read {
    scenario: Scenario,
    fires: HashSet<AreaIdx>,
    aftershocks: BTreeMap<u32, f64>,
    kinds: HashMap<AreaIdx, (BuildingKind, u32)>,
    hydrants: Vec<AreaIdx>,
}

impl Read {
    fn entry(&mut self, e: &Entry, map: &Map, gis: &Gis) -> Result<()> {
        let name = e.name();
        if name == "aftershock" {
            let time = e.number("time", None)?;
            let Some(text) = e.attribute("intensity") else {
                return Err(e.invalid("missing intensity"));
            };
            let Some(intensity) = text.trim().parse::<f64>().ok().filter(|v| v.is_finite()) else {
                return Err(e.invalid(format!("intensity={text:?} is not a number")));
            };
            self.aftershocks.insert(time, intensity);
            return Ok(());
        }
        let (id, area) = located(e, map)?;
        let kind = match name {
            "refuge" => BuildingKind::Refuge {
                bed_capacity: e.number("bedCapacity", Some(gis.refuge_bed_capacity))?,
                refill_capacity: e.number("refillCapacity", Some(gis.refuge_refill_capacity))?,
            },
            "firestation" => BuildingKind::FireStation,
            "policeoffice" => BuildingKind::PoliceOffice,
            "ambulancecentre" => BuildingKind::AmbulanceCentre,
            "gasstation" => BuildingKind::GasStation,
            _ => {
                self.place(name, area);
                return Ok(());
            }
        };
        if let Some(&(earlier, line)) = self.kinds.get(&area) {
            if std::mem::discriminant(&earlier) != std::mem::discriminant(&kind) {
                return Err(e.invalid(format!("building {id} is already a {} (line {line})", kind_name(earlier))));
            }
        }
        self.kinds.insert(area, (kind, e.at.position(e.node).0));
        Ok(())
    }

    /// A fire, a hydrant or a human at `area`.
    fn place(&mut self, name: &str, area: AreaIdx) {
        match name {
            "fire" => {
                if self.fires.insert(area) {
                    self.scenario.fires.push(area);
                }
            }
            "hydrant" => self.hydrants.push(area),
            "civilian" => self.scenario.civilians.push(area),
            "firebrigade" => self.scenario.fire_brigades.push(area),
            "policeforce" => self.scenario.police_forces.push(area),
            _ => self.scenario.ambulance_teams.push(area),
        }
    }

    /// Everything checked: change the map.
    fn apply(self, map: &mut Map) -> Scenario {
        let mut scenario = self.scenario;
        scenario.aftershocks =
            self.aftershocks.into_iter().map(|(time, intensity)| Aftershock { time, intensity }).collect();
        for (area, (kind, _)) in self.kinds {
            if let Some(building) = map.building_mut(area) {
                building.kind = kind;
                if kind == BuildingKind::GasStation {
                    building.importance = 5;
                }
            }
        }
        for area in self.hydrants {
            map.set_hydrant(area, true);
        }
        scenario
    }
}

/// The entity id and area of an element's `location`, checked against what may stand there.
fn located(e: &Entry, map: &Map) -> Result<(u32, AreaIdx)> {
    let name = e.name();
    let place = match name {
        "refuge" | "firestation" | "policeoffice" | "ambulancecentre" | "gasstation" | "fire" => Place::Building,
        "hydrant" => Place::Road,
        "civilian" | "firebrigade" | "policeforce" | "ambulanceteam" => Place::Any,
        _ => return Err(e.invalid("unknown scenario element")),
    };
    let id = e.number("location", None)?;
    let Some(area) = map.area_by_id(id) else {
        return Err(e.invalid(format!("location {id} is not an area of the map")));
    };
    match (place, map.area(area).is_building()) {
        (Place::Building, false) => Err(e.invalid(format!("location {id} is a road; a {name} must be a building"))),
        (Place::Road, true) => Err(e.invalid(format!("location {id} is a building; a {name} must be a road"))),
        _ => Ok((id, area)),
    }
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
