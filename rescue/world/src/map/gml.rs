//! Reads an RCRS `map.gml` into a [`Map`]: nodes, edges, buildings and roads, matched by
//! namespace URI (files differ in prefixes and some redeclare `gml` on every node). Elements
//! from other namespaces and `rcr:spacelist` are skipped, as the kernel skips them. Every
//! problem is reported with the file, line, column and element id; nothing here panics.

use super::builder::{BuildError, FaceEdge, MapBuilder};
use super::model::{Building, GmlId, Map};
use super::xml::{self, Located};
use crate::error::{Error, Result};
use roxmltree::Node;
use std::path::Path;

/// The RCRS map namespace.
pub const RCR_NS: &str = "urn:roborescue:map:gml";
/// The GML namespace.
pub const GML_NS: &str = "http://www.opengis.net/gml";
/// The XLink namespace (edge references).
pub const XLINK_NS: &str = "http://www.w3.org/1999/xlink";

/// Reads and checks a GML map file.
pub fn read_file(path: &Path) -> Result<Map> {
    parse(&xml::read(path)?, path)
}

/// Reads and checks GML text; `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Map> {
    let text = xml::decode(bytes, path)?;
    let doc = xml::parse(text, path)?;
    Reader {
        at: Located { doc: &doc, path },
        builder: MapBuilder::new(),
        nodes: Vec::new(),
        edges: Vec::new(),
        areas: Vec::new(),
    }
    .read()
}

/// An element and its id, formatted only when an error needs it.
#[derive(Clone, Copy)]
struct What(&'static str, GmlId);

impl std::fmt::Display for What {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.0, self.1)
    }
}

struct Reader<'d, 'i> {
    at: Located<'d, 'i>,
    builder: MapBuilder,
    /// The element of every node, edge and area added, by index, to locate duplicates and late errors.
    nodes: Vec<Node<'d, 'i>>,
    edges: Vec<Node<'d, 'i>>,
    areas: Vec<(Node<'d, 'i>, &'static str)>,
}

impl<'d, 'i> Reader<'d, 'i> {
    fn read(mut self) -> Result<Map> {
        let root = self.at.doc.root_element();
        if !xml::is(root, RCR_NS, "map") {
            return Err(self.at.invalid(
                root,
                xml::written_name(root),
                format!("the root element must be rcr:map (namespace {RCR_NS})"),
            ));
        }
        let lists = |name: &'static str| root.children().filter(move |c| xml::is(*c, RCR_NS, name));
        for list in lists("nodelist") {
            for node in list.children().filter(|c| xml::is(*c, GML_NS, "Node")) {
                self.node(node)?;
            }
        }
        for list in lists("edgelist") {
            for edge in list.children().filter(|c| xml::is(*c, GML_NS, "Edge")) {
                self.edge(edge)?;
            }
        }
        for list in lists("buildinglist") {
            for area in list.children().filter(|c| xml::is(*c, RCR_NS, "building")) {
                self.area(area, "rcr:building")?;
            }
        }
        for list in lists("roadlist") {
            for area in list.children().filter(|c| xml::is(*c, RCR_NS, "road")) {
                self.area(area, "rcr:road")?;
            }
        }
        let builder = std::mem::take(&mut self.builder);
        builder.build().map_err(|e| self.late_error(e))
    }

    /// The element's `gml:id`.
    fn id(&self, node: Node, element: &str) -> Result<GmlId> {
        let Some(text) = node.attribute((GML_NS, "id")) else {
            return Err(self.at.invalid(node, element, "missing gml:id"));
        };
        xml::parse_u32(text)
            .ok_or_else(|| self.at.invalid(node, element, format!("gml:id {text:?} is not a non-negative integer")))
    }

    /// "duplicate id (first defined at line L, column C)".
    fn duplicate(&self, first: Node) -> String {
        let (line, column) = self.at.position(first);
        format!("duplicate id (first defined at line {line}, column {column})")
    }

