//! The rescue world, as RoboCup Rescue has it: RCRS map directories (the map, the scenario, the
//! config and its typed settings), a generator of cities of any size, and the disaster
//! simulator with what its agents perceive and how the radio carries their messages. Nothing
//! here knows of FrameScript or of the command centre.

pub mod config;
pub mod error;
pub mod generate;
mod load;
pub mod map;
pub mod settings;
pub mod sim;
pub mod stats;

pub use config::Config;
pub use error::{Error, Result};
pub use load::{load, load_with, locate, LoadOptions, LoadedMap, MapPaths};
pub use map::{Map, MapInfo, Scenario};
pub use settings::Settings;
