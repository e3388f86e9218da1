//! Reads an RCRS `map.gml` into a [`Map`] as it streams by: nodes, edges, buildings and roads,
//! matched by namespace URI (files differ in prefixes and some redeclare `gml` on every node).
//! Elements from other namespaces and `rcr:spacelist` are skipped, as the kernel skips them.
//! Every problem is reported with the file, line, column and element id; nothing here panics.
//!
//! Files list nodes, then edges, then buildings, then roads, and are read in one pass. A file
//! that lists them in another order is read again once per kind of list, in that order, so
//! that edges still find their nodes and faces their edges, whatever the order.

use super::builder::{BuildError, FaceEdge, MapBuilder};
use super::model::{Building, GmlId, Map};
use super::source::Source;
use super::xml::{self, Walk, XmlReader};
use crate::error::{Error, Result};
use std::path::Path;

/// The RCRS map namespace.
pub const RCR_NS: &str = "urn:roborescue:map:gml";
/// The GML namespace.
pub const GML_NS: &str = "http://www.opengis.net/gml";
/// The XLink namespace (edge references).
pub const XLINK_NS: &str = "http://www.w3.org/1999/xlink";

const NAMESPACES: &[&str] = &[RCR_NS, GML_NS, XLINK_NS];

/// Reads and checks a GML map file.
pub fn read_file(path: &Path) -> Result<Map> {
    read(Source::file(path))
}

/// Reads and checks GML text; `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Map> {
    read(Source::bytes(bytes, path))
}

fn read(source: Source) -> Result<Map> {
    let mut reader = Reader::default();
    if xml::read(source, NAMESPACES, |xml| reader.walk(xml, None))? == Pass::OutOfOrder {
        reader = Reader::default();
        for list in List::ALL {
            xml::read(source, NAMESPACES, |xml| reader.walk(xml, Some(list)))?;
        }
    }
    reader.build(&source)
}

/// The lists of a map, in the order they are read.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum List {
    Nodes,
    Edges,
    Buildings,
    Roads,
}

impl List {
    const ALL: [List; 4] = [List::Nodes, List::Edges, List::Buildings, List::Roads];

    /// The list the current element is, if it is one.
    fn of(xml: &XmlReader) -> Option<List> {
        if !xml.in_namespace(RCR_NS) {
            return None;
        }
        match xml.local_name() {
            "nodelist" => Some(List::Nodes),
            "edgelist" => Some(List::Edges),
            "buildinglist" => Some(List::Buildings),
            "roadlist" => Some(List::Roads),
            _ => None,
        }
    }

    /// The namespace and name of the list's items.
    fn item(self) -> (&'static str, &'static str) {
        match self {
            List::Nodes => (GML_NS, "Node"),
            List::Edges => (GML_NS, "Edge"),
            List::Buildings => (RCR_NS, "building"),
            List::Roads => (RCR_NS, "road"),
        }
    }
}

/// How a walk over the whole file went.
#[derive(PartialEq, Eq, Debug)]
enum Pass {
    Complete,
    /// A list came after a later kind of list: the file must be read list by list.
    OutOfOrder,
}

/// An element and its id, formatted only when an error needs it.
#[derive(Clone, Copy)]
struct What(&'static str, GmlId);

impl std::fmt::Display for What {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.0, self.1)
    }
}

/// Where an area added to the builder was found.
struct AreaAt {
    offset: u64,
    element: &'static str,
    /// Its first side in [`Reader::sides`].
    first_side: usize,
}

#[derive(Default)]
struct Reader {
    builder: MapBuilder,
    /// The offset of every node, edge and area added, by index, to locate duplicates and late errors.
    nodes: Vec<u64>,
    edges: Vec<u64>,
    areas: Vec<AreaAt>,
    /// The offsets of the directed edges of every area added, area after area.
    sides: Vec<u64>,
    /// The last kind of list met in a single pass.
    reached: Option<List>,
    /// The face being read.
    face: Vec<FaceEdge>,
}