    fn node(&mut self, node: Node<'d, 'i>) -> Result<()> {
        let id = self.id(node, "gml:Node")?;
        let what = What("gml:Node", id);
        let coordinates = xml::child(node, GML_NS, "pointProperty")
            .and_then(|p| xml::child(p, GML_NS, "Point"))
            .and_then(|p| xml::child(p, GML_NS, "coordinates"));
        let Some(coordinates) = coordinates else {
            return Err(self.at.invalid(node, what, "no gml:pointProperty/gml:Point/gml:coordinates"));
        };
        let text = coordinates.text().unwrap_or("");
        let mut parts = text.split(',').map(|p| p.trim().parse::<f64>().ok().filter(|v| v.is_finite()));
        let (Some(Some(x)), Some(Some(y)), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err(self.at.invalid(
                coordinates,
                what,
                format!("coordinates {:?} are not two numbers \"x,y\"", text.trim()),
            ));
        };
        match self.builder.add_node(id, x, y) {
            Ok(_) => {
                self.nodes.push(node);
                Ok(())
            }
            Err(BuildError::DuplicateNode { first, .. }) => {
                let message = self.nodes.get(first.index()).map_or("duplicate id".into(), |n| self.duplicate(*n));
                Err(self.at.invalid(node, what, message))
            }
            Err(e) => Err(self.at.invalid(node, what, e.detail())),
        }
    }

    /// A `#id` reference.
    fn href(&self, node: Node, what: What, element: &str) -> Result<GmlId> {
        let Some(href) = node.attribute((XLINK_NS, "href")) else {
            return Err(self.at.invalid(node, what, format!("{element} has no xlink:href")));
        };
        href.strip_prefix('#')
            .and_then(xml::parse_u32)
            .ok_or_else(|| self.at.invalid(node, what, format!("xlink:href {href:?} is not \"#<id>\"")))
    }

    /// `orientation` "+" (true) or "-" (false).
    fn orientation(&self, node: Node, what: What, element: &str) -> Result<bool> {
        let value = node.attribute("orientation").or_else(|| node.attribute((GML_NS, "orientation")));
        match value {
            Some("+") => Ok(true),
            Some("-") => Ok(false),
            Some(other) => Err(self.at.invalid(
                node,
                what,
                format!("{element} has orientation {other:?}; expected \"+\" or \"-\""),
            )),
            None => Err(self.at.invalid(node, what, format!("{element} has no orientation"))),
        }
    }

    fn edge(&mut self, edge: Node<'d, 'i>) -> Result<()> {
        let id = self.id(edge, "gml:Edge")?;
        let what = What("gml:Edge", id);
        let count = edge.children().filter(|c| xml::is(*c, GML_NS, "directedNode")).count();
        if count != 2 {
            return Err(self.at.invalid(
                edge,
                what,
                format!("has {count} gml:directedNode element(s); expected exactly 2 (\"-\" start, \"+\" end)"),
            ));
        }
        let mut start = None;
        let mut end = None;
        for node in edge.children().filter(|c| xml::is(*c, GML_NS, "directedNode")) {
            let forward = self.orientation(node, what, "gml:directedNode")?;
            let target = self.href(node, what, "gml:directedNode")?;
            let slot = if forward { &mut end } else { &mut start };
            if slot.is_some() {
                return Err(self.at.invalid(
                    edge,
                    what,
                    "the two gml:directedNode elements must have orientations \"-\" (start) and \"+\" (end)",
                ));
            }
            *slot = Some((node, target));
        }
        let (Some((start_node, start)), Some((end_node, end))) = (start, end) else {
            return Err(self.at.invalid(edge, what, "an edge needs a start and an end node"));
        };
        match self.builder.add_edge(id, start, end) {
            Ok(_) => {
                self.edges.push(edge);
                Ok(())
            }
            Err(e @ BuildError::UnknownNode { is_end, .. }) => {
                Err(self.at.invalid(if is_end { end_node } else { start_node }, what, e.detail()))
            }
            Err(BuildError::DuplicateEdge { first, .. }) => {
                let message = self.edges.get(first.index()).map_or("duplicate id".into(), |n| self.duplicate(*n));
                Err(self.at.invalid(edge, what, message))
            }
            Err(e) => Err(self.at.invalid(edge, what, e.detail())),
        }
    }

