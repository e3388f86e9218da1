//! Deciding a slot for a batch of instances with native code: the slot's decision and, first,
//! the decisions of the slots it reads that rules decide (in dependency order), each over
//! columns built from the values the instances state. A stated value always wins over a
//! decided one, as in the interpreter. The `exists` tests of a decision are decided over the
//! other frame's live instances once per batch, by their own compiled tests.

use crate::interp::Interpreter;
use crate::ir::{
    self, lower_with_dependencies, value_of, with_witness_tests, witness_name, ColumnKind, Decision, Source,
    Unsupported, MISSING,
};
use crate::jit::{Column, Compiled, JitError, Options, RuleSetVersion};
use crate::kb::{FrameId, Instance, KnowledgeBase, Value};

/// A slot's decision with the decisions it depends on, compiled.
pub struct Plan {
    version: RuleSetVersion,
    /// The slots decided, dependencies first; the last is the plan's own slot.
    order: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("no native form yet: {0}")]
    Unsupported(Unsupported),
    #[error(transparent)]
    Jit(JitError),
}

/// One instance to decide: the values it states and the arguments of a relation slot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    pub values: Vec<(String, Value)>,
    pub args: Vec<Value>,
}

impl Plan {
    pub fn new(kb: &KnowledgeBase, frame: FrameId, slot: &str, options: Options) -> Result<Plan, PlanError> {
        let decisions = lower_with_dependencies(kb, frame, slot).map_err(PlanError::Unsupported)?;
        let order: Vec<String> = decisions.iter().map(|d| d.slot.clone()).collect();
        let all: Vec<Decision> = decisions.into_iter().flat_map(with_witness_tests).collect();
        let version = RuleSetVersion::compile(all, options).map_err(PlanError::Jit)?;
        Ok(Plan { version, order })
    }

    pub fn version(&self) -> &RuleSetVersion {
        &self.version
    }

    fn function(&self, slot: &str) -> &Compiled {
        self.version.function(slot).expect("the plan compiled every slot it names")
    }

    /// Decides the plan's slot for every row (`None` for no value). `kb` holds the live
    /// instances that `exists` looks at.
    pub fn decide(&self, kb: &KnowledgeBase, rows: &[Row]) -> Result<Vec<Option<Value>>, JitError> {
        let n = rows.len();
        let mut decided: Vec<(String, Decided)> = Vec::new();
        let mut last = Vec::new();
        for slot in &self.order {
            let f = self.function(slot);
            let d = &f.decision;
            let found = self.witnesses(kb, d)?;
            let found_names: Vec<Option<&str>> = found.iter().map(|i| i.map(|i| i.name.as_str())).collect();
            let columns: Vec<Column> = d
                .inputs
                .iter()
                .map(|input| match &input.source {
                    Source::Slot | Source::Of { .. } => {
                        let from_rules = decided.iter().find(|(s, _)| *s == input.slot).map(|(_, c)| c);
                        slot_column(kb, rows, input, from_rules)
                    }
                    Source::IsA { param, frame } => Column::Codes(
                        rows.iter()
                            .map(|r| u8::from(r.args.get(*param).is_some_and(|a| is_a(kb, a, *frame))))
                            .collect(),
                    ),
                    Source::Exists(k) => Column::Codes(vec![u8::from(found[*k].is_some()); n]),
                })
                .collect();
            let refs: Vec<&Column> = columns.iter().collect();
            let mut out = vec![MISSING; n];
            f.decide_batch(&refs, n, &mut out)?;
            // A stated value wins over the decided one, for the slots that read this one too.
            for (code, row) in out.iter_mut().zip(rows) {
                if let Some(Value::Atom(a)) = stated(&row.values, slot) {
                    *code = d.outputs.iter().position(|v| v == a).map_or(MISSING, |p| p as u8);
                }
            }
            last = rows
                .iter()
                .zip(&out)
                .map(|(row, &code)| match stated(&row.values, slot) {
                    Some(v) => Some(v.clone()),
                    None => value_of(d, code, &found_names),
                })
                .collect();
            decided.push((slot.clone(), Decided { codes: out, decision: d }));
        }
        Ok(last)
    }

