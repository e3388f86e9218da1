//! Tokens of FrameScript (`docs/language.md`, "Lexical").

use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Keyword {
    Ako,
    With,
    Frame,
    Case,
    If,
    Then,
    Because,
    Except,
    Else,
    This,
    Of,
    And,
    Or,
    Not,
    Exists,
    In,
    True,
    False,
}

/// Facet names are keywords too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FacetWord {
    Range,
    Default,
    IfNeeded,
    Cache,
    IfNew,
    IfAdded,
    IfReplaced,
    IfRemoved,
    Help,
    Multivalued,
}

pub const FACET_WORDS: &[(&str, FacetWord)] = &[
    ("range", FacetWord::Range),
    ("default", FacetWord::Default),
    ("if_needed", FacetWord::IfNeeded),
    ("cache", FacetWord::Cache),
    ("if_new", FacetWord::IfNew),
    ("if_added", FacetWord::IfAdded),
    ("if_replaced", FacetWord::IfReplaced),
    ("if_removed", FacetWord::IfRemoved),
    ("help", FacetWord::Help),
    ("multivalued", FacetWord::Multivalued),
];

pub const KEYWORDS: &[(&str, Keyword)] = &[
    ("ako", Keyword::Ako),
    ("with", Keyword::With),
    ("frame", Keyword::Frame),
    ("case", Keyword::Case),
    ("if", Keyword::If),
    ("then", Keyword::Then),
    ("because", Keyword::Because),
    ("except", Keyword::Except),
    ("else", Keyword::Else),
    ("this", Keyword::This),
    ("of", Keyword::Of),
    ("and", Keyword::And),
    ("or", Keyword::Or),
    ("not", Keyword::Not),
    ("exists", Keyword::Exists),
    ("in", Keyword::In),
    ("true", Keyword::True),
    ("false", Keyword::False),
];

impl Keyword {
    pub fn text(self) -> &'static str {
        KEYWORDS.iter().find(|(_, k)| *k == self).map(|(s, _)| *s).unwrap_or("?")
    }
}

impl FacetWord {
    pub fn text(self) -> &'static str {
        FACET_WORDS.iter().find(|(_, k)| *k == self).map(|(s, _)| *s).unwrap_or("?")
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    DotDot,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Token<'src> {
    /// A name starting with a lower-case letter.
    Atom(&'src str),
    /// A name starting with an upper-case letter or `_`.
    Var(&'src str),
    Num(f64),
    /// The text between the quotes, escapes not yet resolved.
    Str(&'src str),
    Kw(Keyword),
    Facet(FacetWord),
    Op(Op),
    /// One of `( ) [ ] , ; :`
    Ctrl(char),
}

impl fmt::Display for Token<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Atom(s) | Token::Var(s) => write!(f, "`{s}`"),
            Token::Num(n) => write!(f, "`{n}`"),
            Token::Str(s) => write!(f, "\"{s}\""),
            Token::Kw(k) => write!(f, "`{}`", k.text()),
            Token::Facet(k) => write!(f, "`{}`", k.text()),
            Token::Op(op) => f.write_str(match op {
                Op::Eq => "`==`",
                Op::Ne => "`!=`",
                Op::Lt => "`<`",
                Op::Le => "`<=`",
                Op::Gt => "`>`",
                Op::Ge => "`>=`",
                Op::DotDot => "`..`",
            }),
            Token::Ctrl(c) => write!(f, "`{c}`"),
        }
    }
}
