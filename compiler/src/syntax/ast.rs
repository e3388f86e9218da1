//! The syntax tree of a FrameScript file, as written, with spans. Names are not resolved here;
//! the checker does that. Every list is a `Vec` (else chains, conjunctions) so that long chains
//! do not make deep trees. The tree is also the JSON form of a knowledge base (serde): spans
//! are left out of it, and a name is its text.

use crate::span::Span;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A name as written: an atom (`human`) or a variable (`P`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

impl Name {
    pub fn new(text: impl Into<String>, span: Span) -> Name {
        Name { text: text.into(), span }
    }
}

impl Serialize for Name {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Name, D::Error> {
        Ok(Name::new(String::deserialize(d)?, Span::default()))
    }
}

impl std::fmt::Display for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// A whole file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Program {
    pub items: Vec<Item>,
    /// Comments after the last item.
    pub trailing_comments: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Item {
    Frame(FrameDecl),
    Instance(InstanceDecl),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Frame(f) => f.span,
            Item::Instance(i) => i.span,
        }
    }
}

/// `NAME ako PARENT, ... with SLOT...`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameDecl {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    pub name: Name,
    pub parents: Vec<Name>,
    pub slots: Vec<SlotDecl>,
    #[serde(skip)]
    pub span: Span,
}

/// `SLOT:` or `SLOT(X: frame, ...):` followed by facets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotDecl {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    pub name: Name,
    pub params: Vec<Param>,
    pub facets: Vec<Facet>,
    #[serde(skip)]
    pub span: Span,
}