    /// A building attribute on the face (or, failing that, on the area element).
    fn attribute(&self, face: Node, area: Node, name: &str, default: u32, what: What) -> Result<u32> {
        let Some(text) = face.attribute((RCR_NS, name)).or_else(|| area.attribute((RCR_NS, name))) else {
            return Ok(default);
        };
        xml::parse_u32(text)
            .ok_or_else(|| self.at.invalid(face, what, format!("rcr:{name}={text:?} is not a non-negative integer")))
    }

    fn area(&mut self, area: Node<'d, 'i>, element: &'static str) -> Result<()> {
        let id = self.id(area, element)?;
        let what = What(element, id);
        let mut faces = area.children().filter(|c| xml::is(*c, GML_NS, "Face"));
        let Some(face) = faces.next() else {
            return Err(self.at.invalid(area, what, "has no gml:Face"));
        };
        if faces.next().is_some() {
            return Err(self.at.invalid(area, what, "has more than one gml:Face"));
        }
        let directed: Vec<Node> = face.children().filter(|c| xml::is(*c, GML_NS, "directedEdge")).collect();
        let mut sides = Vec::with_capacity(directed.len());
        for &node in &directed {
            let forward = self.orientation(node, what, "gml:directedEdge")?;
            let edge = self.href(node, what, "gml:directedEdge")?;
            let neighbour =
                match node.attribute((RCR_NS, "neighbour")) {
                    None => None,
                    Some(text) => Some(xml::parse_u32(text).ok_or_else(|| {
                        self.at.invalid(node, what, format!("rcr:neighbour={text:?} is not an area id"))
                    })?),
                };
            sides.push(FaceEdge { edge, forward, neighbour });
        }
        let added = if element == "rcr:building" {
            let building = Building {
                floors: self.attribute(face, area, "floors", 1, what)?,
                code: self.attribute(face, area, "buildingcode", 0, what)?,
                importance: self.attribute(face, area, "importance", 1, what)?,
                capacity: self.attribute(face, area, "capacity", 0, what)?,
                ..Building::default()
            };
            self.builder.add_building(id, &sides, building)
        } else {
            self.builder.add_road(id, &sides)
        };
        match added {
            Ok(_) => {
                self.areas.push((area, element));
                Ok(())
            }
            Err(BuildError::DuplicateArea { first, .. }) => {
                let message = self.areas.get(first.index()).map_or("duplicate id".into(), |(n, _)| self.duplicate(*n));
                Err(self.at.invalid(area, what, message))
            }
            Err(e @ (BuildError::UnknownEdge { position, .. } | BuildError::OpenFace { position, .. })) => {
                Err(self.at.invalid(directed.get(position).copied().unwrap_or(face), what, e.detail()))
            }
            Err(e) => Err(self.at.invalid(face, what, e.detail())),
        }
    }

    /// Locates an error found only once every area is known.
    fn late_error(&self, e: BuildError) -> Error {
        match e {
            BuildError::UnknownNeighbour { area, id, position, .. }
            | BuildError::SelfNeighbour { area, id, position } => {
                let Some(&(node, element)) = self.areas.get(area.index()) else {
                    return Error::File { path: self.at.path_buf(), message: e.to_string() };
                };
                let side = xml::child(node, GML_NS, "Face")
                    .and_then(|f| f.children().filter(|c| xml::is(*c, GML_NS, "directedEdge")).nth(position));
                self.at.invalid(side.unwrap_or(node), format!("{element} {id}"), e.detail())
            }
            other => Error::File { path: self.at.path_buf(), message: other.detail() },
        }
    }
}
