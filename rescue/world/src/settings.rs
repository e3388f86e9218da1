//! The config values a simulation needs, typed and collected in one struct, with the RCRS
//! defaults for keys a config leaves out. The defaults are the values of the RCRS test configs
//! (see `shared/maps/FORMAT.md`), which are also what the RCRS code falls back to where it has a
//! default; so a map directory without `config/` behaves like a stock RCRS run.
//! Distances are mm, areas m², times timesteps unless a field says otherwise.

use crate::config::Config;
use crate::error::Result;

/// Building materials, indexed by RCRS building code (0 wood, 1 steel, 2 concrete).
pub const MATERIALS: [&str; 3] = ["wood", "steel", "concrete"];
/// The misc simulator's collapse classes, lightest first (brokenness 0, 1–25, 26–50, 51–100).
pub const DAMAGE_DEGREES: [&str; 4] = ["none", "partial", "half", "all"];
/// The collapse simulator's damage classes as `collapse.cfg` names them, lightest first.
pub const COLLAPSE_DEGREES: [&str; 5] = ["none", "slight", "moderate", "severe", "destroyed"];
/// Injury severities in `misc.cfg`.
pub const SEVERITIES: [&str; 3] = ["slight", "serious", "critical"];

/// Everything typed from the config.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub kernel: Kernel,
    /// `random.seed` (common.cfg). `None` means RCRS seeds from the clock. RCRS parses it as
    /// hexadecimal; here it is read as decimal, falling back to hexadecimal (`ff`).
    pub random_seed: Option<u64>,
    /// Whether humans get random entity ids. RCRS reads the misspelled `senario.human.random-id`
    /// (default true); `scenario.human.random-id` is taken when the misspelled key is absent.
    pub human_random_id: bool,
    pub gis: Gis,
    pub fire: Fire,
    pub perception: Perception,
    pub clear: Clear,
    pub collapse: Collapse,
    pub misc: Misc,
    pub ignition: Ignition,
    pub civilian: Civilian,
    pub comms: Comms,
}

/// Kernel timing (`kernel.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    /// `kernel.timesteps`: the run stops after this many steps.
    pub timesteps: u32,
    /// `kernel.agents.think-time`: ms agents have per step.
    pub think_time_ms: u32,
    /// `kernel.agents.ignoreuntil`: commands of the first steps are dropped.
    pub ignore_until: u32,
}

/// Map loading and building placement (`gis.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Gis {
    /// `gis.map.file`, relative to the map folder.
    pub map_file: String,
    /// `gis.map.scenario`, relative to the map folder.
    pub scenario_file: String,
    /// `gis.map.max-floor`: floors are capped at this, and random floors are 1..=max.
    pub max_floor: u32,
    /// `gis.map.max-building-code`: codes are capped at this, and random codes are 0..=max.
    pub max_building_code: u32,
    /// Weights of floors 1..=max_floor when `gis.map.floor-placement.random` is on
    /// (`...floor-rate.<n>`); index 0 is floor 1.
    pub floor_rates: Option<Vec<u32>>,
    /// Weights of codes 0..=max_building_code when `gis.map.building-code-placement.random` is on.
    pub code_rates: Option<Vec<u32>>,
    /// `gis.map.refuge.default-bedCapacity`, for refuges without `bedCapacity`.
    pub refuge_bed_capacity: u32,
    /// `gis.map.refuge.default-refillCapacity`, for refuges without `refillCapacity`.
    pub refuge_refill_capacity: u32,
}

/// Fire brigades' water (`resq-fire.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Fire {
    /// `fire.tank.maximum`: a full tank, and what brigades start with.
    pub tank_maximum: u32,
    /// `fire.tank.refill_rate`: water per step in a refuge.
    pub refill_rate: u32,
    /// `fire.tank.refill_hydrant_rate`: water per step at a hydrant.
    pub refill_hydrant_rate: u32,
    /// `fire.extinguish.max-distance`.
    pub extinguish_max_distance: u32,
    /// `fire.extinguish.max-sum`: water out per brigade per step.
    pub extinguish_max_sum: u32,
    /// Ignition temperatures per material (`resq-fire.<wooden|steel|concrete>_ignition`).
    pub ignition_point: [f64; 3],
}

