//! The checked knowledge base: generic frames with resolved inheritance and typed slots, rules
//! with every name resolved, instances and cornerstone cases. The checker builds it; the
//! interpreter (and later back ends) read it.

use crate::span::Span;
use crate::syntax::ast::CmpOp;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;

pub type FrameId = usize;
pub type InstanceId = usize;
/// A variable of one rule set (`P`, `GoalA`), numbered per slot.
pub type VarId = usize;

/// A value a slot can hold or a rule can conclude.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    Atom(String),
    Number(f64),
    /// A reference to a live instance (by its name).
    Ref(String),
    /// A generic frame given where a frame is expected (a parameter such as `GoalA`).
    Frame(String),
    /// A compound conclusion such as `unbury(human_1)`.
    Term(String, Vec<Value>),
    List(Vec<Value>),
    Str(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Atom(s) | Value::Ref(s) | Value::Frame(s) => f.write_str(s),
            Value::Number(n) => write!(f, "{n}"),
            Value::Str(s) => write!(f, "{s:?}"),
            Value::Term(functor, args) => {
                write!(f, "{functor}(")?;
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str(")")
            }
            Value::List(items) => {
                f.write_str("[")?;
                for (i, a) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str("]")
            }
        }
    }
}

/// What a slot may hold.
#[derive(Debug, Clone, PartialEq)]
pub enum Range {
    /// No `range` facet: anything.
    Any,
    /// Shared: the checker hands ranges to every condition that reads the slot.
    Enum(std::sync::Arc<Vec<String>>),
    Number,
    Integer,
    Interval(f64, f64),
    Frame(FrameId),
}

impl Range {
    pub fn is_numeric(&self) -> bool {
        matches!(self, Range::Number | Range::Integer | Range::Interval(..))
    }

    /// Whether a value lies in the range: what a put, a correction and an input must respect.
    /// A compound term lies in an enumerated range when its functor does.
    pub fn admits(&self, kb: &KnowledgeBase, v: &Value) -> bool {
        match (self, v) {
            (Range::Any, _) => true,
            (Range::Enum(vs), Value::Atom(a)) => vs.contains(a),
            (Range::Enum(vs), Value::Term(f, _)) => vs.contains(f),
            (Range::Number, Value::Number(_)) => true,
            (Range::Integer, Value::Number(n)) => n.fract() == 0.0,
            (Range::Interval(lo, hi), Value::Number(n)) => lo <= n && n <= hi,
            (Range::Frame(f), Value::Ref(name)) => kb.instance(name).is_some_and(|i| kb.instance_is_a(i, *f)),
            _ => false,
        }
    }

    /// The range as a refusal names it: `[a, b]`, `number`, `integer`, `0 .. 10`, a frame's
    /// name, and `anything` for no range.
    pub fn text(&self, kb: &KnowledgeBase) -> String {
        match self {
            Range::Any => "anything".into(),
            Range::Enum(v) => format!("[{}]", v.join(", ")),
            Range::Number => "number".into(),
            Range::Integer => "integer".into(),
            Range::Interval(lo, hi) => format!("{lo} .. {hi}"),
            Range::Frame(f) => kb.frames[*f].name.clone(),
        }
    }

    /// The range as what a value must be, in a sentence, around [`Range::text`]: `one of
    /// [a, b]`, `a number`, `a number in 0 .. 10`, `an instance of `f``, and `untyped` for
    /// no range.
    pub fn phrase(&self, kb: &KnowledgeBase) -> String {
        let text = self.text(kb);
        match self {
            Range::Any => "untyped".into(),
            Range::Enum(_) => format!("one of {text}"),
            Range::Number => format!("a {text}"),
            Range::Integer => format!("an {text}"),
            Range::Interval(..) => format!("a number in {text}"),
            Range::Frame(_) => format!("an instance of `{text}`"),
        }
    }
}

