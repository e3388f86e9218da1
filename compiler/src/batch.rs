//! Deciding a slot for a batch of instances with native code: the slot's decision and, first,
//! the decisions of the slots it reads that rules decide (in dependency order), each over
//! columns built from the values the instances state. A stated value always wins over a
//! decided one, as in the interpreter.

use crate::ir::{self, ColumnKind, Decision, Unsupported, MISSING};
use crate::jit::{Column, JitError, RuleSetVersion};
use crate::kb::{FrameId, KnowledgeBase, Value};

/// A slot's decision with the decisions it depends on, compiled.
pub struct Plan {
    version: RuleSetVersion,
}

#[derive(Debug)]
pub enum PlanError {
    Unsupported(Unsupported),
    Jit(JitError),
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanError::Unsupported(u) => write!(f, "no native form yet: {u}"),
            PlanError::Jit(e) => e.fmt(f),
        }
    }
}

/// Lowers `slot` and every rule-decided slot it reads, dependencies first.
pub fn lower_with_dependencies(
    kb: &KnowledgeBase,
    frame: FrameId,
    slot: &str,
) -> Result<Vec<Decision>, Unsupported> {
    let mut done: Vec<Decision> = Vec::new();
    // Iterative post-order: (slot, whether its dependencies are already queued).
    let mut stack = vec![(slot.to_string(), false)];
    while let Some((s, expanded)) = stack.pop() {
        if done.iter().any(|d| d.slot == s) {
            continue;
        }
        let d = ir::lower(kb, frame, &s)?;
        if expanded {
            done.push(d);
            continue;
        }
        stack.push((s, true));
        for input in d.inputs.iter().filter(|i| i.decided) {
            if !done.iter().any(|x| x.slot == input.slot) {
                stack.push((input.slot.clone(), false));
            }
        }
    }
    Ok(done)
}

impl Plan {
    pub fn new(
        kb: &KnowledgeBase,
        frame: FrameId,
        slot: &str,
        form: Option<crate::jit::Form>,
    ) -> Result<Plan, PlanError> {
        let decisions = lower_with_dependencies(kb, frame, slot).map_err(PlanError::Unsupported)?;
        let version = RuleSetVersion::compile(decisions, form).map_err(PlanError::Jit)?;
        Ok(Plan { version })
    }

    pub fn version(&self) -> &RuleSetVersion {
        &self.version
    }

    /// Decides the last slot of the plan for every row; `rows[i]` holds instance i's stated
    /// values. Gives each row's value (`None` for no value).
    pub fn decide(&self, rows: &[Vec<(String, Value)>]) -> Result<Vec<Option<Value>>, JitError> {
        let n = rows.len();
        // Decided slots' codes, by slot, once computed.
        let mut decided: Vec<(String, Vec<u8>)> = Vec::new();
        let functions = self.version.functions();
        for f in functions {
            let columns: Vec<Column> = f
                .decision
                .inputs
                .iter()
                .map(|input| {
                    let from_rules = decided
                        .iter()
                        .find(|(s, _)| *s == input.slot)
                        .map(|(_, c)| c);
                    column(rows, &input.slot, &input.kind, from_rules)
                })
                .collect();
            let refs: Vec<&Column> = columns.iter().collect();
            let mut out = vec![MISSING; n];
            f.decide_batch(&refs, n, &mut out)?;
            decided.push((f.decision.slot.clone(), out));
        }
        let last = functions
            .last()
            .expect("a plan decides at least its own slot");
        let (slot, codes) = decided.pop().expect("decided above");
        Ok(rows
            .iter()
            .zip(codes)
            .map(|(row, code)| match stated(row, &slot) {
                Some(v) => Some(v.clone()),
                None => last.value_of(code).map(|s| Value::Atom(s.to_string())),
            })
            .collect())
    }
}

impl Plan {
    /// The input columns of one decision built from stated values alone.
    pub fn columns_for(&self, decision: &Decision, rows: &[Vec<(String, Value)>]) -> Vec<Column> {
        decision
            .inputs
            .iter()
            .map(|i| column(rows, &i.slot, &i.kind, None))
            .collect()
    }
}

fn stated<'r>(row: &'r [(String, Value)], slot: &str) -> Option<&'r Value> {
    row.iter().find(|(s, _)| s == slot).map(|(_, v)| v)
}

/// One input column: stated values, else the decided codes where rules decide the slot.
fn column(
    rows: &[Vec<(String, Value)>],
    slot: &str,
    kind: &ColumnKind,
    from_rules: Option<&Vec<u8>>,
) -> Column {
    match kind {
        ColumnKind::Code(values) => Column::Codes(
            rows.iter()
                .enumerate()
                .map(|(i, row)| match stated(row, slot) {
                    Some(Value::Atom(a)) => values
                        .iter()
                        .position(|v| v == a)
                        .map_or(MISSING, |p| p as u8),
                    Some(_) => MISSING,
                    None => from_rules.map_or(MISSING, |c| c[i]),
                })
                .collect(),
        ),
        ColumnKind::Number => Column::Numbers(
            rows.iter()
                .map(|row| match stated(row, slot) {
                    Some(Value::Number(x)) => *x,
                    _ => f64::NAN,
                })
                .collect(),
        ),
    }
}