/// A parameter of a relation slot: `GoalA: goal`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub var: Name,
    pub frame: Name,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Facet {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    pub kind: FacetKind,
    /// The facet keyword.
    #[serde(skip)]
    pub keyword: Span,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DaemonKind {
    IfNew,
    IfAdded,
    IfReplaced,
    IfRemoved,
}

impl DaemonKind {
    pub fn keyword(self) -> &'static str {
        match self {
            DaemonKind::IfNew => "if_new",
            DaemonKind::IfAdded => "if_added",
            DaemonKind::IfReplaced => "if_replaced",
            DaemonKind::IfRemoved => "if_removed",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FacetKind {
    Range(RangeSpec),
    Default(Term),
    IfNeeded(Chain),
    Cache(bool),
    Multivalued(bool),
    Daemon(DaemonKind, Term),
    Help(String),
    /// A word in facet position that is no facet; the checker reports it.
    Unknown(Name),
    /// A facet whose payload did not parse; the parser has reported it.
    Error,
}

impl FacetKind {
    pub fn keyword(&self) -> &str {
        match self {
            FacetKind::Range(_) => "range",
            FacetKind::Default(_) => "default",
            FacetKind::IfNeeded(_) => "if_needed",
            FacetKind::Cache(_) => "cache",
            FacetKind::Multivalued(_) => "multivalued",
            FacetKind::Daemon(k, _) => k.keyword(),
            FacetKind::Help(_) => "help",
            FacetKind::Unknown(n) => &n.text,
            FacetKind::Error => "?",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RangeSpec {
    /// `[v1, v2, ...]`
    Enum(Vec<Name>, #[serde(skip)] Span),
    /// `number`
    Number(#[serde(skip)] Span),
    /// `integer`
    Integer(#[serde(skip)] Span),
    /// `LO .. HI`, inclusive
    Interval { lo: f64, hi: f64, span: Span },
    /// A reference to an instance of a generic frame.
    Frame(Name),
}

impl RangeSpec {
    pub fn span(&self) -> Span {
        match self {
            RangeSpec::Enum(_, s) | RangeSpec::Number(s) | RangeSpec::Integer(s) => *s,
            RangeSpec::Interval { span, .. } => *span,
            RangeSpec::Frame(n) => n.span,
        }
    }
}

/// A chain of rules joined by `else`: the first rule is tried, then the next, and so on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    pub rules: Vec<Rule>,
}

/// `if COND then CONCL because TERM except CHAIN`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    pub cond: Cond,
    pub concl: Term,
    pub because: Option<Term>,
    pub except: Option<Chain>,
    /// From the `if` (or the conclusion of a short `else CONCL`) to the end of `because`.
    #[serde(skip)]
    pub span: Span,
    /// A placeholder for a rule that did not parse; the parser has reported it.
    pub broken: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CmpOp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl CmpOp {
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }

    /// The operator that means the same with its operands swapped.
    pub fn flipped(self) -> CmpOp {
        match self {
            CmpOp::Lt => CmpOp::Gt,
            CmpOp::Le => CmpOp::Ge,
            CmpOp::Gt => CmpOp::Lt,
            CmpOp::Ge => CmpOp::Le,
            other => other,
        }
    }

    pub fn is_ordering(self) -> bool {
        !matches!(self, CmpOp::Eq | CmpOp::Ne)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Cond {
    True(#[serde(skip)] Span),
    False(#[serde(skip)] Span),
    /// Two or more conditions that must all hold.
    And(Vec<Cond>),
    /// Two or more conditions of which one must hold.
    Or(Vec<Cond>),
    Not(Box<Cond>, #[serde(skip)] Span),
    Cmp {
        lhs: Operand,
        op: CmpOp,
        rhs: Operand,
        #[serde(skip)]
        span: Span,
    },
    In {
        operand: Operand,
        set: InSet,
        #[serde(skip)]
        span: Span,
    },
    /// `exists F(X) and BODY`: the first live instance X of F, in creation order, for which
    /// BODY holds. BODY reaches to the end of the enclosing conjunction.
    Exists {
        frame: Name,
        var: Name,
        body: Option<Box<Cond>>,
        #[serde(skip)]
        span: Span,
    },
    /// `F(X)` (X is an instance of frame F) or `V(X)` (X's slot whose range holds V has value V).
    Test {
        functor: Name,
        arg: Name,
        #[serde(skip)]
        span: Span,
    },
}

impl Cond {
    pub fn span(&self) -> Span {
        match self {
            Cond::True(s) | Cond::False(s) | Cond::Not(_, s) => *s,
            Cond::And(cs) | Cond::Or(cs) => {
                cs.first().map(Cond::span).unwrap_or_default().to(cs.last().map(Cond::span).unwrap_or_default())
            }
            Cond::Cmp { span, .. } | Cond::In { span, .. } | Cond::Exists { span, .. } | Cond::Test { span, .. } => {
                *span
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum InSet {
    List(Vec<Term>),
    Interval { lo: f64, hi: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Operand {
    /// `this SLOT`
    This(Name, #[serde(skip)] Span),
    /// `SLOT of OPERAND`
    Of(Name, Box<Operand>, #[serde(skip)] Span),
    /// `SLOT(X)`
    SlotOf(Name, Name, #[serde(skip)] Span),
    Var(Name),
    Atom(Name),
    Number(f64, #[serde(skip)] Span),
}

impl Operand {
    pub fn span(&self) -> Span {
        match self {
            Operand::This(_, s) | Operand::Of(_, _, s) | Operand::SlotOf(_, _, s) | Operand::Number(_, s) => *s,
            Operand::Var(n) | Operand::Atom(n) => n.span,
        }
    }
}

/// A ground or non-ground term: conclusions, `because` reasons, daemon actions, values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Term {
    Atom(Name),
    Var(Name),
    Number(f64, #[serde(skip)] Span),
    Str(String, #[serde(skip)] Span),
    Compound { functor: Name, args: Vec<Term>, span: Span },
    List(Vec<Term>, #[serde(skip)] Span),
}

impl Term {
    pub fn span(&self) -> Span {
        match self {
            Term::Atom(n) | Term::Var(n) => n.span,
            Term::Number(_, s) | Term::Str(_, s) | Term::List(_, s) => *s,
            Term::Compound { span, .. } => *span,
        }
    }

    /// The atom or functor naming this term, if it has one.
    pub fn functor(&self) -> Option<&Name> {
        match self {
            Term::Atom(n) => Some(n),
            Term::Compound { functor, .. } => Some(functor),
            _ => None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InstanceKind {
    /// `frame(...)`: a live instance.
    Frame,
    /// `case(...)`: a cornerstone case.
    Case,
}

/// `frame(ID, [PARENTS], [SLOT: VALUE, ...])` or `case(...)` of the same shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstanceDecl {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    pub kind: InstanceKind,
    pub id: Name,
    pub parents: Vec<Name>,
    pub values: Vec<(Name, Term)>,
    #[serde(skip)]
    pub span: Span,
}
