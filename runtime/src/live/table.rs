//! Instances in columns: one table per combination of generic frames (most instances have one),
//! one dense column per visible slot. An enumerated slot is a column of `u8` codes, a numeric
//! slot a column of `f64`, every other slot (references, strings, multivalued sets) a column
//! of values. Removed rows stay, marked dead, so row numbers never move.

use framescript::ir::{MAX_CODES, MISSING};
use framescript::jit::Column;
use framescript::kb::{FrameId, KnowledgeBase, Range, Value};

/// How a slot's values are held.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// Codes into these values.
    Codes(Vec<String>),
    Numbers,
    Values,
}

#[derive(Debug, Clone)]
pub enum Data {
    /// `Column::Codes` or `Column::Numbers`, as the compiled functions read them.
    Native(Column),
    Values(Vec<Option<Value>>),
}

#[derive(Debug, Clone)]
pub struct SlotColumn {
    pub name: String,
    pub kind: Kind,
    pub data: Data,
}

impl SlotColumn {
    fn push_missing(&mut self) {
        match &mut self.data {
            Data::Native(Column::Codes(v)) => v.push(MISSING),
            Data::Native(Column::Numbers(v)) => v.push(f64::NAN),
            Data::Values(v) => v.push(None),
        }
    }

    pub fn get(&self, row: usize) -> Option<Value> {
        match (&self.data, &self.kind) {
            (Data::Native(Column::Codes(v)), Kind::Codes(values)) => {
                let c = v[row];
                (c != MISSING).then(|| Value::Atom(values[c as usize].clone()))
            }
            (Data::Native(Column::Numbers(v)), _) => (!v[row].is_nan()).then_some(Value::Number(v[row])),
            (Data::Values(v), _) => v[row].clone(),
            _ => unreachable!("a column's data matches its kind"),
        }
    }

    /// Stores a value (or clears it); the value has been checked against the range.
    pub fn set(&mut self, row: usize, value: Option<&Value>) {
        match (&mut self.data, &self.kind) {
            (Data::Native(Column::Codes(v)), Kind::Codes(values)) => {
                v[row] = match value {
                    Some(Value::Atom(a)) => values.iter().position(|x| x == a).map_or(MISSING, |p| p as u8),
                    _ => MISSING,
                }
            }
            (Data::Native(Column::Numbers(v)), _) => {
                v[row] = match value {
                    Some(Value::Number(n)) => *n,
                    _ => f64::NAN,
                }
            }
            (Data::Values(v), _) => v[row] = value.cloned(),
            _ => unreachable!("a column's data matches its kind"),
        }
    }
}

/// The instances of one combination of generic frames.
#[derive(Debug, Clone)]
pub struct Table {
    pub frames: Vec<FrameId>,
    pub columns: Vec<SlotColumn>,
    pub names: Vec<String>,
    pub alive: Vec<bool>,
    /// Creation order across all tables: `exists` finds the first.
    pub seq: Vec<u64>,
}

impl Table {
    pub fn new(kb: &KnowledgeBase, frames: Vec<FrameId>) -> Table {
        let mut columns: Vec<SlotColumn> = Vec::new();
        for &f in &frames {
            for (_, slot) in kb.visible_slots(f) {
                if !slot.params.is_empty() || columns.iter().any(|c| c.name == slot.name) {
                    continue;
                }
                let (kind, data) = match &slot.range {
                    Range::Enum(values) if !slot.multivalued && values.len() <= MAX_CODES => {
                        (Kind::Codes(values.to_vec()), Data::Native(Column::Codes(Vec::new())))
                    }
                    r if r.is_numeric() && !slot.multivalued => {
                        (Kind::Numbers, Data::Native(Column::Numbers(Vec::new())))
                    }
                    _ => (Kind::Values, Data::Values(Vec::new())),
                };
                columns.push(SlotColumn { name: slot.name.clone(), kind, data });
            }
        }
        Table { frames, columns, names: Vec::new(), alive: Vec::new(), seq: Vec::new() }
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub fn column(&self, slot: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == slot)
    }

    /// A new row with no values.
    pub fn push(&mut self, name: &str, seq: u64) -> usize {
        for c in &mut self.columns {
            c.push_missing();
        }
        self.names.push(name.to_string());
        self.alive.push(true);
        self.seq.push(seq);
        self.names.len() - 1
    }

    pub fn get(&self, row: usize, slot: &str) -> Option<Value> {
        self.column(slot).and_then(|c| self.columns[c].get(row))
    }

    /// The stated values of a row, in column order.
    pub fn values(&self, row: usize) -> Vec<(String, Value)> {
        self.columns.iter().filter_map(|c| c.get(row).map(|v| (c.name.clone(), v))).collect()
    }
}