impl Reader {
    /// Reads the lists of the root element: all of them in file order, or only `only`.
    fn walk(&mut self, xml: &mut XmlReader, only: Option<List>) -> Walk<Pass> {
        if !xml.is(RCR_NS, "map") {
            let message = format!("the root element must be rcr:map (namespace {RCR_NS})");
            return Err(xml.source().invalid(xml.offset(), xml.written_name(), message).into());
        }
        // In a single pass, an error may come from the order (an edge before its nodes): it
        // counts only if the lists turn out to be in order.
        let mut failed = None;
        while xml.child()?.is_some() {
            let Some(list) = List::of(xml).filter(|&l| only.is_none_or(|o| o == l)) else {
                xml.skip()?;
                continue;
            };
            if only.is_none() {
                if self.reached.is_some_and(|r| list < r) {
                    return Ok(Pass::OutOfOrder);
                }
                self.reached = Some(list);
            }
            if failed.is_some() {
                xml.skip()?;
                continue;
            }
            match self.list(xml, list) {
                Err(xml::Stop::Invalid(e)) if only.is_none() => {
                    failed = Some(e);
                    xml.leave_to(1)?;
                }
                other => other?,
            }
        }
        match failed {
            Some(e) => Err(xml::Stop::Invalid(e)),
            None => Ok(Pass::Complete),
        }
    }

    /// Reads the items of the current element, a list.
    fn list(&mut self, xml: &mut XmlReader, list: List) -> Walk<()> {
        let (ns, name) = list.item();
        while let Some(at) = xml.child()? {
            if !xml.is(ns, name) {
                xml.skip()?;
                continue;
            }
            match list {
                List::Nodes => self.node(xml, at)?,
                List::Edges => self.edge(xml, at)?,
                List::Buildings => self.area(xml, at, "rcr:building")?,
                List::Roads => self.area(xml, at, "rcr:road")?,
            }
        }
        Ok(())
    }

    /// The current element's `gml:id`.
    fn id(xml: &XmlReader, at: u64, element: &str) -> Result<GmlId> {
        let Some(text) = xml.attribute(Some(GML_NS), "id") else {
            return Err(xml.source().invalid(at, element, "missing gml:id"));
        };
        parse_u32(text)
            .ok_or_else(|| xml.source().invalid(at, element, format!("gml:id {text:?} is not a non-negative integer")))
    }

    /// "duplicate id (first defined at line L, column C)".
    fn duplicate(source: &Source, first: Option<&u64>) -> String {
        match first {
            Some(&offset) => {
                let (line, column) = source.position(offset);
                format!("duplicate id (first defined at line {line}, column {column})")
            }
            None => "duplicate id".into(),
        }
    }

    fn node(&mut self, xml: &mut XmlReader, at: u64) -> Walk<()> {
        let id = Self::id(xml, at, "gml:Node")?;
        let what = What("gml:Node", id);
        let source = *xml.source();
        let Some((coordinates, point)) = coordinates(xml, &["pointProperty", "Point", "coordinates"])? else {
            return Err(source.invalid(at, what, "no gml:pointProperty/gml:Point/gml:coordinates").into());
        };
        let (x, y) = point.map_err(|text| {
            source.invalid(coordinates, what, format!("coordinates {text:?} are not two numbers \"x,y\""))
        })?;
        match self.builder.add_node(id, x, y) {
            Ok(_) => {
                self.nodes.push(at);
                Ok(())
            }
            Err(BuildError::DuplicateNode { first, .. }) => {
                Err(source.invalid(at, what, Self::duplicate(&source, self.nodes.get(first.index()))).into())
            }
            Err(e) => Err(source.invalid(at, what, e.detail()).into()),
        }
    }

    fn edge(&mut self, xml: &mut XmlReader, at: u64) -> Walk<()> {
        let id = Self::id(xml, at, "gml:Edge")?;
        let what = What("gml:Edge", id);
        let source = *xml.source();
        let mut count = 0;
        let mut ends: [Option<(u64, Orientation, Href)>; 2] = [None, None];
        while let Some(child) = xml.child()? {
            if xml.is(GML_NS, "directedNode") {
                if let Some(slot) = ends.get_mut(count) {
                    *slot = Some((child, Orientation::of(xml), Href::of(xml)));
                }
                count += 1;
            }
            xml.skip()?;
        }
        if count != 2 {
            let message =
                format!("has {count} gml:directedNode element(s); expected exactly 2 (\"-\" start, \"+\" end)");
            return Err(source.invalid(at, what, message).into());
        }
        let (mut start, mut end) = (None, None);
        for (node, orientation, href) in ends.into_iter().flatten() {
            let invalid = |message: String| source.invalid(node, what, message);
            let forward = orientation.forward("gml:directedNode").map_err(invalid)?;
            let target = href.id("gml:directedNode").map_err(invalid)?;
            let slot = if forward { &mut end } else { &mut start };
            if slot.is_some() {
                let message = "the two gml:directedNode elements must have orientations \"-\" (start) and \"+\" (end)";
                return Err(source.invalid(at, what, message).into());
            }
            *slot = Some((node, target));
        }
        let (Some((start_node, start)), Some((end_node, end))) = (start, end) else {
            return Err(source.invalid(at, what, "an edge needs a start and an end node").into());
        };
        match self.builder.add_edge(id, start, end) {
            Ok(_) => {
                self.edges.push(at);
                Ok(())
            }
            Err(e @ BuildError::UnknownNode { is_end, .. }) => {
                Err(source.invalid(if is_end { end_node } else { start_node }, what, e.detail()).into())
            }
            Err(BuildError::DuplicateEdge { first, .. }) => {
                Err(source.invalid(at, what, Self::duplicate(&source, self.edges.get(first.index()))).into())
            }
            Err(e) => Err(source.invalid(at, what, e.detail()).into()),
        }
    }

