//! Goal formulation: every step the command centre's world ([`CentreWorld`]) is mirrored into
//! instance frames of the rescue rules (`rules/rescue.fs`: `human`, `building`,
//! `road`), and the `goal` slot of every instance is decided by the compiled rules. Only the
//! slots whose values changed are written, so the live knowledge base decides again only the
//! instances whose inputs changed. Each decided conclusion other than `none` is one goal.
//!
//! How the centre's knowledge becomes slot values (the slots of the rescue example in
//! `docs/language.md`, and those this system adds):
//!
//! - a human seen or reported, `human_<id>`: `type` agent or civilian; `buriedness` buried
//!   when above 0; `health` ([`health`]) dead at 0 HP, critical below 3000, injured below full
//!   HP or with damage, else healthy; `place` ambulance while carried, else refuge, building
//!   or road by the area it is in;
//! - every building of the map, `building_<id>`: `scouted` yes once it was searched (a report
//!   came from it or from an area next to it, [`CentreWorld::searched`]), else no; `fieryness`
//!   from the last report, from near or afar (levels 4 to 7 are `extinguished`), none while
//!   unknown;
//! - every road of the map, `road_<id>`: `blocked` yes while its known debris makes it
//!   impassable, no when known passable, none while unknown; `requested` yes while an agent
//!   reports standing on it or next to it and it is blocked; `has_civilians` yes while a
//!   civilian in need is known on it or in a building next to it; `to_refuge` yes when it is
//!   on the way to a refuge ([`refuge_approaches`]), a fact of the map.

use crate::goal::{Aim, GoalClass, GoalKind, Target};
use crate::known::{CentreWorld, Entity, HumanKnown};
use framescript::kb::Value;
use framescript_runtime::live::{LiveError, LiveKb};
use framescript_runtime::Knowledge;
use rescue_world::map::AreaIdx;
use rescue_world::sim::world::HumanKind;
use rescue_world::sim::City;
use std::collections::{BTreeMap, HashMap};

/// The built-in rescue rules.
pub const RULES: &str = include_str!("../rules/rescue.fs");

/// The built-in rules, checked.
pub fn builtin_knowledge() -> Knowledge {
    Knowledge::parse("rescue/centre/rules/rescue.fs", RULES)
        .unwrap_or_else(|e| unreachable!("the built-in rules check: {e:?}"))
}

/// One decided conclusion: the instance, the kind of goal, its target.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Formulated {
    pub instance: String,
    pub kind: GoalKind,
    pub target: Target,
}

/// The centre's world as instance frames, kept up to date.
pub struct Mirror {
    kb: LiveKb,
    /// The centre's revision mirrored last.
    revision: u64,
    /// Instance names by instance number: areas by area index, then humans as they appear.
    names: Vec<String>,
    /// What each instance's mirrored slots hold (see [`SLOTS`]), so that only changes are
    /// written.
    written: Vec<[Option<&'static str>; WIDTH]>,
    /// The instance number of each human, by entity id.
    humans: HashMap<u32, usize>,
    /// The area of each building and road instance.
    areas: HashMap<String, AreaIdx>,
    /// Per area index: a road on the way to a refuge.
    to_refuge: Vec<bool>,
    /// The centre's revision whose visits were mirrored last.
    visits: u64,
    /// Per frame of [`SLOTS`], which of its mirrored slots the rules declare: rules saved
    /// before a slot was mirrored do without it.
    declared: [[bool; WIDTH]; 3],
    /// Every conclusion the rules decide now, in the order of [`Mirror::goals`], and their
    /// kinds by instance (to ask of one without making its place).
    decided: BTreeMap<Place, Formulated>,
    kinds: HashMap<String, GoalKind>,
    /// The conclusions decided again since the last [`Mirror::take_changes`], with what was
    /// decided for them before then.
    touched: BTreeMap<Place, Option<Formulated>>,
    /// Per area index, whether it is on or next to the area of an agent ([`NEAR_AGENT`]) and
    /// of a civilian in need ([`NEAR_CIVILIAN`]), as last mirrored; and the areas marked so.
    near: [Vec<bool>; 2],
    marked: [Vec<AreaIdx>; 2],
    /// The goals' targets whose reports came in the last update: humans, buildings and roads
    /// reported, and areas searched (see [`Mirror::updated`]).
    updated: Vec<Target>,
}

const NEAR_AGENT: usize = 0;
const NEAR_CIVILIAN: usize = 1;

/// Where a conclusion comes in the order goals are formulated: by frame (humans, buildings,
/// roads, as in [`SLOTS`]), then by instance name.
type Place = (usize, String);

/// What the rules came to decide, and stopped deciding, between two calls of
/// [`Mirror::take_changes`]; each in the order of [`Mirror::goals`]. A conclusion whose kind
/// changed is in both.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Changes {
    pub appeared: Vec<Formulated>,
    pub gone: Vec<Formulated>,
}

