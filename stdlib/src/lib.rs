//! The FrameScript standard library: the root frame and the built-in functions that daemons
//! may call, with their signatures. Domain frames belong to their domains, not here.

/// The root generic frame. Every generic frame descends from it; it declares no slots.
pub const ROOT_FRAME: &str = "object";

/// How many arguments a built-in takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arity {
    Exactly(usize),
    Between(usize, usize),
    AtLeast(usize),
}

impl Arity {
    pub fn accepts(self, n: usize) -> bool {
        match self {
            Arity::Exactly(k) => n == k,
            Arity::Between(lo, hi) => (lo..=hi).contains(&n),
            Arity::AtLeast(k) => n >= k,
        }
    }
}

impl std::fmt::Display for Arity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Arity::Exactly(1) => write!(f, "1 argument"),
            Arity::Exactly(k) => write!(f, "{k} arguments"),
            Arity::Between(lo, hi) => write!(f, "{lo} to {hi} arguments"),
            Arity::AtLeast(k) => write!(f, "at least {k} arguments"),
        }
    }
}

/// A built-in function that a daemon (`if_new`, `if_added`, `if_replaced`, `if_removed`) may call.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    pub name: &'static str,
    pub arity: Arity,
    pub signature: &'static str,
    pub doc: &'static str,
}

/// Every built-in, in the order the language reference lists them.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "rdr_frame",
        arity: Arity::Between(0, 1),
        signature: "rdr_frame([SLOT, ...])",
        doc: "start knowledge acquisition when a decided value is replaced, offering only the listed slots as differences (all slots when the list is empty or absent)",
    },
    Builtin {
        name: "print",
        arity: Arity::AtLeast(1),
        signature: "print(TERM, ...)",
        doc: "print the terms, for tracing daemons",
    },
    Builtin {
        name: "new",
        arity: Arity::Between(1, 2),
        signature: "new(FRAME, [SLOT: VALUE, ...])",
        doc: "create an instance of a generic frame",
    },
    Builtin {
        name: "put",
        arity: Arity::Between(2, 3),
        signature: "put([INSTANCE,] SLOT, VALUE)",
        doc: "add a value to a slot",
    },
    Builtin {
        name: "replace",
        arity: Arity::Between(2, 3),
        signature: "replace([INSTANCE,] SLOT, VALUE)",
        doc: "replace the value of a slot",
    },
    Builtin {
        name: "remove",
        arity: Arity::Between(1, 3),
        signature: "remove([INSTANCE,] SLOT[, VALUE])",
        doc: "remove a slot's value",
    },
    Builtin {
        name: "instances",
        arity: Arity::Exactly(1),
        signature: "instances(FRAME)",
        doc: "the live instances of a generic frame, in creation order",
    },
];

/// Looks a built-in up by name.
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}
