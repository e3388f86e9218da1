//! Goal formulation: every step the command centre's world ([`CentreWorld`]) is mirrored into
//! instance frames of the rescue rules (`rules/rescue.fs`: `human`, `building`,
//! `road`), and the `goal` slot of every instance is decided by the compiled rules. Only the
//! slots whose values changed are written, so the live knowledge base decides again only the
//! instances whose inputs changed. Each decided conclusion other than `none` is one goal.
//!
//! How the centre's knowledge becomes slot values (the slots of the rescue example in `docs/language.md`):
//!
//! - a human seen or reported, `human_<id>`: `type` agent or civilian; `buriedness` buried
//!   when above 0; `health` dead at 0 HP, critical below 3000, injured below full HP or with
//!   damage, else healthy;
//! - every building of the map, `building_<id>`: `scouted` yes once the centre has news of it,
//!   else no; `fieryness` from the last report (levels 4 to 7 are `extinguished`), none while
//!   unknown;
//! - every road of the map, `road_<id>`: `blocked` yes while its known debris makes it
//!   impassable, no when known passable, none while unknown; `requested` yes while an agent
//!   reports standing on it or next to it and it is blocked; `has_civilians` yes while a
//!   civilian in need is known on it or in a building next to it.

use crate::goal::{GoalKind, Target};
use crate::known::{CentreWorld, Entity};
use framescript::kb::Value;
use framescript_runtime::live::{LiveError, LiveKb};
use framescript_runtime::Knowledge;
use rescue_world::map::AreaIdx;
use rescue_world::sim::world::HumanKind;
use rescue_world::sim::City;
use std::collections::HashMap;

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
    written: Vec<[Option<&'static str>; 3]>,
    /// The instance number of each human, by entity id.
    humans: HashMap<u32, usize>,
    /// The area of each building and road instance.
    areas: HashMap<String, AreaIdx>,
}

/// The slots mirrored into each frame's instances.
const SLOTS: [(&str, [&str; 3]); 3] = [
    ("human", ["type", "buriedness", "health"]),
    ("building", ["scouted", "fieryness", ""]),
    ("road", ["blocked", "requested", "has_civilians"]),
];
const HUMAN: usize = 0;
const BUILDING: usize = 1;
const ROAD: usize = 2;

impl Mirror {
    /// A mirror deciding with these rules (the built-in [`RULES`] or a trained knowledge
    /// base), holding every building and road of the city.
    pub fn new(knowledge: Knowledge, city: &City) -> Result<Mirror, LiveError> {
        let mut kb = LiveKb::new(knowledge)?;
        let n = city.map.areas().len();
        let (mut names, mut written, mut areas) = (vec![String::new(); n], vec![[None; 3]; n], HashMap::new());
        for (idx, area, _) in city.map.buildings() {
            let name = format!("building_{}", area.id);
            kb.create(&name, &["building"], &[("scouted", atom("no"))])?;
            written[idx.index()][0] = Some("no");
            areas.insert(name.clone(), idx);
            names[idx.index()] = name;
        }
        for (idx, area, _) in city.map.roads() {
            let name = format!("road_{}", area.id);
            kb.create(&name, &["road"], &[])?;
            areas.insert(name.clone(), idx);
            names[idx.index()] = name;
        }
        Ok(Mirror { kb, revision: 0, names, written, humans: HashMap::new(), areas })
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
        for entity in centre.changed_since(self.revision) {
            match entity {
                Entity::Human(id, k) => humans.push((id, k.value)),
                Entity::Building(a, k) => buildings.push((a, k.value.fieryness)),
                _ => {}
            }
        }
        self.revision = centre.revision();
        for (id, h) in humans {
            let i = match self.humans.get(&id) {
                Some(&i) => i,
                None => {
                    let name = format!("human_{id}");
                    self.kb.create(&name, &["human"], &[])?;
                    self.names.push(name);
                    self.written.push([None; 3]);
                    self.humans.insert(id, self.names.len() - 1);
                    self.names.len() - 1
                }
            };
            let health = match h.hp {
                0 => "dead",
                hp if hp < 3000 => "critical",
                hp if hp < rescue_world::sim::world::FULL_HP || h.damage > 0 => "injured",
                _ => "healthy",
            };
            let kind = if h.kind == HumanKind::Civilian { "civilian" } else { "agent" };
            let buried = if h.buriedness > 0 { "buried" } else { "non_buried" };
            writes += self.set(i, HUMAN, [Some(kind), Some(buried), Some(health)])?;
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
            writes += self.set(area.index(), BUILDING, [Some("yes"), Some(fieryness), None])?;
        }
        // Roads: their slots also follow humans and agents, so all are worked out again, and
        // only the changes written.
        let n = city.map.areas().len();
        let (mut blocked, mut known) = (vec![false; n], vec![false; n]);
        for a in centre.blocked_roads(city) {
            blocked[a.index()] = true;
        }
        for (a, _) in centre.roads() {
            known[a.index()] = true;
        }
        let around = |areas: &mut dyn Iterator<Item = AreaIdx>| {
            let mut near = vec![false; n];
            for a in areas {
                near[a.index()] = true;
                for b in city.map.neighbours(a) {
                    near[b.index()] = true;
                }
            }
            near
        };
        let near_agents = around(&mut centre.agents().map(|(_, k)| k.value.area));
        let in_need = centre.civilians_in_need(city);
        let near_civilians = around(&mut in_need.iter().filter_map(|&id| centre.human(id)).map(|k| k.value.area));
        for (idx, _, _) in city.map.roads() {
            let i = idx.index();
            let values = [
                known[i].then(|| yes_no(blocked[i])),
                Some(yes_no(blocked[i] && near_agents[i])),
                Some(yes_no(near_civilians[i])),
            ];
            writes += self.set(i, ROAD, values)?;
        }
        Ok(writes)
    }

    /// Stores the mirrored slots of instance `i` (of frame `frame`, see [`SLOTS`]) that differ
    /// from what is stored; gives how many it wrote.
    fn set(&mut self, i: usize, frame: usize, values: [Option<&'static str>; 3]) -> Result<usize, LiveError> {
        let mut writes = 0;
        for (k, value) in values.into_iter().enumerate() {
            let slot = SLOTS[frame].1[k];
            if slot.is_empty() || self.written[i][k] == value {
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
        let mut out = Vec::new();
        for frame in ["human", "building", "road"] {
            let mut decided: Vec<(String, GoalKind)> = Vec::new();
            self.kb.decide_each(frame, "goal", |_, instance, value| {
                let Some(Value::Atom(conclusion)) = value else { return };
                let Some(kind) = GoalKind::of_conclusion(frame, conclusion) else { return };
                decided.push((instance.to_string(), kind));
            })?;
            decided.sort_unstable();
            for (instance, kind) in decided {
                let target = match frame {
                    "human" => match instance.strip_prefix("human_").and_then(|n| n.parse::<u32>().ok()) {
                        Some(id) => Target::Human(id),
                        None => continue,
                    },
                    _ => match self.areas.get(&instance) {
                        Some(&a) => Target::Area(a),
                        None => continue,
                    },
                };
                out.push(Formulated { instance, kind, target });
            }
        }
        Ok(out)
    }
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