/// The slots mirrored into each frame's instances.
const SLOTS: [(&str, [&str; WIDTH]); 3] = [
    ("human", ["type", "buriedness", "health", "place"]),
    ("building", ["scouted", "fieryness", "", ""]),
    ("road", ["blocked", "requested", "has_civilians", "to_refuge"]),
];
/// The most slots a frame has mirrored.
const WIDTH: usize = 4;
const HUMAN: usize = 0;
const BUILDING: usize = 1;
const ROAD: usize = 2;

impl Mirror {
    /// A mirror deciding with these rules (the built-in [`RULES`] or a trained knowledge
    /// base), holding every building and road of the city.
    pub fn new(knowledge: Knowledge, city: &City) -> Result<Mirror, LiveError> {
        let declared = SLOTS.map(|(frame, slots)| {
            let kb = knowledge.kb();
            let f = kb.frame(frame);
            slots.map(|slot| !slot.is_empty() && f.is_some_and(|f| kb.slot(f, slot).is_some()))
        });
        let mut kb = LiveKb::new(knowledge)?;
        let n = city.map.areas().len();
        let (mut names, mut written, mut areas) = (vec![String::new(); n], vec![[None; WIDTH]; n], HashMap::new());
        for (idx, area, _) in city.map.buildings() {
            let name = format!("building_{}", area.id);
            kb.create(&name, &["building"], &[("scouted", atom("no"))])?;
            written[idx.index()][0] = Some("no");
            areas.insert(name.clone(), idx);
            names[idx.index()] = name;
        }
        let to_refuge = refuge_approaches(city);
        for (idx, area, _) in city.map.roads() {
            let name = format!("road_{}", area.id);
            // What a road's slots hold while nothing is known of it and no one is near it
            // (as `update` works them out), so that the first update writes only what the
            // first reports change.
            let values = [None, Some("no"), Some("no"), Some(yes_no(to_refuge[idx.index()]))];
            let mut slots = Vec::with_capacity(WIDTH);
            for (k, value) in values.into_iter().enumerate() {
                if let Some(v) = value.filter(|_| declared[ROAD][k]) {
                    slots.push((SLOTS[ROAD].1[k], atom(v)));
                    written[idx.index()][k] = Some(v);
                }
            }
            kb.create(&name, &["road"], &slots)?;
            areas.insert(name.clone(), idx);
            names[idx.index()] = name;
        }
        let mut mirror = Mirror {
            kb,
            revision: 0,
            names,
            written,
            humans: HashMap::new(),
            areas,
            to_refuge,
            visits: 0,
            declared,
            decided: BTreeMap::new(),
            kinds: HashMap::new(),
            touched: BTreeMap::new(),
            near: [Vec::new(), Vec::new()],
            marked: [Vec::new(), Vec::new()],
            updated: Vec::new(),
        };
        // The map's instances decided now, before the first step, as an RCRS agent prepares
        // with the map before the kernel's first step: a large city's first step then decides
        // only what its first reports change.
        mirror.decide()?;
        Ok(mirror)
    }

    /// A mirror deciding with these rules, holding what the centre knows now.
    pub fn of(knowledge: Knowledge, city: &City, known: &CentreWorld) -> Result<Mirror, LiveError> {
        let mut mirror = Mirror::new(knowledge, city)?;
        mirror.update(city, known)?;
        Ok(mirror)
    }

    /// The built-in rules.
    pub fn builtin(city: &City) -> Mirror {
        Mirror::new(builtin_knowledge(), city).unwrap_or_else(|e| unreachable!("the built-in rules hold the city: {e}"))
    }

