//! Reads an RCRS `scenario.xml` (what stands where at time 0) and applies it to a [`Map`]:
//! refuges, centres and gas stations change their building's kind, hydrants mark roads, and the
//! fires, aftershocks and humans become a [`Scenario`]. The namespace is matched by URI, since
//! current files write it `scenario:` and older ones `rcr:`. As in the kernel (`GisScenario`),
//! repeated fires are one fire and a later aftershock at the same time replaces an earlier one;
//! unlike it, giving one building two different kinds is an error rather than last-wins, and an
//! unknown element in the scenario namespace is an error rather than ignored. The file is read
//! as it streams by; elements of other namespaces are skipped.

use super::gml::parse_u32;
use super::model::{AreaIdx, BuildingKind, Map};
use super::source::Source;
use super::xml::{self, Walk, XmlReader};
use crate::error::{Error, Result};
use crate::settings::Gis;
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
    read(Source::file(path), map, gis)
}

/// Reads scenario text (see [`read_file`]); `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path, map: &mut Map, gis: &Gis) -> Result<Scenario> {
    read(Source::bytes(bytes, path), map, gis)
}

fn read(source: Source, map: &mut Map, gis: &Gis) -> Result<Scenario> {
    let read = xml::read(source, &[SCENARIO_NS], |xml| {
        if !xml.is(SCENARIO_NS, "scenario") {
            let message = format!("the root element must be scenario (namespace {SCENARIO_NS})");
            return Err(xml.source().invalid(xml.offset(), xml.written_name(), message).into());
        }
        let mut read = Read::default();
        while let Some(at) = xml.child()? {
            if xml.in_namespace(SCENARIO_NS) {
                read.entry(&Entry { xml, at }, map, gis)?;
            }
            xml.skip()?;
        }
        Ok(read)
    })?;
    Ok(read.apply(map))
}

/// One element of the scenario, the reader's current one, with its offset for errors.
struct Entry<'a, 's> {
    xml: &'a XmlReader<'s>,
    at: u64,
}

impl Entry<'_, '_> {
    fn name(&self) -> &str {
        self.xml.local_name()
    }

    fn attribute(&self, name: &str) -> Option<&str> {
        self.xml.attribute(Some(SCENARIO_NS), name).or_else(|| self.xml.attribute(None, name))
    }

    /// An attribute's non-negative integer; `default` when it is missing, if there is one.
    fn number(&self, name: &str, default: Option<u32>) -> Result<u32> {
        match (self.attribute(name), default) {
            (Some(text), _) => {
                parse_u32(text).ok_or_else(|| self.invalid(format!("{name}={text:?} is not a non-negative integer")))
            }
            (None, Some(default)) => Ok(default),
            (None, None) => Err(self.invalid(format!("missing {name}"))),
        }
    }

    fn invalid(&self, message: impl Into<String>) -> Error {
        self.xml.source().invalid(self.at, self.xml.written_name(), message)
    }
}

/// What the scenario read so far: nothing of the map changes until every element is checked.
#[derive(Default)]
struct Read {
    scenario: Scenario,
    fires: HashSet<AreaIdx>,
    aftershocks: BTreeMap<u32, f64>,
    /// Each building's new kind and the offset of the element that gave it.
    kinds: HashMap<AreaIdx, (BuildingKind, u64)>,
    hydrants: Vec<AreaIdx>,
}

impl Read {
    fn entry(&mut self, e: &Entry, map: &Map, gis: &Gis) -> Walk<()> {
        let name = e.name();
        if name == "aftershock" {
            let time = e.number("time", None)?;
            let Some(text) = e.attribute("intensity") else {
                return Err(e.invalid("missing intensity").into());
            };
            let Some(intensity) = text.trim().parse::<f64>().ok().filter(|v| v.is_finite()) else {
                return Err(e.invalid(format!("intensity={text:?} is not a number")).into());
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
        if let Some(&(earlier, offset)) = self.kinds.get(&area) {
            if std::mem::discriminant(&earlier) != std::mem::discriminant(&kind) {
                let line = e.xml.source().position(offset).0;
                let message = format!("building {id} is already a {} (line {line})", kind_name(earlier));
                return Err(e.invalid(message).into());
            }
        }
        self.kinds.insert(area, (kind, e.at));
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