#[derive(Debug, Clone)]
pub struct Slot {
    pub name: String,
    pub params: Vec<(String, FrameId)>,
    pub range: Range,
    pub default: Option<Value>,
    pub rule: Option<RuleSet>,
    pub cache: bool,
    pub multivalued: bool,
    pub help: Option<String>,
    /// The slots `rdr_frame` offers as differences; `None` when all are offered.
    pub rdr_slots: Option<Vec<String>>,
    /// The `if_new`, `if_added`, `if_replaced` and `if_removed` actions, as written (the
    /// checker has checked each calls a built-in with the right number of arguments).
    pub daemons: Vec<(crate::syntax::ast::DaemonKind, crate::syntax::ast::Term)>,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub struct Frame {
    pub name: String,
    pub parents: Vec<FrameId>,
    /// Slots declared by this frame itself.
    pub slots: Vec<Slot>,
    /// This frame and its ancestors, depth first, left to right, each once.
    pub ancestry: Vec<FrameId>,
    pub span: Span,
}

/// The `if_needed` RDR of one slot, resolved.
#[derive(Debug, Clone)]
pub struct RuleSet {
    pub chain: Chain,
    /// How many variables the rules use; they are numbered `0..vars`.
    pub vars: usize,
    /// Every rule, in pre-order (the order of the source), for traces.
    pub rules: Vec<RuleInfo>,
    /// The slots the rules read: what a decision depends on.
    pub reads: Vec<DeclaredSlot>,
}

/// A slot named by the frame that declares it.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct DeclaredSlot {
    pub frame: FrameId,
    pub slot: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct RuleInfo {
    /// 1-based number in source order within the slot.
    pub number: usize,
    /// The rule as the formatter prints it (`if ... then ... because ...`).
    pub text: String,
    #[serde(skip)]
    pub span: Span,
    /// The cornerstone case named by `because`, if it names one (an atom).
    pub cornerstone: Option<String>,
}

#[derive(Debug, Clone)]
pub struct Chain {
    pub rules: Vec<Rule>,
}

#[derive(Debug, Clone)]
pub struct Rule {
    /// Index into [`RuleSet::rules`].
    pub id: usize,
    pub cond: Cond,
    pub concl: Concl,
    pub except: Option<Chain>,
}

/// A conclusion: a constant, or a term over variables bound by the condition.
#[derive(Debug, Clone)]
pub enum Concl {
    Value(Value),
    Var(VarId),
    Term(String, Vec<Concl>),
}

#[derive(Debug, Clone)]
pub enum Cond {
    True,
    False,
    And(Vec<Cond>),
    Or(Vec<Cond>),
    Not(Box<Cond>),
    Cmp(Operand, CmpOp, Operand),
    /// The operand's value is one of these.
    InList(Operand, Vec<Value>),
    /// The operand is a number in `lo..=hi`.
    InInterval(Operand, f64, f64),
    /// Binds the variable to the first live instance of the frame (in creation order) for
    /// which the body holds.
    Exists(FrameId, VarId, Option<Box<Cond>>),
    /// The variable's value is an instance of the frame, or the frame itself or a descendant.
    IsA(VarId, FrameId),
}

#[derive(Debug, Clone)]
pub enum Operand {
    /// `this SLOT`
    This(String),
    /// A slot of the instance that the inner operand refers to.
    SlotOf(Box<Operand>, String),
    Var(VarId),
    Const(Value),
}

/// A live instance or a cornerstone case, with the values stated for it.
#[derive(Debug, Clone)]
pub struct Instance {
    pub name: String,
    pub frames: Vec<FrameId>,
    pub values: Vec<(String, Value)>,
    pub span: Span,
}

impl Instance {
    pub fn value(&self, slot: &str) -> Option<&Value> {
        self.values.iter().find(|(s, _)| s == slot).map(|(_, v)| v)
    }
}

#[derive(Debug, Clone, Default)]
pub struct KnowledgeBase {
    /// Frames, names and cases are shared too: a knowledge base seen in another world is a
    /// few reference counts, not a copy (a trainer's correction makes two).
    pub frames: std::sync::Arc<Vec<Frame>>,
    pub frame_ids: std::sync::Arc<HashMap<String, FrameId>>,
    /// `frame(...)` instances in creation order; shared, so that the same rules can be seen
    /// in another world, or the same world with other rules, without copying it.
    pub instances: std::sync::Arc<Vec<Instance>>,
    pub instance_ids: std::sync::Arc<HashMap<String, InstanceId>>,
    /// `case(...)` cornerstone cases, by name.
    pub cases: std::sync::Arc<Vec<Instance>>,
}

impl KnowledgeBase {
    pub fn frame(&self, name: &str) -> Option<FrameId> {
        self.frame_ids.get(name).copied()
    }

    /// The declaration of a slot visible from a frame: the first ancestor that declares it.
    pub fn slot(&self, frame: FrameId, name: &str) -> Option<(FrameId, &Slot)> {
        self.frames[frame]
            .ancestry
            .iter()
            .find_map(|&f| self.frames[f].slots.iter().find(|s| s.name == name).map(|s| (f, s)))
    }

