//! The decision IR: one `if_needed` rule set lowered to tests over columns, shared by every
//! native back end. Each input is a column of the frame's table: an enumerated slot as `u8`
//! codes (its range's index, [`MISSING`] for no value), a numeric slot as `f64` (NaN for no
//! value). The output is the conclusion's code in the slot's range, or the default's code, or
//! [`MISSING`].

mod column;
mod decision;
pub(crate) mod eval;
mod lower;

pub use column::Column;
pub use decision::*;
pub use eval::decide_rows;
pub use lower::{
    lower, lower_with_dependencies, reads_other_instances, simplify, with_witness_tests, witness_name, Unsupported,
};