/// Line-of-sight perception (`perception.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Perception {
    /// `perception.los.max-distance`.
    pub max_distance: u32,
    /// `perception.los.ray-count`.
    pub ray_count: u32,
    /// `perception.los.precision.hp`: others' hp is rounded to this.
    pub hp_precision: u32,
    /// `perception.los.precision.damage`: others' damage is rounded to this.
    pub damage_precision: u32,
}

/// Police clearing (`clear.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Clear {
    /// `clear.repair.rate`: m² of blockade per police force per step.
    pub repair_rate: u32,
    /// `clear.repair.distance`: reach of a clear.
    pub repair_distance: u32,
    /// `clear.repair.rad`: width of the cleared strip.
    pub repair_rad: u32,
}

/// Collapse at the earthquake (`collapse.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Collapse {
    /// `collapse.<material>.p-<degree>`: probability of each [`COLLAPSE_DEGREES`] class, per material.
    pub degree_probability: [[f64; 5]; 3],
    /// `collapse.<degree>.mean` / `.sd`: brokenness drawn for each damaged class
    /// (slight, moderate, severe, destroyed), as (mean, standard deviation).
    pub degree_damage: [(f64, f64); 4],
    /// `collapse.create-road-blockages`.
    pub create_road_blockages: bool,
    /// `collapse.floor-height`, metres per floor.
    pub floor_height_m: f64,
    /// `collapse.wall-extent.min` / `.max`.
    pub wall_extent: (f64, f64),
}

/// Injuries of one cause (collapse, burial or fire) in `misc.cfg`.
#[derive(Debug, Clone, PartialEq)]
pub struct Injury {
    /// `misc.injury.<cause>.<material>.<degree>.<severity>`: probability of each severity,
    /// per material and [`DAMAGE_DEGREES`] class.
    pub probability: [[[f64; 3]; 4]; 3],
    /// `misc.injury.<cause>.<severity>`: damage (HP lost per step) of each [`SEVERITIES`] level.
    pub damage: [f64; 3],
    /// `misc.injury.<cause>.multiplier.<ambulance|police|fire>`: factor for rescue agents.
    pub multiplier: [f64; 3],
    /// `misc.injury.<cause>.k` / `.l`: damage progression.
    pub k: f64,
    pub l: f64,
    /// `misc.injury.<cause>.noise.mean` / `.sd`.
    pub noise: (f64, f64),
}

/// Burial and injuries (`misc.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Misc {
    /// `misc.buriedness.<material>.<degree>.value`: buriedness of humans inside, per material and
    /// [`DAMAGE_DEGREES`] class.
    pub buriedness: [[u32; 4]; 3],
    /// `misc.buriedness.<material>.<degree>.rate`: probability of being buried.
    pub buriedness_rate: [[f64; 4]; 3],
    pub collapse: Injury,
    pub bury: Injury,
    pub fire: Injury,
}

/// Random fires (`ignition.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Ignition {
    /// `ignition.random.lambda`: Poisson mean of new fires per step.
    pub random_lambda: f64,
    /// `ignition.gas_station.explosion.range`.
    pub gas_station_explosion_range: u32,
}

/// Civilians' calls (`civilian.cfg`).
#[derive(Debug, Clone, PartialEq)]
pub struct Civilian {
    /// `civilian.help.probability`: a buried civilian calls for help.
    pub help_probability: f64,
    /// `civilian.ouch.probability`: a hurt civilian calls.
    pub ouch_probability: f64,
    /// `civilian.conscious.threshold`: below this hp a civilian is silent.
    pub conscious_threshold: u32,
}

