//! A column of input values: what every back end reads a batch from.

use super::decision::{ColumnKind, Decision};

/// A column of input values for a batch.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Codes of an enumerated slot ([`MISSING`](super::MISSING) for no value).
    Codes(Vec<u8>),
    /// Numbers (NaN for no value).
    Numbers(Vec<f64>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Codes(v) => v.len(),
            Column::Numbers(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(crate) fn fits(&self, kind: &ColumnKind) -> bool {
        matches!((self, kind), (Column::Codes(_), ColumnKind::Code(_)) | (Column::Numbers(_), ColumnKind::Number))
    }
}

impl Decision {
    /// Whether these columns can be decided: one per input, of its kind, with `rows` rows.
    pub fn check_columns(&self, columns: &[&Column], rows: usize) -> Result<(), String> {
        if columns.len() != self.inputs.len() {
            return Err(format!("`{}` reads {} columns, {} given", self.slot, self.inputs.len(), columns.len()));
        }
        for (c, input) in columns.iter().zip(&self.inputs) {
            if !c.fits(&input.kind) || c.len() < rows {
                return Err(format!("column `{}` has the wrong kind or too few rows", input.slot));
            }
        }
        Ok(())
    }
}
