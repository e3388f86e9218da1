//! The canonical layout (`docs/language.md`, "Rules"): one rule per line, `except` on a new line one level
//! deeper, the rules of a chain at the column of their `except`, each `else` on its own line at
//! its chain's column. Printing and parsing again gives the same tree, for every tree.

use crate::syntax::ast::*;
use crate::syntax::lexer::MAX_NESTING;
use std::fmt::Write;

const INDENT: usize = 4;

/// Formats a whole program canonically.
pub fn format_program(program: &Program) -> String {
    let mut out = String::new();
    let mut previous: Option<&Item> = None;
    for item in &program.items {
        if let Some(prev) = previous {
            if !(compact(prev) && compact(item) && same_kind(prev, item)) {
                out.push('\n');
            }
        }
        match item {
            Item::Frame(f) => frame(&mut out, f),
            Item::Instance(i) => {
                comments(&mut out, &i.comments, 0);
                out.push_str(&instance(i));
                out.push('\n');
            }
        }
        previous = Some(item);
    }
    if !program.trailing_comments.is_empty() {
        if !program.items.is_empty() {
            out.push('\n');
        }
        comments(&mut out, &program.trailing_comments, 0);
    }
    out
}

/// One-line items print without blank lines between them.
fn compact(item: &Item) -> bool {
    match item {
        Item::Frame(f) => f.slots.is_empty(),
        Item::Instance(_) => true,
    }
}

fn same_kind(a: &Item, b: &Item) -> bool {
    matches!((a, b), (Item::Frame(_), Item::Frame(_)) | (Item::Instance(_), Item::Instance(_))) && b.comments_is_empty()
}

impl Item {
    fn comments_is_empty(&self) -> bool {
        match self {
            Item::Frame(f) => f.comments.is_empty(),
            Item::Instance(i) => i.comments.is_empty(),
        }
    }
}

fn comments(out: &mut String, comments: &[String], indent: usize) {
    for c in comments {
        for (i, line) in c.lines().enumerate() {
            if i == 0 {
                let _ = writeln!(out, "{:indent$}{}", "", line.trim());
            } else {
                let _ = writeln!(out, "{line}");
            }
        }
    }
}

fn names(names: &[Name]) -> String {
    names.iter().map(|n| n.text.as_str()).collect::<Vec<_>>().join(", ")
}

fn frame(out: &mut String, f: &FrameDecl) {
    comments(out, &f.comments, 0);
    let _ = write!(out, "{} ako {}", f.name, names(&f.parents));
    if f.slots.is_empty() {
        out.push_str(";\n");
        return;
    }
    out.push_str(" with\n");
    for slot in &f.slots {
        comments(out, &slot.comments, INDENT);
        let _ = write!(out, "{:INDENT$}{}", "", slot.name);
        if !slot.params.is_empty() {
            let params: Vec<String> = slot.params.iter().map(|p| format!("{}: {}", p.var, p.frame)).collect();
            let _ = write!(out, "({})", params.join(", "));
        }
        out.push_str(":\n");
        for facet in &slot.facets {
            comments(out, &facet.comments, 2 * INDENT);
            let _ = write!(out, "{:w$}", "", w = 2 * INDENT);
            match &facet.kind {
                FacetKind::Range(r) => {
                    out.push_str("range ");
                    out.push_str(&range(r));
                }
                FacetKind::Default(t) => {
                    out.push_str("default ");
                    out.push_str(&term(t));
                }
                FacetKind::IfNeeded(chain) => {
                    out.push_str("if_needed\n");
                    format_chain(out, chain, 3 * INDENT);
                    continue;
                }
                FacetKind::Cache(b) => {
                    let _ = write!(out, "cache {b}");
                }
                FacetKind::Multivalued(b) => {
                    let _ = write!(out, "multivalued {b}");
                }
                FacetKind::Daemon(kind, action) => {
                    let _ = write!(out, "{} {}", kind.keyword(), term(action));
                }
                FacetKind::Help(text) => {
                    out.push_str("help ");
                    out.push_str(&string(text));
                }
                FacetKind::Unknown(name) => out.push_str(&name.text),
                FacetKind::Error => out.push('?'),
            }
            out.push('\n');
        }
    }
}

/// Prints a chain whose first rule starts at column `indent`.
pub fn format_chain(out: &mut String, chain: &Chain, indent: usize) {
    for (i, rule) in chain.rules.iter().enumerate() {
        if i > 0 {
            if matches!(rule.cond, Cond::True(_)) {
                // Its comments go above the `else`: they then still come before the rule.
                comments(out, &rule.comments, indent);
            }
            let _ = write!(out, "{:indent$}else", "");
            if matches!(rule.cond, Cond::True(_)) {
                // `else CONCL` is short for `else if true then CONCL`.
                out.push(' ');
                out.push_str(&conclusion(rule));
                out.push('\n');
                comments_then_except(out, rule, indent);
                continue;
            }
            out.push('\n');
        }
        comments(out, &rule.comments, indent);
        let _ = writeln!(out, "{:indent$}if {} then {}", "", condition(&rule.cond), conclusion(rule));
        comments_then_except(out, rule, indent);
    }
}