/// Communication channels (`comms.cfg` and the file it includes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Comms {
    /// `comms.channels.<i>.*` for i in 0..`comms.channels.count`; empty without a comms config.
    pub channels: Vec<Channel>,
    /// `comms.channels.max.platoon`: radio channels a platoon agent may subscribe to.
    pub max_platoon: u32,
    /// `comms.channels.max.centre`.
    pub max_centre: u32,
}

/// One channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub kind: ChannelKind,
    /// Noise probabilities; `None` when the `.use` flag is off or absent.
    pub input_dropout: Option<f64>,
    pub input_failure: Option<f64>,
    pub output_dropout: Option<f64>,
    pub output_failure: Option<f64>,
}

/// What a channel carries.
#[derive(Debug, Clone, PartialEq)]
pub enum ChannelKind {
    /// Heard within `range` mm; each agent says at most `messages_max` messages of
    /// `message_size` bytes per step.
    Voice { range: u32, message_size: u32, messages_max: u32 },
    /// Radio with `bandwidth` bytes per step.
    Radio { bandwidth: u32 },
}

impl Default for Settings {
    fn default() -> Settings {
        Settings::from_config(&Config::new()).unwrap_or_else(|_| unreachable!("an empty config has no bad values"))
    }
}

impl Settings {
    /// Types the config, with defaults for unset keys. Fails on a value of the wrong type, and
    /// when random placement is on but a rate is missing or all rates are 0 (RCRS fails too).
    pub fn from_config(c: &Config) -> Result<Settings> {
        Ok(Settings {
            kernel: Kernel {
                timesteps: c.u32_or("kernel.timesteps", 300)?,
                think_time_ms: c.u32_or("kernel.agents.think-time", 1000)?,
                ignore_until: c.u32_or("kernel.agents.ignoreuntil", 3)?,
            },
            random_seed: random_seed(c)?,
            human_random_id: match c.bool("senario.human.random-id")? {
                Some(v) => v,
                None => c.bool_or("scenario.human.random-id", true)?,
            },
            gis: gis(c)?,
            fire: Fire {
                tank_maximum: c.u32_or("fire.tank.maximum", 15000)?,
                refill_rate: c.u32_or("fire.tank.refill_rate", 1500)?,
                refill_hydrant_rate: c.u32_or("fire.tank.refill_hydrant_rate", 400)?,
                extinguish_max_distance: c.u32_or("fire.extinguish.max-distance", 50000)?,
                extinguish_max_sum: c.u32_or("fire.extinguish.max-sum", 3000)?,
                ignition_point: [
                    c.float_or("resq-fire.wooden_ignition", 47.0)?,
                    c.float_or("resq-fire.steel_ignition", 47.0)?,
                    c.float_or("resq-fire.concrete_ignition", 47.0)?,
                ],
            },
            perception: Perception {
                max_distance: c.u32_or("perception.los.max-distance", 30000)?,
                ray_count: c.u32_or("perception.los.ray-count", 72)?,
                hp_precision: c.u32_or("perception.los.precision.hp", 1000)?,
                damage_precision: c.u32_or("perception.los.precision.damage", 50)?,
            },
            clear: Clear {
                repair_rate: c.u32_or("clear.repair.rate", 15)?,
                repair_distance: c.u32_or("clear.repair.distance", 10000)?,
                repair_rad: c.u32_or("clear.repair.rad", 2000)?,
            },
            collapse: collapse(c)?,
            misc: misc(c)?,
            ignition: Ignition {
                random_lambda: c.float_or("ignition.random.lambda", 0.000001)?,
                gas_station_explosion_range: c.u32_or("ignition.gas_station.explosion.range", 50000)?,
            },
            civilian: Civilian {
                help_probability: c.float_or("civilian.help.probability", 0.1)?,
                ouch_probability: c.float_or("civilian.ouch.probability", 0.1)?,
                conscious_threshold: c.u32_or("civilian.conscious.threshold", 2500)?,
            },
            comms: comms(c)?,
        })
    }
}