    /// Every slot visible from a frame, each name once, nearest declaration first.
    pub fn visible_slots(&self, frame: FrameId) -> Vec<(FrameId, &Slot)> {
        let mut seen = Vec::new();
        let mut out = Vec::new();
        for &f in &self.frames[frame].ancestry {
            for s in &self.frames[f].slots {
                if !seen.contains(&s.name.as_str()) {
                    seen.push(s.name.as_str());
                    out.push((f, s));
                }
            }
        }
        out
    }

    pub fn is_a(&self, frame: FrameId, ancestor: FrameId) -> bool {
        self.frames[frame].ancestry.contains(&ancestor)
    }

    /// A slot visible from any of an instance's frames.
    pub fn instance_slot(&self, instance: &Instance, name: &str) -> Option<(FrameId, &Slot)> {
        instance.frames.iter().find_map(|&f| self.slot(f, name))
    }

    pub fn instance(&self, name: &str) -> Option<&Instance> {
        self.instance_ids.get(name).map(|&i| &self.instances[i])
    }

    pub fn case(&self, name: &str) -> Option<&Instance> {
        self.cases.iter().find(|c| c.name == name)
    }

    pub fn instance_is_a(&self, instance: &Instance, frame: FrameId) -> bool {
        instance.frames.iter().any(|&f| self.is_a(f, frame))
    }
}

impl Value {
    fn text(&self) -> Option<&str> {
        match self {
            Value::Atom(s) | Value::Ref(s) | Value::Frame(s) => Some(s),
            _ => None,
        }
    }

    /// The comparison every back end uses: names by their text, numbers numerically, other
    /// values by equality; an ordering between non-numbers is false.
    ///
    /// A set of values (a multivalued slot) compares value by value: `==` holds when one of
    /// them is equal, `!=` when none is (and there is one), and every other comparison when it
    /// holds for one of them. An empty set is no value: every comparison is false.
    pub fn compare(&self, op: CmpOp, other: &Value) -> bool {
        match (self, other) {
            (Value::List(xs), _) if op == CmpOp::Ne => {
                let empty = matches!(other, Value::List(ys) if ys.is_empty());
                return !xs.is_empty() && !empty && !self.compare(CmpOp::Eq, other);
            }
            (Value::List(xs), _) => return xs.iter().any(|x| x.compare(op, other)),
            (_, Value::List(_)) => return other.compare(op.flipped(), self),
            _ => {}
        }
        if let (Value::Number(a), Value::Number(b)) = (self, other) {
            return match op {
                CmpOp::Eq => a == b,
                CmpOp::Ne => a != b,
                CmpOp::Lt => a < b,
                CmpOp::Le => a <= b,
                CmpOp::Gt => a > b,
                CmpOp::Ge => a >= b,
            };
        }
        let equal = match (self.text(), other.text()) {
            (Some(a), Some(b)) => a == b,
            _ => self == other,
        };
        match op {
            CmpOp::Eq => equal,
            CmpOp::Ne => !equal,
            _ => false,
        }
    }
}

#[cfg(test)]
mod set_comparison_tests {
    use super::*;

    #[test]
    fn a_set_compares_value_by_value() {
        let atom = |a: &str| Value::Atom(a.into());
        let set = |xs: &[&str]| Value::List(xs.iter().map(|x| atom(x)).collect());
        let injuries = set(&["burn", "fracture"]);
        assert!(injuries.compare(CmpOp::Eq, &atom("burn")));
        assert!(!injuries.compare(CmpOp::Eq, &atom("cut")));
        assert!(!injuries.compare(CmpOp::Ne, &atom("burn")), "`!=` is: none is equal");
        assert!(injuries.compare(CmpOp::Ne, &atom("cut")));
        assert!(atom("burn").compare(CmpOp::Eq, &injuries), "either side");
        assert!(injuries.compare(CmpOp::Eq, &set(&["cut", "fracture"])), "two sets share a value");
        assert!(!injuries.compare(CmpOp::Ne, &set(&["cut", "fracture"])));
        for op in [CmpOp::Eq, CmpOp::Ne, CmpOp::Lt] {
            assert!(!set(&[]).compare(op, &atom("burn")), "an empty set is no value ({op:?})");
            assert!(!injuries.compare(op, &set(&[])), "an empty set is no value ({op:?})");
        }
        let marks = Value::List(vec![Value::Number(1.0), Value::Number(4.0)]);
        assert!(marks.compare(CmpOp::Gt, &Value::Number(3.0)));
        assert!(Value::Number(3.0).compare(CmpOp::Lt, &marks), "flipped");
        assert!(!marks.compare(CmpOp::Gt, &Value::Number(4.0)));
    }
}
