//! RCRS maps: the model ([`Map`]), its checked construction ([`MapBuilder`]), the readers of
//! `map.gml` and `scenario.xml`, their writer, the config's building placement, and a summary
//! for the CLI.

mod builder;
pub mod geometry;
pub mod gml;
mod id_index;
mod model;
mod namespaces;
mod placement;
pub mod scenario;
mod source;
mod summary;
mod utf8_stream;
pub mod write;
mod xml;
mod xml_syntax;
mod xml_tokens;

pub use builder::{BuildError, FaceEdge, MapBuilder};
pub use model::{
    Area, AreaEdge, AreaIdx, AreaKind, Bounds, Building, BuildingKind, Edge, EdgeIdx, GmlId, Map, Material, Node,
    NodeIdx, Point, Road,
};
pub use scenario::{Aftershock, Scenario};
pub use summary::MapInfo;
pub use write::write_map_dir;