fn random_seed(c: &Config) -> Result<Option<u64>> {
    let Some(text) = c.get("random.seed") else { return Ok(None) };
    match text.parse::<u64>().ok().or_else(|| u64::from_str_radix(text, 16).ok()) {
        Some(seed) => Ok(Some(seed)),
        None => Err(c.error_at(
            "random.seed",
            format!("random.seed: expected a non-negative integer (decimal or hexadecimal), found {text:?}"),
        )),
    }
}

fn gis(c: &Config) -> Result<Gis> {
    let max_floor = c.u32_or("gis.map.max-floor", 3)?;
    let max_building_code = c.u32_or("gis.map.max-building-code", 2)?;
    let floor_rates = rates(c, "gis.map.floor-placement.random", "floor-rate", 1, max_floor)?;
    let code_rates = rates(c, "gis.map.building-code-placement.random", "code-rate", 0, max_building_code)?;
    Ok(Gis {
        map_file: c.str_or("gis.map.file", "map.gml").to_string(),
        scenario_file: c.str_or("gis.map.scenario", "scenario.xml").to_string(),
        max_floor,
        max_building_code,
        floor_rates,
        code_rates,
        refuge_bed_capacity: c.u32_or("gis.map.refuge.default-bedCapacity", 1000)?,
        refuge_refill_capacity: c.u32_or("gis.map.refuge.default-refillCapacity", 1000)?,
    })
}

/// The weights `<flag>.<name>.<first..=last>` when `flag` is on.
fn rates(c: &Config, flag: &str, name: &str, first: u32, last: u32) -> Result<Option<Vec<u32>>> {
    if !c.bool_or(flag, false)? {
        return Ok(None);
    }
    if last < first {
        return Err(c.error_at(flag, format!("{flag} is on but there is nothing to choose from (maximum {last})")));
    }
    let mut weights = Vec::new();
    for n in first..=last {
        let key = format!("{flag}.{name}.{n}");
        match c.parse::<u32>(&key, "a non-negative integer")? {
            Some(w) => weights.push(w),
            None => return Err(c.error_at(flag, format!("{flag} is on but {key} is not set"))),
        }
    }
    if weights.iter().all(|&w| w == 0) {
        return Err(c.error_at(flag, format!("{flag} is on but all its {name} weights are 0")));
    }
    Ok(Some(weights))
}

fn collapse(c: &Config) -> Result<Collapse> {
    // Defaults of collapse.cfg, per material, in COLLAPSE_DEGREES order.
    const P: [[f64; 5]; 3] = [[0.4, 0.1, 0.15, 0.15, 0.2], [0.2, 0.2, 0.2, 0.2, 0.2], [0.1, 0.1, 0.2, 0.25, 0.35]];
    let mut degree_probability = P;
    for (m, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in COLLAPSE_DEGREES.iter().enumerate() {
            degree_probability[m][d] = c.float_or(&format!("collapse.{material}.p-{degree}"), P[m][d])?;
        }
    }
    let mut degree_damage = [(25.0, 5.0), (50.0, 5.0), (75.0, 5.0), (100.0, 5.0)];
    for (i, degree) in COLLAPSE_DEGREES[1..].iter().enumerate() {
        let (mean, sd) = degree_damage[i];
        degree_damage[i] =
            (c.float_or(&format!("collapse.{degree}.mean"), mean)?, c.float_or(&format!("collapse.{degree}.sd"), sd)?);
    }
    Ok(Collapse {
        degree_probability,
        degree_damage,
        create_road_blockages: c.bool_or("collapse.create-road-blockages", true)?,
        floor_height_m: c.float_or("collapse.floor-height", 7.0)?,
        wall_extent: (c.float_or("collapse.wall-extent.min", 0.4)?, c.float_or("collapse.wall-extent.max", 1.0)?),
    })
}

