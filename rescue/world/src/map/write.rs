//! Writes a map directory that RCRS and [`crate::load`] read back: `DIR/map/map.gml`,
//! `DIR/map/scenario.xml` and a small `DIR/config/`, the layout of the RCRS test map.
//!
//! The GML has the RCRS namespaces and element structure (`rcr:map`, node, edge, building and
//! road lists, building attributes on the `gml:Face`) but no indentation: one element of a list
//! per line, which keeps a city of 100,000 buildings under 500 MB. Everything written is an id
//! or a number, so nothing needs escaping and no XML library is needed.
//!
//! The config holds exactly the values [`Settings`] reads, written from a `Settings` value in
//! this project's own words (not copied from the RCRS files): `kernel.cfg` includes the other
//! files, so a reader handed that file finds everything. It is not a complete RCRS config (no
//! kernel ports, simulator or agent lists): RCRS itself runs such a map with its own config
//! folder, and reads only the map folder from here. After writing,
//! the config is read back and compared, so a `Settings` that cannot be expressed as a config
//! (e.g. floor rates that do not match `max_floor`) is an error rather than a silent change.

use super::gml::{GML_NS, RCR_NS, XLINK_NS};
use super::model::{AreaKind, BuildingKind, Map};
use super::scenario::{Scenario, SCENARIO_NS};
use crate::config::{Config, KERNEL_FILE};
use crate::error::{Error, Result};
use crate::settings::{ChannelKind, Injury, Settings, COLLAPSE_DEGREES, DAMAGE_DEGREES, MATERIALS, SEVERITIES};
use std::fmt::Display;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Writes `map`, `scenario` and `settings` as `dir/map/<gis.map.file>`,
/// `dir/map/<gis.map.scenario>` and `dir/config/*.cfg`, creating the folders. Files already
/// there with the same names are replaced; others are left alone.
///
/// Buildings are written before roads, as RCRS lists them, so a map whose areas are not in
/// that order reads back with its areas reordered (a map read from GML always is in order).
pub fn write_map_dir(dir: &Path, map: &Map, scenario: &Scenario, settings: &Settings) -> Result<()> {
    let map_dir = dir.join("map");
    let config_dir = dir.join("config");
    for file in [&settings.gis.map_file, &settings.gis.scenario_file] {
        if file.is_empty() || file.contains(['#', '\n', '\r']) || file.trim() != file {
            let message = format!("cannot write a config naming the file {file:?} (it would not read back)");
            return Err(Error::File { path: config_dir, message });
        }
    }
    create_dir(&map_dir)?;
    create_dir(&config_dir)?;
    write_file(&map_dir.join(&settings.gis.map_file), |w| write_gml(w, map))?;
    write_file(&map_dir.join(&settings.gis.scenario_file), |w| write_scenario(w, map, scenario))?;
    write_config(&config_dir, settings)
}

/// A failed write (the loader's `Error::Io` says "cannot read").
fn write_error(path: &Path, e: io::Error) -> Error {
    Error::File { path: path.to_path_buf(), message: format!("cannot write: {e}") }
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))
}