    fn area(&mut self, xml: &mut XmlReader, at: u64, element: &'static str) -> Walk<()> {
        let id = Self::id(xml, at, element)?;
        let what = What(element, id);
        let source = *xml.source();
        let is_building = element == "rcr:building";
        let on_area = if is_building { BuildingAttributes::of(xml) } else { BuildingAttributes::default() };
        let mut on_face = BuildingAttributes::default();
        let first_side = self.sides.len();
        self.face.clear();
        let (mut faces, mut face_at) = (0, at);
        // The first bad side, reported once the area is known to have one face.
        let mut bad_side = None;
        while let Some(child) = xml.child()? {
            if !xml.is(GML_NS, "Face") {
                xml.skip()?;
                continue;
            }
            faces += 1;
            if faces > 1 {
                xml.skip()?;
                continue;
            }
            face_at = child;
            if is_building {
                on_face = BuildingAttributes::of(xml);
            }
            while let Some(side) = xml.child()? {
                if xml.is(GML_NS, "directedEdge") {
                    self.sides.push(side);
                    if bad_side.is_none() {
                        match face_edge(xml) {
                            Ok(edge) => self.face.push(edge),
                            Err(message) => bad_side = Some((side, message)),
                        }
                    }
                }
                xml.skip()?;
            }
        }
        match faces {
            0 => return Err(source.invalid(at, what, "has no gml:Face").into()),
            1 => {}
            _ => return Err(source.invalid(at, what, "has more than one gml:Face").into()),
        }
        if let Some((side, message)) = bad_side {
            return Err(source.invalid(side, what, message).into());
        }
        let added = if is_building {
            let building = on_face.or(on_area).building().map_err(|m| source.invalid(face_at, what, m))?;
            self.builder.add_building(id, &self.face, building)
        } else {
            self.builder.add_road(id, &self.face)
        };
        match added {
            Ok(_) => {
                self.areas.push(AreaAt { offset: at, element, first_side });
                Ok(())
            }
            Err(BuildError::DuplicateArea { first, .. }) => {
                let first = self.areas.get(first.index()).map(|a| &a.offset);
                Err(source.invalid(at, what, Self::duplicate(&source, first)).into())
            }
            Err(e @ (BuildError::UnknownEdge { position, .. } | BuildError::OpenFace { position, .. })) => {
                let side = self.sides.get(first_side + position).copied().unwrap_or(face_at);
                Err(source.invalid(side, what, e.detail()).into())
            }
            Err(e) => Err(source.invalid(face_at, what, e.detail()).into()),
        }
    }

    /// Builds the map; locates the errors found only once every area is known.
    fn build(self, source: &Source) -> Result<Map> {
        let Reader { builder, areas, sides, .. } = self;
        builder.build().map_err(|e| match e {
            BuildError::UnknownNeighbour { area, id, position, .. }
            | BuildError::SelfNeighbour { area, id, position } => {
                let Some(found) = areas.get(area.index()) else {
                    return Error::File { path: source.path.to_path_buf(), message: e.to_string() };
                };
                let side = sides.get(found.first_side + position).copied().unwrap_or(found.offset);
                source.invalid(side, format!("{} {id}", found.element), e.detail())
            }
            other => source.file_error(other.detail()),
        })
    }
}

/// Where a node's coordinates were written, and the point they give (or, if they are not
/// "x,y", their text).
type Coordinates = (u64, Result<(f64, f64), String>);

/// Within the current element, the coordinates in the text of its first `path[0]` child's
/// first `path[1]` child, and so on; the rest is skipped.
fn coordinates(xml: &mut XmlReader, path: &[&str]) -> Walk<Option<Coordinates>> {
    let mut found = None;
    let mut seen = false;
    while let Some(at) = xml.child()? {
        if seen || !xml.is(GML_NS, path[0]) {
            xml.skip()?;
            continue;
        }
        seen = true;
        found = match path {
            [_] => Some((at, point(xml.text()?))),
            _ => coordinates(xml, &path[1..])?,
        };
    }
    Ok(found)
}