fn comments_then_except(out: &mut String, rule: &Rule, indent: usize) {
    if let Some(except) = &rule.except {
        let inner = indent + INDENT;
        let _ = writeln!(out, "{:inner$}except", "");
        format_chain(out, except, inner);
    }
}

fn conclusion(rule: &Rule) -> String {
    match &rule.because {
        Some(b) => format!("{} because {}", term(&rule.concl), term(b)),
        None => term(&rule.concl),
    }
}

pub fn range(r: &RangeSpec) -> String {
    match r {
        RangeSpec::Enum(values, _) => format!("[{}]", names(values)),
        RangeSpec::Number(_) => "number".into(),
        RangeSpec::Integer(_) => "integer".into(),
        RangeSpec::Interval { lo, hi, .. } => format!("{} .. {}", number(*lo), number(*hi)),
        RangeSpec::Frame(n) => n.text.clone(),
    }
}

pub fn number(n: f64) -> String {
    format!("{n}")
}

fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

pub fn term(t: &Term) -> String {
    match t {
        Term::Atom(n) | Term::Var(n) => n.text.clone(),
        Term::Number(n, _) => number(*n),
        Term::Str(s, _) => string(s),
        Term::Compound { functor, args, .. } => {
            format!("{}({})", functor, args.iter().map(term).collect::<Vec<_>>().join(", "))
        }
        Term::List(items, _) => format!("[{}]", items.iter().map(term).collect::<Vec<_>>().join(", ")),
    }
}

fn instance(i: &InstanceDecl) -> String {
    let word = match i.kind {
        InstanceKind::Frame => "frame",
        InstanceKind::Case => "case",
    };
    let values: Vec<String> = i.values.iter().map(|(k, v)| format!("{}: {}", k, term(v))).collect();
    format!("{word}({}, [{}], [{}]);", i.id, names(&i.parents), values.join(", "))
}

pub fn operand(o: &Operand) -> String {
    match o {
        Operand::This(slot, _) => format!("this {slot}"),
        Operand::Of(slot, inner, _) => format!("{slot} of {}", operand(inner)),
        Operand::SlotOf(slot, var, _) => format!("{slot}({var})"),
        Operand::Var(n) | Operand::Atom(n) => n.text.clone(),
        Operand::Number(n, _) => number(*n),
    }
}

/// Prints a condition with the parentheses its tree needs and no others.
pub fn condition(c: &Cond) -> String {
    match c {
        Cond::True(_) => "true".into(),
        Cond::False(_) => "false".into(),
        Cond::And(cs) => {
            let last = cs.len().saturating_sub(1);
            cs.iter()
                .enumerate()
                .map(|(i, c)| {
                    let wrap = matches!(c, Cond::And(_) | Cond::Or(_)) || (i < last && ends_in_exists(c));
                    paren(c, wrap)
                })
                .collect::<Vec<_>>()
                .join(" and ")
        }
        Cond::Or(cs) => cs.iter().map(|c| paren(c, matches!(c, Cond::Or(_)))).collect::<Vec<_>>().join(" or "),
        Cond::Not(..) => {
            // A run of `not` is printed in a loop, with a `(` after every MAX_NESTING of them:
            // the parser refuses longer runs, and parentheses leave the tree as it is.
            let (mut inner, mut run) = (c, 0);
            while let Cond::Not(next, _) = inner {
                inner = &**next;
                run += 1;
            }
            let mut out = String::new();
            for i in 0..run {
                if i > 0 && i % MAX_NESTING == 0 {
                    out.push('(');
                }
                out.push_str("not ");
            }
            out.push_str(&paren(inner, matches!(inner, Cond::And(_) | Cond::Or(_))));
            out.push_str(&")".repeat((run - 1) / MAX_NESTING));
            out
        }
        Cond::Cmp { lhs, op, rhs, .. } => {
            format!("{} {} {}", operand(lhs), op.symbol(), operand(rhs))
        }
        Cond::In { operand: o, set, .. } => match set {
            InSet::List(items) => {
                format!("{} in [{}]", operand(o), items.iter().map(term).collect::<Vec<_>>().join(", "))
            }
            InSet::Interval { lo, hi } => {
                format!("{} in {} .. {}", operand(o), number(*lo), number(*hi))
            }
        },
        Cond::Exists { frame, var, body, .. } => match body {
            Some(body) => format!("exists {frame}({var}) and {}", paren(body, matches!(**body, Cond::Or(_)))),
            None => format!("exists {frame}({var})"),
        },
        Cond::Test { functor, arg, .. } => format!("{functor}({arg})"),
    }
}

/// Whether the printed condition ends in an `exists` whose body would take in whatever `and`
/// follows it: `exists F(X)`, and also `not exists F(X)`, `not not exists F(X) and B`, ...
fn ends_in_exists(mut c: &Cond) -> bool {
    loop {
        match c {
            Cond::Exists { .. } => return true,
            Cond::Not(inner, _) if !matches!(**inner, Cond::And(_) | Cond::Or(_)) => c = inner,
            _ => return false,
        }
    }
}

fn paren(c: &Cond, wrap: bool) -> String {
    if wrap {
        format!("({})", condition(c))
    } else {
        condition(c)
    }
}
