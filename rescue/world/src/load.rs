//! Loading a whole RCRS map directory: find the map and config folders, read the config, the
//! map and the scenario, and hand them back together. Both layouts RCRS uses are accepted:
//! `DIR/map.gml` (+ `scenario.xml`, with `config/` beside DIR) and `DIR/map/` + `DIR/config/`.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::map::{gml, scenario, Map, Scenario};
use crate::settings::Settings;
use std::path::{Path, PathBuf};

/// Choices beyond the directory.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// The scenario to read instead of the config's `gis.map.scenario` (`scenario.xml`). A
    /// relative path is taken inside the map folder. Unlike the default one, it must exist.
    pub scenario: Option<PathBuf>,
    /// The config folder to read instead of the one found beside the map.
    pub config_dir: Option<PathBuf>,
}

/// Where everything was found.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPaths {
    /// The folder holding the map file.
    pub map_dir: PathBuf,
    /// The config folder, if any (without one, [`Settings::default`] applies).
    pub config_dir: Option<PathBuf>,
    pub map_file: PathBuf,
    /// `None` when the default scenario file does not exist: the scenario is then empty, as in
    /// the kernel.
    pub scenario_file: Option<PathBuf>,
}

/// A loaded map directory: the map at time 0 with the scenario applied (building kinds,
/// hydrants), the rest of the scenario, and the config. Building floors and codes are the
/// file's; call [`Map::apply_placement`] for the config's random placement.
#[derive(Debug, Clone)]
pub struct LoadedMap {
    pub paths: MapPaths,
    pub config: Config,
    pub settings: Settings,
    pub map: Map,
    pub scenario: Scenario,
}

/// Loads the map directory `dir` (either layout) with its default scenario and config.
pub fn load(dir: impl AsRef<Path>) -> Result<LoadedMap> {
    load_with(dir, &LoadOptions::default())
}

/// Loads the map directory `dir` with the given options.
pub fn load_with(dir: impl AsRef<Path>, options: &LoadOptions) -> Result<LoadedMap> {
    let dir = dir.as_ref();
    let (map_dir, found_config) = locate(dir)?;
    let config_dir = options.config_dir.clone().or(found_config);
    let config = match &config_dir {
        Some(c) => Config::read_dir(c)?,
        None => Config::new(),
    };
    let settings = Settings::from_config(&config)?;
    let map_file = map_dir.join(&settings.gis.map_file);
    if map_dir == dir && !map_file.exists() {
        return Err(Error::NotAMapDir { dir: dir.to_path_buf(), file: settings.gis.map_file.clone() });
    }
    let mut map = gml::read_file(&map_file)?;
    let scenario_file = match &options.scenario {
        Some(file) => Some(map_dir.join(file)),
        None => Some(map_dir.join(&settings.gis.scenario_file)).filter(|f| f.exists()),
    };
    let scenario = match &scenario_file {
        Some(file) => scenario::read_file(file, &mut map, &settings.gis)?,
        None => Scenario::default(),
    };
    Ok(LoadedMap { paths: MapPaths { map_dir, config_dir, map_file, scenario_file }, config, settings, map, scenario })
}

/// Finds the map folder and the config folder of `dir`: `dir/map` and `dir/config` when `dir`
/// has a `map/` folder, otherwise `dir` itself and `dir/config` or, as RCRS lays maps out,
/// `dir/../config`.
pub fn locate(dir: &Path) -> Result<(PathBuf, Option<PathBuf>)> {
    let meta = std::fs::metadata(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
    if !meta.is_dir() {
        return Err(Error::NotAMapDir { dir: dir.to_path_buf(), file: "map.gml".into() });
    }
    let nested = dir.join("map");
    if nested.is_dir() {
        let config = Some(dir.join("config")).filter(|c| c.is_dir());
        return Ok((nested, config));
    }
    let config = [dir.join("config"), dir.join("..").join("config")].into_iter().find(|c| c.is_dir());
    Ok((dir.to_path_buf(), config))
}
