//! The rescue domain: RCRS maps, scenarios and configs, the ground for the generator, simulator and command centre.

pub mod command;
pub mod config;
pub mod error;
pub mod generate;
mod load;
pub mod map;
pub mod settings;
pub mod sim;
pub mod web;

pub use config::Config;
pub use error::{Error, Result};
pub use load::{load, load_with, locate, LoadOptions, LoadedMap, MapPaths};
pub use map::{Map, MapInfo, Scenario};
pub use settings::Settings;
