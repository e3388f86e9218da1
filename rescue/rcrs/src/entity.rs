//! Entities as the protocol carries them: a type, an id and properties, each defined or not;
//! and change sets, what a step changed (or an agent perceived) and what was deleted.

use crate::urn::{EntityUrn, PropertyUrn};
use crate::wire;
use crate::DecodeError;

/// An entity id as the protocol carries it.
pub type EntityId = i32;

/// An entity with the properties sent.
#[derive(Debug, Clone, PartialEq)]
pub struct Entity {
    pub urn: EntityUrn,
    pub id: EntityId,
    pub properties: Vec<Property>,
}

impl Entity {
    /// The value of a property, if it was sent defined.
    pub fn get(&self, urn: PropertyUrn) -> Option<&Value> {
        self.properties.iter().find(|p| p.urn == urn).and_then(|p| p.value.as_ref())
    }

    /// An int property.
    pub fn int(&self, urn: PropertyUrn) -> Option<i32> {
        match self.get(urn) {
            Some(Value::Int(v)) => Some(*v),
            _ => None,
        }
    }

    /// An int-list property.
    pub fn ints(&self, urn: PropertyUrn) -> Option<&[i32]> {
        match self.get(urn) {
            Some(Value::IntList(v)) => Some(v),
            _ => None,
        }
    }
}

/// A property: `None` is a property sent undefined.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    pub urn: PropertyUrn,
    pub value: Option<Value>,
}

impl Property {
    pub fn new(urn: PropertyUrn, value: Value) -> Property {
        Property { urn, value: Some(value) }
    }

    pub fn undefined(urn: PropertyUrn) -> Property {
        Property { urn, value: None }
    }
}

/// The value of a property, in RCRS units (millimetres, litres, °C, ...).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Int(i32),
    Bool(bool),
    Double(f64),
    Bytes(Vec<u8>),
    IntList(Vec<i32>),
    IntMatrix(Vec<Vec<i32>>),
    Edges(Vec<Edge>),
    Point(f64, f64),
}

/// One side of an area's outline; `neighbour` is the area across it, 0 for a wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    pub start_x: i32,
    pub start_y: i32,
    pub end_x: i32,
    pub end_y: i32,
    pub neighbour: EntityId,
}

/// What changed of some entities, and which were deleted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChangeSet {
    pub changes: Vec<Entity>,
    pub deletes: Vec<EntityId>,
}

impl Entity {
    pub(crate) fn to_wire(&self) -> wire::EntityProto {
        wire::EntityProto {
            urn: self.urn.code(),
            entity_id: self.id,
            properties: self.properties.iter().map(Property::to_wire).collect(),
        }
    }

    pub(crate) fn from_wire(e: wire::EntityProto) -> Result<Entity, DecodeError> {
        let urn = EntityUrn::from_code(e.urn).ok_or(DecodeError::UnknownEntity(e.urn))?;
        let properties = e.properties.into_iter().map(Property::from_wire).collect::<Result<_, _>>()?;
        Ok(Entity { urn, id: e.entity_id, properties })
    }
}

impl Property {
    fn to_wire(&self) -> wire::PropertyProto {
        use wire::property_proto::Value as W;
        let value = self.value.as_ref().map(|v| match v {
            Value::Int(i) => W::IntValue(*i),
            Value::Bool(b) => W::BoolValue(*b),
            Value::Double(d) => W::DoubleValue(*d),
            Value::Bytes(b) => W::ByteList(b.clone()),
            Value::IntList(l) => W::IntList(wire::IntListProto { values: l.clone() }),
            Value::IntMatrix(m) => W::IntMatrix(wire::IntMatrixProto {
                values: m.iter().map(|row| wire::IntListProto { values: row.clone() }).collect(),
            }),
            Value::Edges(edges) => W::EdgeList(wire::EdgeListProto {
                edges: edges
                    .iter()
                    .map(|e| wire::EdgeProto {
                        start_x: e.start_x,
                        start_y: e.start_y,
                        end_x: e.end_x,
                        end_y: e.end_y,
                        neighbour: e.neighbour,
                    })
                    .collect(),
            }),
            Value::Point(x, y) => W::Point2D(wire::Point2DProto { x: *x, y: *y }),
        });
        wire::PropertyProto { urn: self.urn.code(), defined: value.is_some(), value }
    }

    fn from_wire(p: wire::PropertyProto) -> Result<Property, DecodeError> {
        use wire::property_proto::Value as W;
        let urn = PropertyUrn::from_code(p.urn).ok_or(DecodeError::UnknownProperty(p.urn))?;
        let value = match (p.defined, p.value) {
            (false, _) => None,
            (true, None) => return Err(DecodeError::NoValue(urn)),
            (true, Some(v)) => Some(match v {
                W::IntValue(i) => Value::Int(i),
                W::BoolValue(b) => Value::Bool(b),
                W::DoubleValue(d) => Value::Double(d),
                W::ByteList(b) => Value::Bytes(b),
                W::IntList(l) => Value::IntList(l.values),
                W::IntMatrix(m) => Value::IntMatrix(m.values.into_iter().map(|r| r.values).collect()),
                W::EdgeList(l) => Value::Edges(
                    l.edges
                        .into_iter()
                        .map(|e| Edge {
                            start_x: e.start_x,
                            start_y: e.start_y,
                            end_x: e.end_x,
                            end_y: e.end_y,
                            neighbour: e.neighbour,
                        })
                        .collect(),
                ),
                W::Point2D(p) => Value::Point(p.x, p.y),
            }),
        };
        Ok(Property { urn, value })
    }
}

impl ChangeSet {
    pub(crate) fn to_wire(&self) -> wire::ChangeSetProto {
        wire::ChangeSetProto {
            changes: self
                .changes
                .iter()
                .map(|e| wire::change_set_proto::EntityChangeProto {
                    entity_id: e.id,
                    urn: e.urn.code(),
                    properties: e.properties.iter().map(Property::to_wire).collect(),
                })
                .collect(),
            deletes: self.deletes.clone(),
        }
    }

    pub(crate) fn from_wire(c: wire::ChangeSetProto) -> Result<ChangeSet, DecodeError> {
        let changes = c
            .changes
            .into_iter()
            .map(|e| {
                Entity::from_wire(wire::EntityProto { urn: e.urn, entity_id: e.entity_id, properties: e.properties })
            })
            .collect::<Result<_, _>>()?;
        Ok(ChangeSet { changes, deletes: c.deletes })
    }
}