    pub fn kb(&self) -> &LiveKb {
        &self.kb
    }

    pub fn kb_mut(&mut self) -> &mut LiveKb {
        &mut self.kb
    }

    /// Writes what changed in the centre's world since the last call. Gives the number of slot
    /// values written.
    pub fn update(&mut self, city: &City, centre: &CentreWorld) -> Result<usize, LiveError> {
        let mut writes = 0;
        // Humans and buildings: straight from their last reports, when they changed.
        let mut humans = Vec::new();
        let mut buildings = Vec::new();
        let mut roads = Vec::new();
        for entity in centre.changed_since(self.revision) {
            match entity {
                Entity::Human(id, k) => humans.push((id, k.value)),
                Entity::Building(a, k) => buildings.push((a, k.value.fieryness)),
                Entity::Road(a, _) => roads.push(a),
                _ => {}
            }
        }
        self.revision = centre.revision();
        self.updated.clear();
        self.updated.extend(humans.iter().map(|&(id, _)| Target::Human(id)));
        self.updated.extend(buildings.iter().map(|&(a, _)| Target::Area(a)));
        self.updated.extend(roads.iter().map(|&a| Target::Area(a)));
        for (id, h) in humans {
            let i = match self.humans.get(&id) {
                Some(&i) => i,
                None => {
                    let name = format!("human_{id}");
                    self.kb.create(&name, &["human"], &[])?;
                    self.names.push(name);
                    self.written.push([None; WIDTH]);
                    self.humans.insert(id, self.names.len() - 1);
                    self.names.len() - 1
                }
            };
            let kind = if h.kind == HumanKind::Civilian { "civilian" } else { "agent" };
            let buried = if h.buriedness > 0 { "buried" } else { "non_buried" };
            let place = match h.carried_by {
                Some(_) => "ambulance",
                None if city.is_refuge(h.area) => "refuge",
                None if city.map.area(h.area).is_building() => "building",
                None => "road",
            };
            writes += self.set(i, HUMAN, [Some(kind), Some(buried), Some(health(&h)), Some(place)])?;
        }
        // A building is scouted once it was searched: a report came from it or from next to it.
        let mut searched = Vec::new();
        for a in centre.visits_since(self.visits) {
            searched.push(a);
            searched.extend(city.map.neighbours(a).iter().copied());
        }
        self.visits = centre.revision();
        self.updated.extend(searched.iter().map(|&a| Target::Area(a)));
        for a in searched {
            if city.map.area(a).is_building() {
                let [_, fieryness, ..] = self.written[a.index()];
                writes += self.set(a.index(), BUILDING, [Some("yes"), fieryness, None, None])?;
            }
        }
        for (area, level) in buildings {
            let fieryness = match level {
                0 => "unburnt",
                1 => "heating",
                2 => "burning",
                3 => "inferno",
                4..=7 => "extinguished",
                _ => "burnt_out",
            };
            let [scouted, ..] = self.written[area.index()];
            writes += self.set(area.index(), BUILDING, [scouted, Some(fieryness), None, None])?;
        }
        // Roads: their slots also follow where agents and civilians in need are, so a road is
        // worked out again when its own report changed or it came or ceased to be near one.
        let first = self.near[NEAR_AGENT].is_empty();
        if first {
            self.near = [vec![false; city.map.areas().len()], vec![false; city.map.areas().len()]];
        }
        let mut touched: Vec<AreaIdx> = if first { city.map.roads().map(|(a, _, _)| a).collect() } else { roads };
        let around = |areas: &mut dyn Iterator<Item = AreaIdx>| {
            let mut near = Vec::new();
            for a in areas {
                near.push(a);
                near.extend(city.map.neighbours(a).iter().copied());
            }
            near
        };
        let agents = around(&mut centre.agents().map(|(_, k)| k.value.area));
        touched.extend(self.mark_near(NEAR_AGENT, agents));
        let in_need = centre.civilians_in_need(city);
        let civilians = around(&mut in_need.iter().filter_map(|&id| centre.human(id)).map(|k| k.value.area));
        touched.extend(self.mark_near(NEAR_CIVILIAN, civilians));
        touched.sort_unstable();
        touched.dedup();
        for a in touched {
            if !city.map.area(a).is_road() {
                continue;
            }
            let i = a.index();
            let known = centre.road(a);
            let blocked = known.is_some_and(|k| city.impassable(a, k.value.debris()));
            let values = [
                known.map(|_| yes_no(blocked)),
                Some(yes_no(blocked && self.near[NEAR_AGENT][i])),
                Some(yes_no(self.near[NEAR_CIVILIAN][i])),
                Some(yes_no(self.to_refuge[i])),
            ];
            writes += self.set(i, ROAD, values)?;
        }
        Ok(writes)
    }

