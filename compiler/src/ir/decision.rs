//! The IR's types: a decision's inputs, tests, rules and outputs.

use crate::kb::{self, FrameId, RuleInfo, Value};
use crate::syntax::ast::CmpOp;

/// The code of "no value" in a code column.
pub const MISSING: u8 = u8::MAX;
/// Enumerated ranges up to this size fit a code column.
pub const MAX_CODES: usize = MISSING as usize;

#[derive(Debug, Clone, PartialEq)]
pub enum ColumnKind {
    /// `u8` codes into these values.
    Code(Vec<String>),
    /// `f64`, NaN for no value.
    Number,
}

/// Where an input column's values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A slot of `this`.
    Slot,
    /// For a relation slot: 1 where parameter `param` is (an instance of) `frame` or a
    /// descendant, else 0.
    IsA { param: usize, frame: FrameId },
    /// 1 where `exists` [`Decision::witnesses`]`[k]` finds an instance, else 0; the same for
    /// every row of a batch, since the witness's test reads only the other instance.
    Exists(usize),
    /// [`Input::slot`] of another instance: the one reached from `this` through the reference
    /// slots `via`, the first read of `this` (`e of r2 of this r1` has `via` `[r1, r2]`). The
    /// caller gathers the column: per row, the value the slot has at the instance reached
    /// (stored, else decided by its rules, else its default), no value where a reference
    /// leads nowhere.
    Of { via: Vec<String> },
}

/// One input column.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The slot read, or a description of the test for other sources.
    pub slot: String,
    pub source: Source,
    pub kind: ColumnKind,
    /// The slot of `this` has rules of its own: where an instance stores no value, the caller
    /// fills the column by deciding that slot first (see [`super::lower_with_dependencies`]).
    /// Never set for [`Source::Of`], whose gatherer decides the other instance's slot.
    pub decided: bool,
    /// The slot's `default`, which a read gives where nothing is stored and no rule decides:
    /// the caller fills it in (a decided slot's own decision already yields its default).
    pub default: Option<Value>,
}

/// A test of one or two columns. Every test is false when a column it reads has no value.
#[derive(Debug, Clone, PartialEq)]
pub enum Test {
    /// `column == code` (or `!=`).
    Code {
        input: usize,
        negated: bool,
        code: u8,
    },
    /// The column's code is one of these.
    CodeIn {
        input: usize,
        codes: Vec<u8>,
    },
    /// The column has a value.
    Present {
        input: usize,
    },
    Number {
        input: usize,
        op: CmpOp,
        value: f64,
    },
    NumberIn {
        input: usize,
        lo: f64,
        hi: f64,
    },
    NumberColumns {
        a: usize,
        op: CmpOp,
        b: usize,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    True,
    False,
    Test(Test),
    Not(Box<Expr>),
    And(Vec<Expr>),
    Or(Vec<Expr>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Index into [`Decision::rules`].
    pub id: usize,
    pub cond: Expr,
    /// The conclusion's code in the output range.
    pub concl: u8,
    pub except: Option<Chain>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub rules: Vec<Rule>,
}

/// One slot's rule set, lowered.
#[derive(Debug, Clone)]
pub struct Decision {
    pub frame: FrameId,
    pub slot: String,
    pub inputs: Vec<Input>,
    /// The slot's range: output codes below its length index it.
    pub outputs: Vec<String>,
    /// Conclusions with variables (`unbury(P)`, `P`) and, for a slot whose range is not
    /// enumerated, every value concluded (`10`, a frame's name): output code
    /// `outputs.len() + j` stands for `terms[j]`.
    pub terms: Vec<TermOutput>,
    /// The `exists` tests whose answers (and first instance found) the rules use.
    pub witnesses: Vec<Witness>,
    /// The default's code, or [`MISSING`].
    pub default: u8,
    pub chain: Chain,
    /// Number, text and cornerstone of every rule, for traces.
    pub rules: Vec<RuleInfo>,
    /// How many leaf tests the rules hold (the cost model's measure of work).
    pub tests: usize,
}

/// A conclusion built when it is given: a term, its functor (a value of the range) and its
/// arguments; or, with no functor, its one argument itself.
#[derive(Debug, Clone, PartialEq)]
pub struct TermOutput {
    pub functor: Option<String>,
    pub args: Vec<TermArg>,
}

impl TermOutput {
    /// Whether it is a constant value: the same for every instance, never naming one found.
    pub fn is_constant(&self) -> bool {
        self.functor.is_none() && self.args.iter().all(|a| matches!(a, TermArg::Value(_)))
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum TermArg {
    /// The instance that witness k found.
    Witness(usize),
    Value(Value),
}

/// `exists F(X) and BODY` where BODY reads only X: the first live instance of F (in creation
/// order) for which `test` decides 1. `test` is itself a decision over F's table.
#[derive(Debug, Clone)]
pub struct Witness {
    pub frame: FrameId,
    pub var: kb::VarId,
    pub test: Box<Decision>,
}

/// The value an output code stands for, given the instance each `exists` found (by name).
pub fn value_of(d: &Decision, code: u8, found: &[Option<&str>]) -> Option<Value> {
    if code == MISSING {
        return None;
    }
    let code = code as usize;
    if let Some(v) = d.outputs.get(code) {
        return Some(Value::Atom(v.clone()));
    }
    let term = d.terms.get(code - d.outputs.len())?;
    let args = term
        .args
        .iter()
        .map(|a| match a {
            TermArg::Value(v) => Some(v.clone()),
            TermArg::Witness(k) => found.get(*k).copied().flatten().map(|name| Value::Ref(name.to_string())),
        })
        .collect::<Option<Vec<_>>>()?;
    match &term.functor {
        Some(functor) => Some(Value::Term(functor.clone(), args)),
        None => args.into_iter().next(),
    }
}