fn misc(c: &Config) -> Result<Misc> {
    const BURIEDNESS: [[u32; 4]; 3] = [[0, 20, 30, 60], [0, 20, 35, 70], [0, 35, 60, 80]];
    const RATE: [[f64; 4]; 3] = [[0.0, 1.0, 1.0, 1.0], [0.0, 0.008, 0.008, 0.008], [0.0, 0.008, 0.008, 0.008]];
    let mut buriedness = BURIEDNESS;
    let mut buriedness_rate = RATE;
    for (m, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in DAMAGE_DEGREES.iter().enumerate() {
            let key = format!("misc.buriedness.{material}.{degree}");
            buriedness[m][d] = c.u32_or(&format!("{key}.value"), BURIEDNESS[m][d])?;
            buriedness_rate[m][d] = c.float_or(&format!("{key}.rate"), RATE[m][d])?;
        }
    }
    // The misc.cfg defaults; within a cause every degree but `none` shares one row per material.
    let collapse = injury(
        c,
        "collapse",
        [[0.5, 0.3, 0.02], [0.1, 0.03, 0.005], [0.1, 0.03, 0.005]],
        false,
        [2.0, 10.0, 10000.0],
        [0.2, 0.2, 0.2],
        (0.00025, 0.01),
    )?;
    let bury = injury(
        c,
        "bury",
        [[0.4, 0.5, 0.1], [0.4, 0.5, 0.1], [0.4, 0.5, 0.1]],
        false,
        [3.0, 15.0, 100.0],
        [0.2, 0.2, 0.2],
        (0.000035, 0.01),
    )?;
    let fire = injury(
        c,
        "fire",
        [[0.4, 0.2, 0.1], [0.4, 0.2, 0.1], [0.4, 0.2, 0.1]],
        true,
        [5.0, 20.0, 100.0],
        [1.0, 1.0, 0.2],
        (0.00025, 0.03),
    )?;
    Ok(Misc { buriedness, buriedness_rate, collapse, bury, fire })
}

/// One cause's injury table; `rows` are the per-material probabilities of the damaged degrees,
/// which also apply to `none` when `none_too` (fire hurts in an undamaged building).
fn injury(
    c: &Config,
    cause: &str,
    rows: [[f64; 3]; 3],
    none_too: bool,
    damage: [f64; 3],
    multiplier: [f64; 3],
    (k, l): (f64, f64),
) -> Result<Injury> {
    let mut probability = [[[0.0; 3]; 4]; 3];
    for (m, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in DAMAGE_DEGREES.iter().enumerate() {
            for (s, severity) in SEVERITIES.iter().enumerate() {
                let default = if d == 0 && !none_too { 0.0 } else { rows[m][s] };
                let key = format!("misc.injury.{cause}.{material}.{degree}.{severity}");
                probability[m][d][s] = c.float_or(&key, default)?;
            }
        }
    }
    let mut sizes = damage;
    for (s, severity) in SEVERITIES.iter().enumerate() {
        sizes[s] = c.float_or(&format!("misc.injury.{cause}.{severity}"), damage[s])?;
    }
    let mut factors = multiplier;
    for (a, agent) in ["ambulance", "police", "fire"].iter().enumerate() {
        factors[a] = c.float_or(&format!("misc.injury.{cause}.multiplier.{agent}"), multiplier[a])?;
    }
    Ok(Injury {
        probability,
        damage: sizes,
        multiplier: factors,
        k: c.float_or(&format!("misc.injury.{cause}.k"), k)?,
        l: c.float_or(&format!("misc.injury.{cause}.l"), l)?,
        noise: (
            c.float_or(&format!("misc.injury.{cause}.noise.mean"), 0.1)?,
            c.float_or(&format!("misc.injury.{cause}.noise.sd"), 0.01)?,
        ),
    })
}

