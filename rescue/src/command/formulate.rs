//! Goal formulation: every step the command centre's world ([`CentreWorld`]) is mirrored into
//! instance frames of the rescue rules (`rescue/rules/rescue.fs`: `human`, `building`,
//! `road`), and the `goal` slot of every instance is decided by the compiled rules. Only the
//! slots whose values changed are written, so the live knowledge base decides again only the
//! instances whose inputs changed. Each decided conclusion other than `none` is one goal.
//!
//! How the centre's knowledge becomes slot values (the slots of LANGUAGE.md 9.2 to 9.4):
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

use crate::map::AreaIdx;
use crate::sim::centre::{CentreWorld, Entity};
use crate::sim::world::HumanKind;
use crate::sim::City;
use framescript::kb::Value;
use framescript_runtime::live::{LiveError, LiveKb};
use framescript_runtime::Knowledge;
use std::collections::{HashMap, HashSet};

/// The built-in rescue rules.
pub const RULES: &str = include_str!("../../rules/rescue.fs");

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

impl GoalKind {
    pub fn name(self) -> &'static str {
        match self {
            GoalKind::Rescue => "rescue",
            GoalKind::Douse => "douse",
            GoalKind::Clear => "clear",
            GoalKind::Scout => "scout",
        }
    }

    /// The generic frame of the goal order (LANGUAGE.md 9.5) this kind is an instance of.
    pub fn frame(self) -> &'static str {
        match self {
            GoalKind::Rescue => "rescueGoal",
            GoalKind::Douse => "douseGoal",
            GoalKind::Clear => "clearGoal",
            GoalKind::Scout => "scoutGoal",
        }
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
    /// What each instance's slots hold, so that only changes are written.
    written: HashMap<String, Vec<(&'static str, Option<Value>)>>,
    /// The area of each building and road instance.
    areas: HashMap<String, AreaIdx>,
}

impl Mirror {
    /// A mirror deciding with these rules (the built-in [`RULES`] or a trained knowledge
    /// base), holding every building and road of the city.
    pub fn new(knowledge: Knowledge, city: &City) -> Result<Mirror, LiveError> {
        let mut kb = LiveKb::new(knowledge)?;
        let (mut written, mut areas) = (HashMap::new(), HashMap::new());
        for (idx, area, _) in city.map.buildings() {
            let name = format!("building_{}", area.id);
            kb.create(&name, &["building"], &[("scouted", atom("no"))])?;
            written.insert(name.clone(), vec![("scouted", Some(atom("no"))), ("fieryness", None)]);
            areas.insert(name, idx);
        }
        for (idx, area, _) in city.map.roads() {
            let name = format!("road_{}", area.id);
            kb.create(&name, &["road"], &[])?;
            written.insert(name.clone(), vec![("blocked", None), ("requested", None), ("has_civilians", None)]);
            areas.insert(name, idx);
        }
        Ok(Mirror { kb, revision: 0, written, areas })
    }