    /// Marks the areas of `now` as near (what `which` of [`Mirror::near`] says), and unmarks
    /// those marked before; gives both, the areas whose mark may have changed.
    fn mark_near(&mut self, which: usize, now: Vec<AreaIdx>) -> Vec<AreaIdx> {
        let mut was = std::mem::take(&mut self.marked[which]);
        for a in &was {
            self.near[which][a.index()] = false;
        }
        for a in &now {
            self.near[which][a.index()] = true;
        }
        was.extend_from_slice(&now);
        self.marked[which] = now;
        was
    }

    /// Stores the mirrored slots of instance `i` (of frame `frame`, see [`SLOTS`]) that differ
    /// from what is stored; gives how many it wrote.
    fn set(&mut self, i: usize, frame: usize, values: [Option<&'static str>; WIDTH]) -> Result<usize, LiveError> {
        let mut writes = 0;
        for (k, value) in values.into_iter().enumerate() {
            let slot = SLOTS[frame].1[k];
            if !self.declared[frame][k] || self.written[i][k] == value {
                continue;
            }
            let old = std::mem::replace(&mut self.written[i][k], value);
            match (old, value) {
                (_, Some(v)) => self.kb.put(&self.names[i], slot, atom(v))?,
                (Some(_), None) => self.kb.remove(&self.names[i], slot, None)?,
                (None, None) => {}
            }
            writes += 1;
        }
        Ok(writes)
    }

    /// Every goal the rules decide now, in a fixed order (humans, buildings, roads, each by
    /// instance name).
    pub fn goals(&mut self) -> Result<Vec<Formulated>, LiveError> {
        self.decide()?;
        Ok(self.decided.values().cloned().collect())
    }

    /// Decides again the instances whose inputs changed, and gives what the rules came to
    /// decide and stopped deciding since the last call (the first call gives every goal).
    pub fn take_changes(&mut self) -> Result<Changes, LiveError> {
        self.decide()?;
        let mut changes = Changes::default();
        for (place, before) in std::mem::take(&mut self.touched) {
            let now = self.decided.get(&place);
            if before.as_ref() == now {
                continue;
            }
            changes.gone.extend(before);
            changes.appeared.extend(now.cloned());
        }
        Ok(changes)
    }

    /// The targets whose reports the last [`Mirror::update`] took in: humans, buildings and
    /// roads reported, and areas searched (with an area visited, the areas next to it).
    /// Nothing else that a goal's standing depends on can have changed.
    pub fn updated(&self) -> &[Target] {
        &self.updated
    }

    /// The instance that stands for `target`.
    pub fn instance_of(&self, target: Target) -> Option<String> {
        match target {
            Target::Human(id) => Some(format!("human_{id}")),
            Target::Area(a) => self.names.get(a.index()).filter(|n| !n.is_empty()).cloned(),
        }
    }

    /// The conclusions decided now for these instances, in the order of [`Mirror::goals`], each
    /// once.
    pub fn decided_among(&self, instances: impl IntoIterator<Item = String>) -> Vec<Formulated> {
        let mut places: Vec<Place> = instances.into_iter().map(|i| place(&i)).collect();
        places.sort_unstable();
        places.dedup();
        places.iter().filter_map(|p| self.decided.get(p).cloned()).collect()
    }

    /// Every conclusion decided now, in the order of [`Mirror::goals`], as the last
    /// [`Mirror::take_changes`] found them.
    pub fn all_decided(&self) -> impl Iterator<Item = &Formulated> {
        self.decided.values()
    }

    /// Whether the rules decide a goal of `kind` for `instance` now.
    pub fn decides(&self, kind: GoalKind, instance: &str) -> bool {
        self.kinds.get(instance) == Some(&kind)
    }

    /// Brings [`Mirror::goals`] up to date from the instances whose decided goal changed.
    fn decide(&mut self) -> Result<(), LiveError> {
        for (frame, (name, _)) in SLOTS.iter().enumerate() {
            let mut changed: Vec<(String, Option<GoalKind>)> = Vec::new();
            self.kb.decide_changed(name, "goal", |_, instance, value| {
                let kind = match value {
                    Some(Value::Atom(conclusion)) => GoalKind::of_conclusion(name, conclusion),
                    _ => None,
                };
                changed.push((instance.to_string(), kind));
            })?;
            for (instance, kind) in changed {
                let target = match kind.map(|_| self.target(frame, &instance)) {
                    Some(Some(target)) => Some(target),
                    _ => None,
                };
                let key = (frame, instance);
                let now = match (kind, target) {
                    (Some(kind), Some(target)) => Some(Formulated { instance: key.1.clone(), kind, target }),
                    _ => None,
                };
                let before = match &now {
                    Some(f) => {
                        self.kinds.insert(f.instance.clone(), f.kind);
                        self.decided.insert(key.clone(), f.clone())
                    }
                    None => {
                        self.kinds.remove(&key.1);
                        self.decided.remove(&key)
                    }
                };
                self.touched.entry(key).or_insert(before);
            }
        }
        Ok(())
    }

    /// What an instance of frame `frame` (an index of [`SLOTS`]) stands for.
    fn target(&self, frame: usize, instance: &str) -> Option<Target> {
        if frame == HUMAN {
            return instance.strip_prefix("human_").and_then(|n| n.parse::<u32>().ok()).map(Target::Human);
        }
        self.areas.get(instance).map(|&a| Target::Area(a))
    }

    /// The class of a goal for the goal order: `criticalRescueGoal` for a rescue of a human
    /// known critically injured, `refugeClearGoal` for a clearing of a road on the way to a
    /// refuge, else its kind's own.
    pub fn class_of(&self, aim: Aim, known: &CentreWorld) -> GoalClass {
        match (aim.kind, aim.target) {
            (GoalKind::Rescue, Target::Human(id))
                if known.human(id).is_some_and(|h| health(&h.value) == "critical") =>
            {
                GoalClass::CriticalRescue
            }
            (GoalKind::Clear, Target::Area(a)) if self.to_refuge.get(a.index()).copied().unwrap_or(false) => {
                GoalClass::RefugeClear
            }
            (kind, _) => GoalClass::of_kind(kind),
        }
    }
}

/// Where the conclusion for `instance` comes in the order goals are formulated: the mirror
/// names its instances after their frames.
fn place(instance: &str) -> Place {
    let frame = if instance.starts_with("human_") {
        HUMAN
    } else if instance.starts_with("building_") {
        BUILDING
    } else {
        ROAD
    };
    (frame, instance.to_string())
}

/// A human's `health`: dead at 0 HP (as rounded), critical below 3000, injured below full HP
/// or with damage, else healthy.
pub fn health(h: &HumanKnown) -> &'static str {
    match h.hp {
        0 => "dead",
        hp if hp < 3000 => "critical",
        hp if hp < rescue_world::sim::world::FULL_HP || h.damage > 0 => "injured",
        _ => "healthy",
    }
}

/// How many links of road from a refuge count as on the way to it.
pub const REFUGE_APPROACH: usize = 2;

/// Per area index: the roads on the way to a refuge, those within [`REFUGE_APPROACH`] links of
/// road of one (its entrances, and the roads into them), so that the way in and out of each
/// refuge can be kept clear.
pub fn refuge_approaches(city: &City) -> Vec<bool> {
    let map = &city.map;
    let mut on_way = vec![false; map.areas().len()];
    let mut frontier: Vec<AreaIdx> = map.buildings().map(|(a, _, _)| a).filter(|&a| city.is_refuge(a)).collect();
    for _ in 0..REFUGE_APPROACH {
        let mut next = Vec::new();
        for a in frontier {
            for &b in map.neighbours(a) {
                if map.area(b).is_road() && !on_way[b.index()] {
                    on_way[b.index()] = true;
                    next.push(b);
                }
            }
        }
        frontier = next;
    }
    on_way
}

fn atom(a: &str) -> Value {
    Value::Atom(a.to_string())
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}