fn comms(c: &Config) -> Result<Comms> {
    let count = c.u32_or("comms.channels.count", 0)?;
    let mut channels = Vec::new();
    for i in 0..count {
        let key = |rest: &str| format!("comms.channels.{i}.{rest}");
        let kind = match c.get(&key("type")) {
            Some("voice") => ChannelKind::Voice {
                range: c.u32_or(&key("range"), 30000)?,
                message_size: c.u32_or(&key("messages.size"), 256)?,
                messages_max: c.u32_or(&key("messages.max"), 1)?,
            },
            Some("radio") => ChannelKind::Radio { bandwidth: c.u32_or(&key("bandwidth"), 1024)? },
            Some(other) => {
                let k = key("type");
                return Err(c.error_at(&k, format!("{k}: expected voice or radio, found {other:?}")));
            }
            None => {
                let message = format!("comms.channels.count is {count} but {} is not set", key("type"));
                return Err(c.error_at("comms.channels.count", message));
            }
        };
        let noise = |which: &str| -> Result<Option<f64>> {
            let base = key(&format!("noise.{which}"));
            if c.bool_or(&format!("{base}.use"), false)? {
                Ok(Some(c.float_or(&format!("{base}.p"), 0.0)?))
            } else {
                Ok(None)
            }
        };
        channels.push(Channel {
            kind,
            input_dropout: noise("input.dropout")?,
            input_failure: noise("input.failure")?,
            output_dropout: noise("output.dropout")?,
            output_failure: noise("output.failure")?,
        });
    }
    Ok(Comms {
        channels,
        max_platoon: c.u32_or("comms.channels.max.platoon", 0)?,
        max_centre: c.u32_or("comms.channels.max.centre", 0)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn config(text: &str) -> Config {
        let mut c = Config::new();
        c.read_str(text, Path::new("/x/gis.cfg")).unwrap();
        c
    }

    #[test]
    fn defaults_without_config() {
        let s = Settings::default();
        assert_eq!(s.kernel, Kernel { timesteps: 300, think_time_ms: 1000, ignore_until: 3 });
        assert_eq!(s.random_seed, None);
        assert!(s.human_random_id);
        assert_eq!((s.gis.max_floor, s.gis.max_building_code, s.gis.floor_rates.clone()), (3, 2, None));
        assert_eq!(s.fire.tank_maximum, 15000);
        assert_eq!(s.misc.collapse.damage, [2.0, 10.0, 10000.0]);
        assert_eq!(s.misc.collapse.probability[0][0], [0.0; 3]);
        assert_eq!(s.misc.fire.probability[0][0], [0.4, 0.2, 0.1]);
        assert!(s.comms.channels.is_empty());
    }

    #[test]
    fn placement_rates_must_be_complete() {
        let c = config("gis.map.floor-placement.random=true\ngis.map.floor-placement.random.floor-rate.1=2\n");
        assert_eq!(
            Settings::from_config(&c).unwrap_err().to_string(),
            "/x/gis.cfg:1: gis.map.floor-placement.random is on but \
             gis.map.floor-placement.random.floor-rate.2 is not set"
        );
        let c = config(
            "gis.map.max-floor: 1\ngis.map.floor-placement.random=yes\ngis.map.floor-placement.random.floor-rate.1=0\n",
        );
        assert_eq!(
            Settings::from_config(&c).unwrap_err().to_string(),
            "/x/gis.cfg:2: gis.map.floor-placement.random is on but all its floor-rate weights are 0"
        );
        let c = config("random.seed: ff\n");
        assert_eq!(Settings::from_config(&c).unwrap().random_seed, Some(255));
    }

    #[test]
    fn bad_channel_type() {
        let c = config("comms.channels.count: 1\ncomms.channels.0.type: smoke\n");
        assert_eq!(
            Settings::from_config(&c).unwrap_err().to_string(),
            "/x/gis.cfg:2: comms.channels.0.type: expected voice or radio, found \"smoke\""
        );
    }
}