    /// The instance each `exists` of a decision finds, in creation order.
    fn witnesses<'k>(&self, kb: &'k KnowledgeBase, d: &Decision) -> Result<Vec<Option<&'k Instance>>, JitError> {
        let interp = Interpreter::new(kb);
        let mut found = Vec::new();
        for (k, w) in d.witnesses.iter().enumerate() {
            let test = self.function(&witness_name(&d.slot, k));
            let candidates: Vec<&Instance> = kb.instances.iter().filter(|i| kb.instance_is_a(i, w.frame)).collect();
            let rows: Vec<Row> = candidates
                .iter()
                .map(|i| Row {
                    values: test
                        .decision
                        .inputs
                        .iter()
                        .filter_map(|input| interp.value(i, &input.slot).map(|v| (input.slot.clone(), v)))
                        .collect(),
                    args: Vec::new(),
                })
                .collect();
            let columns: Vec<Column> = test.decision.inputs.iter().map(|input| column(&rows, input, None)).collect();
            let refs: Vec<&Column> = columns.iter().collect();
            let mut out = vec![0u8; rows.len()];
            test.decide_batch(&refs, rows.len(), &mut out)?;
            found.push(out.iter().position(|&c| c == 1).map(|i| candidates[i]));
        }
        Ok(found)
    }

    /// The input columns of one decision built from stated values alone (and, for a slot of
    /// another instance, from what `kb`'s instances hold).
    pub fn columns_for(&self, kb: &KnowledgeBase, decision: &Decision, rows: &[Row]) -> Vec<Column> {
        decision.inputs.iter().map(|i| slot_column(kb, rows, i, None)).collect()
    }
}

fn is_a(kb: &KnowledgeBase, v: &Value, frame: FrameId) -> bool {
    match v {
        Value::Ref(name) => kb.instance(name).is_some_and(|i| kb.instance_is_a(i, frame)),
        Value::Frame(name) => kb.frame(name).is_some_and(|f| kb.is_a(f, frame)),
        _ => false,
    }
}

/// The column of an input read from a slot: of `this` (stated, else decided, else the
/// default), or of the instance its references reach.
fn slot_column(kb: &KnowledgeBase, rows: &[Row], input: &ir::Input, from_rules: Option<&Decided>) -> Column {
    match &input.source {
        Source::Of { via } => {
            let reached: Vec<Row> = rows
                .iter()
                .map(|row| Row { values: reached(kb, row, via, &input.slot).into_iter().collect(), args: Vec::new() })
                .collect();
            column(&reached, input, None)
        }
        _ => column(rows, input, from_rules),
    }
}

/// The slot of the instance reached from a row through the references `via`, as a stated
/// value of that slot: the first reference is the row's own (stated, else its default), the
/// rest and the slot are read of the instances reached as a condition reads them.
fn reached(kb: &KnowledgeBase, row: &Row, via: &[String], slot: &str) -> Option<(String, Value)> {
    let interp = Interpreter::new(kb);
    let (first, rest) = via.split_first()?;
    let mut at = match stated(&row.values, first) {
        Some(Value::Ref(name)) => kb.instance(name)?,
        _ => return None,
    };
    for r in rest {
        match interp.value(at, r) {
            Some(Value::Ref(name)) => at = kb.instance(&name)?,
            _ => return None,
        }
    }
    interp.value(at, slot).map(|v| (slot.to_string(), v))
}

fn stated<'r>(row: &'r [(String, Value)], slot: &str) -> Option<&'r Value> {
    row.iter().find(|(s, _)| s == slot).map(|(_, v)| v)
}

/// The output codes of a slot decided for every row, with the decision they are codes of.
struct Decided<'d> {
    codes: Vec<u8>,
    decision: &'d Decision,
}

/// One input column: stated values, else the decided values where rules decide the slot, else
/// the slot's default.
fn column(rows: &[Row], input: &ir::Input, from_rules: Option<&Decided>) -> Column {
    let slot = input.slot.as_str();
    match &input.kind {
        ColumnKind::Code(values) => {
            let code = |v: Option<&Value>| match v {
                Some(Value::Atom(a)) => values.iter().position(|v| v == a).map_or(MISSING, |p| p as u8),
                _ => MISSING,
            };
            let default = code(input.default.as_ref());
            Column::Codes(
                rows.iter()
                    .enumerate()
                    .map(|(i, row)| match stated(&row.values, slot) {
                        Some(v) => code(Some(v)),
                        None => from_rules.map_or(default, |d| d.codes[i]),
                    })
                    .collect(),
            )
        }
        ColumnKind::Number => {
            let number = |v: Option<&Value>| match v {
                Some(Value::Number(x)) => *x,
                _ => f64::NAN,
            };
            let default = number(input.default.as_ref());
            Column::Numbers(
                rows.iter()
                    .enumerate()
                    .map(|(i, row)| match (stated(&row.values, slot), from_rules) {
                        (Some(v), _) => number(Some(v)),
                        // A decided number is a constant conclusion (what lowering lets through).
                        (None, Some(d)) => number(value_of(d.decision, d.codes[i], &[]).as_ref()),
                        (None, None) => default,
                    })
                    .collect(),
            )
        }
    }
}