/// Creates `path` and fills it through a buffered writer.
fn write_file(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<()> {
    let io_error = |e| write_error(path, e);
    let file = File::create(path).map_err(io_error)?;
    let mut w = BufWriter::with_capacity(1 << 16, file);
    fill(&mut w).map_err(io_error)?;
    w.flush().map_err(io_error)
}

/// A coordinate as RCRS files write them, with 3 decimals, when that reads back as the same
/// number; otherwise the shortest text that does (e.g. longitudes in degrees).
struct Coordinate(f64);

impl Display for Coordinate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if (v * 1000.0).round() / 1000.0 == v {
            write!(f, "{v:.3}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// Writes the map as RCRS GML.
pub fn write_gml(w: &mut impl Write, map: &Map) -> io::Result<()> {
    writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(w, r#"<rcr:map xmlns:rcr="{RCR_NS}" xmlns:xlink="{XLINK_NS}" xmlns:gml="{GML_NS}">"#)?;
    writeln!(w, "<rcr:nodelist>")?;
    for n in map.nodes() {
        writeln!(
            w,
            r#"<gml:Node gml:id="{}"><gml:pointProperty><gml:Point><gml:coordinates>{},{}</gml:coordinates></gml:Point></gml:pointProperty></gml:Node>"#,
            n.id,
            Coordinate(n.x_m),
            Coordinate(n.y_m)
        )?;
    }
    writeln!(w, "</rcr:nodelist>")?;
    writeln!(w, "<rcr:edgelist>")?;
    for e in map.edges() {
        writeln!(
            w,
            r##"<gml:Edge gml:id="{}"><gml:directedNode orientation="-" xlink:href="#{}"/><gml:directedNode orientation="+" xlink:href="#{}"/></gml:Edge>"##,
            e.id,
            map.node(e.start).id,
            map.node(e.end).id
        )?;
    }
    writeln!(w, "</rcr:edgelist>")?;
    writeln!(w, "<rcr:buildinglist>")?;
    for (_, area, b) in map.buildings() {
        write!(
            w,
            r#"<rcr:building gml:id="{}"><gml:Face rcr:floors="{}" rcr:buildingcode="{}" rcr:importance="{}""#,
            area.id, b.floors, b.code, b.importance
        )?;
        if b.capacity != 0 {
            write!(w, r#" rcr:capacity="{}""#, b.capacity)?;
        }
        write!(w, ">")?;
        write_sides(w, map, area)?;
        writeln!(w, "</gml:Face></rcr:building>")?;
    }
    writeln!(w, "</rcr:buildinglist>")?;
    writeln!(w, "<rcr:roadlist>")?;
    for (_, area, _) in map.roads() {
        write!(w, r#"<rcr:road gml:id="{}"><gml:Face>"#, area.id)?;
        write_sides(w, map, area)?;
        writeln!(w, "</gml:Face></rcr:road>")?;
    }
    writeln!(w, "</rcr:roadlist>")?;
    writeln!(w, "</rcr:map>")
}

/// A face's directed edges, with the neighbour of each passable one.
fn write_sides(w: &mut impl Write, map: &Map, area: &super::model::Area) -> io::Result<()> {
    for side in &area.edges {
        let orientation = if side.forward { '+' } else { '-' };
        write!(w, r##"<gml:directedEdge orientation="{orientation}" xlink:href="#{}""##, map.edge(side.edge).id)?;
        if let Some(n) = side.neighbour {
            write!(w, r#" rcr:neighbour="{}""#, map.area(n).id)?;
        }
        write!(w, "/>")?;
    }
    Ok(())
}

/// Writes the scenario: building kinds and hydrants from the map, then the fires, humans and
/// aftershocks of `scenario`, in its order (so it reads back equal).
pub fn write_scenario(w: &mut impl Write, map: &Map, scenario: &Scenario) -> io::Result<()> {
    writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(w, r#"<scenario:scenario xmlns:scenario="{SCENARIO_NS}">"#)?;
    let element =
        |w: &mut dyn Write, name: &str, id: u32| writeln!(w, r#"<scenario:{name} scenario:location="{id}"/>"#);
    for (_, area, b) in map.buildings() {
        match b.kind {
            BuildingKind::Plain => {}
            BuildingKind::Refuge { bed_capacity, refill_capacity } => writeln!(
                w,
                r#"<scenario:refuge scenario:location="{}" scenario:bedCapacity="{bed_capacity}" scenario:refillCapacity="{refill_capacity}"/>"#,
                area.id
            )?,
            BuildingKind::FireStation => element(w, "firestation", area.id)?,
            BuildingKind::PoliceOffice => element(w, "policeoffice", area.id)?,
            BuildingKind::AmbulanceCentre => element(w, "ambulancecentre", area.id)?,
            BuildingKind::GasStation => element(w, "gasstation", area.id)?,
        }
    }
    for area in map.areas() {
        if let AreaKind::Road(r) = &area.kind {
            if r.hydrant {
                element(w, "hydrant", area.id)?;
            }
        }
    }
    let lists = [
        ("fire", &scenario.fires),
        ("civilian", &scenario.civilians),
        ("firebrigade", &scenario.fire_brigades),
        ("policeforce", &scenario.police_forces),
        ("ambulanceteam", &scenario.ambulance_teams),
    ];
    for (name, list) in lists {
        for &at in list {
            element(w, name, map.area(at).id)?;
        }
    }
    for shock in &scenario.aftershocks {
        writeln!(
            w,
            r#"<scenario:aftershock scenario:time="{}" scenario:intensity="{}"/>"#,
            shock.time, shock.intensity
        )?;
    }
    writeln!(w, "</scenario:scenario>")
}

/// One config file being written: `key: value` lines under comments.
struct Cfg(String);

impl Cfg {
    fn new(about: &str) -> Cfg {
        let mut text = String::new();
        for line in about.lines() {
            text.push_str("# ");
            text.push_str(line);
            text.push('\n');
        }
        Cfg(text)
    }

    fn set(&mut self, key: &str, value: impl Display) {
        self.0.push_str(&format!("{key}: {value}\n"));
    }

    fn comment(&mut self, text: &str) {
        self.0.push_str(&format!("\n# {text}\n"));
    }
}

/// The config of `settings`, key by key, as the files [`write_config`] writes give it: what a
/// kernel tells its agents of a run whose config is not on disk.
pub fn config_of(settings: &Settings) -> Result<Config> {
    let mut config = Config::new();
    for (name, cfg) in config_files(settings) {
        // The files are read one by one here, so their includes of each other are left out.
        let text: String =
            cfg.0.lines().filter(|l| !l.trim_start().starts_with("!include")).map(|l| format!("{l}\n")).collect();
        config.read_str(&text, Path::new(name))?;
    }
    Ok(config)
}

/// Writes `settings` as config files in `dir` and checks that they read back as `settings`.
pub fn write_config(dir: &Path, settings: &Settings) -> Result<()> {
    let files = config_files(settings);
    for (name, cfg) in &files {
        let path = dir.join(name);
        std::fs::write(&path, cfg.0.as_bytes()).map_err(|e| write_error(&path, e))?;
    }
    let read = Config::read_dir(dir).and_then(|c| Settings::from_config(&c));
    if read.as_ref().ok() != Some(settings) {
        let why = match read {
            Err(e) => format!(": {e}"),
            Ok(_) => String::new(),
        };
        let message = format!(
            "these settings cannot be written as a config that reads back the same (random floor or building-code \
             rates need one weight per floor 1..=max-floor or code 0..=max-building-code){why}"
        );
        return Err(Error::File { path: dir.to_path_buf(), message });
    }
    Ok(())
}

/// The files and their text; `kernel.cfg` first, including all the others.
fn config_files(s: &Settings) -> Vec<(&'static str, Cfg)> {
    let mut files = vec![
        ("common.cfg", common_cfg(s)),
        ("gis.cfg", gis_cfg(s)),
        ("resq-fire.cfg", resq_fire_cfg(s)),
        ("perception.cfg", perception_cfg(s)),
        ("clear.cfg", clear_cfg(s)),
        ("collapse.cfg", collapse_cfg(s)),
        ("misc.cfg", misc_cfg(s)),
        ("ignition.cfg", ignition_cfg(s)),
        ("civilian.cfg", civilian_cfg(s)),
        ("comms.cfg", comms(s)),
    ];
    let kernel = kernel_cfg(s, &files);
    files.insert(0, (KERNEL_FILE, kernel));
    files
}

/// `kernel.cfg`: the kernel's own values, then every other file included.
fn kernel_cfg(s: &Settings, files: &[(&'static str, Cfg)]) -> Cfg {
    let mut kernel = Cfg::new(
        "Written by rescue gen-map: the values rescue::Settings reads, one file per simulator.\n\
         Hand this file to a loader; it includes the others.",
    );
    kernel.set("kernel.timesteps", s.kernel.timesteps);
    kernel.set("kernel.agents.think-time", s.kernel.think_time_ms);
    kernel.set("kernel.agents.ignoreuntil", s.kernel.ignore_until);
    kernel.0.push('\n');
    for (name, _) in files {
        kernel.0.push_str(&format!("!include {name}\n"));
    }
    kernel
}

fn common_cfg(s: &Settings) -> Cfg {
    let mut common = Cfg::new("Values every component reads.");
    if let Some(seed) = s.random_seed {
        common.set("random.seed", seed);
    }
    common.comment("Whether humans get random entity ids (RCRS reads the key spelt `senario`).");
    common.set("scenario.human.random-id", s.human_random_id);
    common.set("senario.human.random-id", s.human_random_id);
    common
}

fn gis_cfg(s: &Settings) -> Cfg {
    let g = &s.gis;
    let mut gis = Cfg::new("The map files, relative to the map folder, and building placement.");
    gis.set("gis.map.file", &g.map_file);
    gis.set("gis.map.scenario", &g.scenario_file);
    gis.set("gis.map.max-floor", g.max_floor);
    gis.set("gis.map.max-building-code", g.max_building_code);
    let rates = [
        ("gis.map.floor-placement.random", "floor-rate", 1, &g.floor_rates),
        ("gis.map.building-code-placement.random", "code-rate", 0, &g.code_rates),
    ];
    for (flag, name, first, weights) in rates {
        gis.set(flag, weights.is_some());
        for (i, w) in weights.iter().flatten().enumerate() {
            gis.set(&format!("{flag}.{name}.{}", first + i), w);
        }
    }
    gis.comment("Refuges without their own capacities in the scenario get these.");
    gis.set("gis.map.refuge.default-bedCapacity", g.refuge_bed_capacity);
    gis.set("gis.map.refuge.default-refillCapacity", g.refuge_refill_capacity);
    gis
}

fn resq_fire_cfg(s: &Settings) -> Cfg {
    let f = &s.fire;
    let mut fire = Cfg::new("Fire brigades' water, in litres, and distances in mm.");
    fire.set("fire.tank.maximum", f.tank_maximum);
    fire.set("fire.tank.refill_rate", f.refill_rate);
    fire.set("fire.tank.refill_hydrant_rate", f.refill_hydrant_rate);
    fire.set("fire.extinguish.max-distance", f.extinguish_max_distance);
    fire.set("fire.extinguish.max-sum", f.extinguish_max_sum);
    fire.comment("Temperatures at which each material catches fire.");
    for (name, value) in ["wooden", "steel", "concrete"].iter().zip(f.ignition_point) {
        fire.set(&format!("resq-fire.{name}_ignition"), value);
    }
    fire
}

fn perception_cfg(s: &Settings) -> Cfg {
    let p = &s.perception;
    let mut perception = Cfg::new("What agents see: line-of-sight reach (mm), rays, and rounding of others' health.");
    perception.set("perception.los.max-distance", p.max_distance);
    perception.set("perception.los.ray-count", p.ray_count);
    perception.set("perception.los.precision.hp", p.hp_precision);
    perception.set("perception.los.precision.damage", p.damage_precision);
    perception
}

fn clear_cfg(s: &Settings) -> Cfg {
    let c = &s.clear;
    let mut clear = Cfg::new("Police clearing: m² per step, reach and strip width in mm.");
    clear.set("clear.repair.rate", c.repair_rate);
    clear.set("clear.repair.distance", c.repair_distance);
    clear.set("clear.repair.rad", c.repair_rad);
    clear
}

fn collapse_cfg(s: &Settings) -> Cfg {
    let k = &s.collapse;
    let mut collapse = Cfg::new("Collapse at the earthquake: chance of each damage class per material.");
    for (m, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in COLLAPSE_DEGREES.iter().enumerate() {
            collapse.set(&format!("collapse.{material}.p-{degree}"), k.degree_probability[m][d]);
        }
    }
    collapse.comment("Brokenness of each damaged class: mean and standard deviation.");
    for (i, degree) in COLLAPSE_DEGREES[1..].iter().enumerate() {
        collapse.set(&format!("collapse.{degree}.mean"), k.degree_damage[i].0);
        collapse.set(&format!("collapse.{degree}.sd"), k.degree_damage[i].1);
    }
    collapse.comment("Debris on the roads, and the geometry it is computed from.");
    collapse.set("collapse.create-road-blockages", k.create_road_blockages);
    collapse.set("collapse.floor-height", k.floor_height_m);
    collapse.set("collapse.wall-extent.min", k.wall_extent.0);
    collapse.set("collapse.wall-extent.max", k.wall_extent.1);
    collapse
}

fn misc_cfg(s: &Settings) -> Cfg {
    let m = &s.misc;
    let mut misc = Cfg::new("Burial and injuries, per material and damage class.");
    for (mi, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in DAMAGE_DEGREES.iter().enumerate() {
            let key = format!("misc.buriedness.{material}.{degree}");
            misc.set(&format!("{key}.value"), m.buriedness[mi][d]);
            misc.set(&format!("{key}.rate"), m.buriedness_rate[mi][d]);
        }
    }
    for (cause, injury) in [("collapse", &m.collapse), ("bury", &m.bury), ("fire", &m.fire)] {
        write_injury(&mut misc, cause, injury);
    }
    misc
}

fn ignition_cfg(s: &Settings) -> Cfg {
    let i = &s.ignition;
    let mut ignition = Cfg::new("Fires that start by themselves, and how far a gas station's explosion reaches (mm).");
    ignition.set("ignition.random.lambda", i.random_lambda);
    ignition.set("ignition.gas_station.explosion.range", i.gas_station_explosion_range);
    ignition
}

fn civilian_cfg(s: &Settings) -> Cfg {
    let v = &s.civilian;
    let mut civilian = Cfg::new("When civilians call out.");
    civilian.set("civilian.help.probability", v.help_probability);
    civilian.set("civilian.ouch.probability", v.ouch_probability);
    civilian.set("civilian.conscious.threshold", v.conscious_threshold);
    civilian
}

fn write_injury(cfg: &mut Cfg, cause: &str, injury: &Injury) {
    cfg.comment(&format!("Injuries caused by {cause}."));
    for (m, material) in MATERIALS.iter().enumerate() {
        for (d, degree) in DAMAGE_DEGREES.iter().enumerate() {
            for (s, severity) in SEVERITIES.iter().enumerate() {
                cfg.set(&format!("misc.injury.{cause}.{material}.{degree}.{severity}"), injury.probability[m][d][s]);
            }
        }
    }
    for (s, severity) in SEVERITIES.iter().enumerate() {
        cfg.set(&format!("misc.injury.{cause}.{severity}"), injury.damage[s]);
    }
    for (a, agent) in ["ambulance", "police", "fire"].iter().enumerate() {
        cfg.set(&format!("misc.injury.{cause}.multiplier.{agent}"), injury.multiplier[a]);
    }
    cfg.set(&format!("misc.injury.{cause}.k"), injury.k);
    cfg.set(&format!("misc.injury.{cause}.l"), injury.l);
    cfg.set(&format!("misc.injury.{cause}.noise.mean"), injury.noise.0);
    cfg.set(&format!("misc.injury.{cause}.noise.sd"), injury.noise.1);
}

fn comms(s: &Settings) -> Cfg {
    let c = &s.comms;
    let mut cfg = Cfg::new("Communication channels: 0 is usually voice, the others radio.");
    cfg.set("comms.channels.count", c.channels.len());
    for (i, channel) in c.channels.iter().enumerate() {
        let key = |rest: &str| format!("comms.channels.{i}.{rest}");
        match channel.kind {
            ChannelKind::Voice { range, message_size, messages_max } => {
                cfg.set(&key("type"), "voice");
                cfg.set(&key("range"), range);
                cfg.set(&key("messages.size"), message_size);
                cfg.set(&key("messages.max"), messages_max);
            }
            ChannelKind::Radio { bandwidth } => {
                cfg.set(&key("type"), "radio");
                cfg.set(&key("bandwidth"), bandwidth);
            }
        }
        let noises = [
            ("input.dropout", channel.input_dropout),
            ("input.failure", channel.input_failure),
            ("output.dropout", channel.output_dropout),
            ("output.failure", channel.output_failure),
        ];
        for (which, p) in noises {
            let base = key(&format!("noise.{which}"));
            cfg.set(&format!("{base}.use"), p.is_some());
            if let Some(p) = p {
                cfg.set(&format!("{base}.p"), p);
            }
        }
    }
    cfg.set("comms.channels.max.platoon", c.max_platoon);
    cfg.set("comms.channels.max.centre", c.max_centre);
    cfg
}