/// Two finite numbers "x,y"; otherwise the text, trimmed, for the error.
fn point(text: &str) -> Result<(f64, f64), String> {
    let mut parts = text.split(',').map(|p| p.trim().parse::<f64>().ok().filter(|v| v.is_finite()));
    match (parts.next(), parts.next(), parts.next()) {
        (Some(Some(x)), Some(Some(y)), None) => Ok((x, y)),
        _ => Err(text.trim().to_string()),
    }
}

/// A `gml:directedEdge`: orientation, edge and neighbour, or what is wrong with it.
fn face_edge(xml: &XmlReader) -> Result<FaceEdge, String> {
    let forward = Orientation::of(xml).forward("gml:directedEdge")?;
    let edge = Href::of(xml).id("gml:directedEdge")?;
    let neighbour = match xml.attribute(Some(RCR_NS), "neighbour") {
        None => None,
        Some(text) => Some(parse_u32(text).ok_or_else(|| format!("rcr:neighbour={text:?} is not an area id"))?),
    };
    Ok(FaceEdge { edge, forward, neighbour })
}

/// An `orientation` attribute as found.
enum Orientation {
    Forward,
    Backward,
    Other(String),
    Missing,
}

impl Orientation {
    fn of(xml: &XmlReader) -> Orientation {
        match xml.attribute(None, "orientation").or_else(|| xml.attribute(Some(GML_NS), "orientation")) {
            Some("+") => Orientation::Forward,
            Some("-") => Orientation::Backward,
            Some(other) => Orientation::Other(other.to_string()),
            None => Orientation::Missing,
        }
    }

    /// "+" (true) or "-" (false); `element` names the element in the message otherwise.
    fn forward(self, element: &str) -> Result<bool, String> {
        match self {
            Orientation::Forward => Ok(true),
            Orientation::Backward => Ok(false),
            Orientation::Other(other) => Err(format!("{element} has orientation {other:?}; expected \"+\" or \"-\"")),
            Orientation::Missing => Err(format!("{element} has no orientation")),
        }
    }
}

/// An `xlink:href="#id"` reference as found.
enum Href {
    Id(GmlId),
    Bad(String),
    Missing,
}

impl Href {
    fn of(xml: &XmlReader) -> Href {
        match xml.attribute(Some(XLINK_NS), "href") {
            None => Href::Missing,
            Some(href) => href.strip_prefix('#').and_then(parse_u32).map_or(Href::Bad(href.to_string()), Href::Id),
        }
    }

    fn id(self, element: &str) -> Result<GmlId, String> {
        match self {
            Href::Id(id) => Ok(id),
            Href::Bad(href) => Err(format!("xlink:href {href:?} is not \"#<id>\"")),
            Href::Missing => Err(format!("{element} has no xlink:href")),
        }
    }
}

/// A building's attributes as written on one element: each a number, or its text if it is not one.
#[derive(Default)]
struct BuildingAttributes([Option<Result<u32, String>>; 4]);

impl BuildingAttributes {
    /// The attributes, with their defaults.
    const NAMES: [(&'static str, u32); 4] = [("floors", 1), ("buildingcode", 0), ("importance", 1), ("capacity", 0)];

    fn of(xml: &XmlReader) -> BuildingAttributes {
        BuildingAttributes(
            Self::NAMES.map(|(name, _)| xml.attribute(Some(RCR_NS), name).map(|t| parse_u32(t).ok_or(t.to_string()))),
        )
    }

    /// These, or `other`'s where these are missing.
    fn or(self, other: BuildingAttributes) -> BuildingAttributes {
        let [a, b, c, d] = self.0;
        let [e, f, g, h] = other.0;
        BuildingAttributes([a.or(e), b.or(f), c.or(g), d.or(h)])
    }

    /// The building, or the message for the first attribute that is not a number.
    fn building(self) -> Result<Building, String> {
        let mut values = [0; 4];
        for ((value, found), (name, default)) in values.iter_mut().zip(self.0).zip(Self::NAMES) {
            *value = match found {
                None => default,
                Some(Ok(v)) => v,
                Some(Err(text)) => return Err(format!("rcr:{name}={text:?} is not a non-negative integer")),
            };
        }
        let [floors, code, importance, capacity] = values;
        Ok(Building { floors, code, importance, capacity, ..Building::default() })
    }
}

/// Parses an id or count written as a non-negative integer (surrounding spaces allowed).
pub(crate) fn parse_u32(text: &str) -> Option<u32> {
    text.trim().parse().ok()
}