    /// The built-in rules.
    pub fn builtin(city: &City) -> Mirror {
        let knowledge = Knowledge::parse("rescue/rules/rescue.fs", RULES)
            .unwrap_or_else(|e| unreachable!("the built-in rules check: {e:?}"));
        Mirror::new(knowledge, city).unwrap_or_else(|e| unreachable!("the built-in rules hold the city: {e}"))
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
            let name = format!("human_{id}");
            if !self.written.contains_key(&name) {
                self.kb.create(&name, &["human"], &[])?;
                self.written.insert(name.clone(), vec![("type", None), ("buriedness", None), ("health", None)]);
            }
            let health = match h.hp {
                0 => "dead",
                hp if hp < 3000 => "critical",
                hp if hp < crate::sim::world::FULL_HP || h.damage > 0 => "injured",
                _ => "healthy",
            };
            let kind = if h.kind == HumanKind::Civilian { "civilian" } else { "agent" };
            let buried = if h.buriedness > 0 { "buried" } else { "non_buried" };
            writes += self.set(&name, "type", Some(atom(kind)))?;
            writes += self.set(&name, "buriedness", Some(atom(buried)))?;
            writes += self.set(&name, "health", Some(atom(health)))?;
        }
        for (area, level) in buildings {
            let name = format!("building_{}", city.map.area(area).id);
            let fieryness = match level {
                0 => "unburnt",
                1 => "heating",
                2 => "burning",
                3 => "inferno",
                4..=7 => "extinguished",
                _ => "burnt_out",
            };
            writes += self.set(&name, "scouted", Some(atom("yes")))?;
            writes += self.set(&name, "fieryness", Some(atom(fieryness)))?;
        }
        // Roads: their slots also follow humans and agents, so all are worked out again, and
        // only the changes written.
        let blocked: HashSet<AreaIdx> = centre.blocked_roads(city).into_iter().collect();
        let known: HashSet<AreaIdx> = centre.roads().map(|(a, _)| a).collect();
        let mut near_agents: HashSet<AreaIdx> = HashSet::new();
        for (_, k) in centre.agents() {
            near_agents.insert(k.value.area);
            near_agents.extend(city.map.neighbours(k.value.area).iter().copied());
        }
        let mut near_civilians: HashSet<AreaIdx> = HashSet::new();
        for id in centre.civilians_in_need(city) {
            if let Some(k) = centre.human(id) {
                near_civilians.insert(k.value.area);
                near_civilians.extend(city.map.neighbours(k.value.area).iter().copied());
            }
        }
        for (idx, area, _) in city.map.roads() {
            let name = format!("road_{}", area.id);
            let is_blocked = blocked.contains(&idx);
            let blocked_value = known.contains(&idx).then(|| yes_no(is_blocked));
            writes += self.set(&name, "blocked", blocked_value)?;
            writes += self.set(&name, "requested", Some(yes_no(is_blocked && near_agents.contains(&idx))))?;
            writes += self.set(&name, "has_civilians", Some(yes_no(near_civilians.contains(&idx))))?;
        }
        Ok(writes)
    }

    /// Stores a slot's value when it differs from what is stored; 1 when it wrote.
    fn set(&mut self, name: &str, slot: &'static str, value: Option<Value>) -> Result<usize, LiveError> {
        let slots = self.written.entry(name.to_string()).or_default();
        let at = match slots.iter().position(|(s, _)| *s == slot) {
            Some(i) => i,
            None => {
                slots.push((slot, None));
                slots.len() - 1
            }
        };
        if slots[at].1 == value {
            return Ok(0);
        }
        let old = std::mem::replace(&mut slots[at].1, value.clone());
        match (old, value) {
            (_, Some(v)) => self.kb.put(name, slot, v)?,
            (Some(_), None) => self.kb.remove(name, slot, None)?,
            (None, None) => {}
        }
        Ok(1)
    }

    /// Every goal the rules decide now, in a fixed order (humans, buildings, roads, each by
    /// instance name).
    pub fn goals(&mut self) -> Result<Vec<Formulated>, LiveError> {
        let mut out = Vec::new();
        for (frame, prefix) in [("human", "human_"), ("building", "building_"), ("road", "road_")] {
            let mut decided = self.kb.decide(frame, "goal")?;
            decided.sort_by(|a, b| a.0.cmp(&b.0));
            for (instance, value) in decided {
                let Some(Value::Atom(conclusion)) = value else { continue };
                let kind = match (frame, conclusion.as_str()) {
                    ("human", "unbury") => GoalKind::Rescue,
                    ("building", "douse") => GoalKind::Douse,
                    ("building", "scout") => GoalKind::Scout,
                    ("road", "unblock") => GoalKind::Clear,
                    _ => continue,
                };
                let target = match frame {
                    "human" => match instance.strip_prefix(prefix).and_then(|n| n.parse::<u32>().ok()) {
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

fn yes_no(b: bool) -> Value {
    atom(if b { "yes" } else { "no" })
}
