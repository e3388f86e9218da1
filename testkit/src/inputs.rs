//! Random inputs for a decision, as columns for the native back ends and as instances for the
//! interpreter.

use framescript::ir::{ColumnKind, Decision, MISSING};
use framescript::jit::Column;
use framescript::kb::{FrameId, Instance, Value};
use splitmix::SplitMix64;

/// Random input columns for a decision: about 5% of values missing.
pub fn random_columns(d: &Decision, rows: usize, rng: &mut SplitMix64) -> Vec<Column> {
    d.inputs
        .iter()
        .map(|input| match &input.kind {
            ColumnKind::Code(values) => Column::Codes(
                (0..rows)
                    .map(|_| {
                        if rng.below_by_modulo(20) == 0 {
                            MISSING
                        } else {
                            rng.below_by_modulo(values.len() as u64) as u8
                        }
                    })
                    .collect(),
            ),
            ColumnKind::Number => Column::Numbers(
                (0..rows)
                    .map(|_| {
                        if rng.below_by_modulo(20) == 0 {
                            f64::NAN
                        } else {
                            (rng.below_by_modulo(4001) as f64 - 2000.0) / 100.0
                        }
                    })
                    .collect(),
            ),
        })
        .collect()
}

/// The same rows as instances, for the interpreter.
pub fn instances(d: &Decision, columns: &[Column], frame: FrameId, rows: std::ops::Range<usize>) -> Vec<Instance> {
    rows.map(|i| {
        let mut values = Vec::new();
        for (input, column) in d.inputs.iter().zip(columns) {
            match (column, &input.kind) {
                (Column::Codes(c), ColumnKind::Code(names)) if c[i] != MISSING => {
                    values.push((input.slot.clone(), Value::Atom(names[c[i] as usize].clone())))
                }
                (Column::Numbers(c), _) if !c[i].is_nan() => values.push((input.slot.clone(), Value::Number(c[i]))),
                _ => {}
            }
        }
        Instance { name: format!("e{i}"), frames: vec![frame], values, span: Default::default() }
    })
    .collect()
}
