//! The Rust back end: a checked knowledge base as Rust source. Each enumerated range becomes
//! an enum (`Display`, `FromStr`, serde), each generic frame a struct of its slots (its own and
//! inherited, `Option` where a value may be missing), each slot a method that reads it as a
//! condition does (stored, else decided by its rules, else its default), each rule-decided
//! slot a decision function and a batch function over slices, and each relation slot a method
//! taking its parameters as frames. Rule sets that use `exists` take the world, a slice of the
//! `Instance` enum in creation order, and a conclusion naming what `exists` found (`unbury(P)`)
//! is a `Decided` value borrowing it. Decisions allocate nothing. Used by the `frames!` macro
//! and by `fsc emit-rust`.

use crate::kb::{Chain, Concl, Cond, DeclaredSlot, FrameId, KnowledgeBase, Operand, Range, RuleSet, Slot, Value};
use crate::syntax::ast::CmpOp;
use std::fmt::Write;

/// Why a knowledge base has no Rust form yet, and the rule where that shows (when a rule).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Unsupported(pub String, pub Option<crate::span::Span>);

/// How the reading method of a slot is written, which its deciding methods follow.
#[derive(Clone, Copy)]
struct Reading<'a> {
    f: FrameId,
    s: &'a Slot,
    /// The frame's struct.
    name: &'a str,
    field: &'a str,
    /// The receiver, the world parameter and the world argument, when the rules look through
    /// the world.
    this: &'static str,
    param: &'static str,
    arg: &'static str,
    generics: &'static str,
    /// The type read.
    t: &'a str,
    copy: bool,
    world: bool,
    /// The arity of the conclusion terms.
    arity: usize,
}

/// An [`Unsupported`] without a place yet.
fn unsupported(message: String) -> Unsupported {
    Unsupported(message, None)
}

/// The enum variant of each value of a range: its CamelCase name, with `_` appended while
/// that name is taken (`a_b` and `aB` are both `AB`).
fn variants(values: &[String]) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    for v in values {
        let mut c = camel(v);
        while seen.contains(&c) {
            c.push('_');
        }
        seen.push(c);
    }
    seen
}

/// `non_buried` → `NonBuried`, `rescueGoal` → `RescueGoal`.
pub fn camel(name: &str) -> String {
    let mut out = String::new();
    for part in name.split('_').filter(|p| !p.is_empty()) {
        let mut chars = part.chars();
        if let Some(c) = chars.next() {
            out.extend(c.to_uppercase());
            out.push_str(chars.as_str());
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'V');
    }
    out
}

const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "dyn", "else", "enum", "extern", "false", "fn", "for", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct", "trait",
    "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "gen", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

/// A slot or parameter name as a Rust identifier (`type` → `r#type`).
pub fn ident(name: &str) -> String {
    let snake: String = name
        .chars()
        .flat_map(|c| if c.is_ascii_uppercase() { vec!['_', c.to_ascii_lowercase()] } else { vec![c] })
        .collect();
    let snake = snake.trim_start_matches('_').to_string();
    match snake.as_str() {
        "self" | "super" | "crate" | "Self" => format!("{snake}_"),
        s if KEYWORDS.contains(&s) => format!("r#{s}"),
        _ => snake,
    }
}

fn number(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') {
        format!("{s}_f64")
    } else {
        format!("{s}.0_f64")
    }
}

struct Emitter<'k> {
    kb: &'k KnowledgeBase,
    out: String,
    /// Rule-decided slots (by declaring frame) that look at other instances, directly or
    /// through the slots they read: their functions take the world, `&[Instance]`.
    world: Vec<DeclaredSlot>,
    /// Slots read of instances that `exists` found: `Instance` gets an accessor for each.
    accessors: std::cell::RefCell<Vec<DeclaredSlot>>,
    /// The frame of each variable bound by `exists` in the rule set being written.
    vars: std::cell::RefCell<Vec<(usize, FrameId)>>,
    /// The sets of multivalued slots that the condition being written compares, with the name
    /// that stands for one of their values: the condition holds for one of them.
    sets: std::cell::RefCell<Vec<(String, String)>>,
}

/// The Rust form of a knowledge base.
pub fn emit(kb: &KnowledgeBase) -> Result<String, Unsupported> {
    let mut e = Emitter {
        kb,
        out: String::new(),
        world: needs_world(kb),
        accessors: Default::default(),
        vars: Default::default(),
        sets: Default::default(),
    };
    e.prelude();
    for f in 0..kb.frames.len() {
        for s in &kb.frames[f].slots {
            if let Range::Enum(values) = &s.range {
                e.enumeration(f, s, values);
            }
        }
    }
    for f in 0..kb.frames.len() {
        e.structure(f)?;
    }
    e.instances();
    Ok(e.out)
}

/// The rule-decided slots that need the world (see [`Emitter::world`]).
fn needs_world(kb: &KnowledgeBase) -> Vec<DeclaredSlot> {
    let mut out: Vec<DeclaredSlot> = Vec::new();
    loop {
        let before = out.len();
        for (f, frame) in kb.frames.iter().enumerate() {
            for slot in &frame.slots {
                let Some(rules) = &slot.rule else { continue };
                let key = DeclaredSlot { frame: f, slot: slot.name.clone() };
                if out.contains(&key) {
                    continue;
                }
                if looks_at_others(&rules.chain) || rules.reads.iter().any(|r| out.contains(r)) {
                    out.push(key);
                }
            }
        }
        if out.len() == before {
            return out;
        }
    }
}

fn looks_at_others(chain: &Chain) -> bool {
    fn cond(c: &Cond) -> bool {
        match c {
            Cond::Exists(..) => true,
            Cond::And(cs) | Cond::Or(cs) => cs.iter().any(cond),
            Cond::Not(c) => cond(c),
            Cond::Cmp(a, _, b) => matches!(a, Operand::SlotOf(..)) || matches!(b, Operand::SlotOf(..)),
            Cond::InList(o, _) | Cond::InInterval(o, _, _) => matches!(o, Operand::SlotOf(..)),
            _ => false,
        }
    }
    chain.rules.iter().any(|r| cond(&r.cond) || r.except.as_ref().is_some_and(looks_at_others))
}

/// A condition that holds for one value of each set it compares: `sets` are (the name of one
/// value, the set).
fn quantified(sets: &[(String, String)], cond: String) -> String {
    sets.iter().rev().fold(cond, |inner, (one, set)| format!("{set}.iter().any(|{one}| {inner})"))
}

/// The variables `exists` binds in a chain, with their frames.
fn exists_vars(chain: &Chain, out: &mut Vec<(usize, FrameId)>) {
    fn cond(c: &Cond, out: &mut Vec<(usize, FrameId)>) {
        match c {
            Cond::Exists(f, v, body) => {
                if !out.iter().any(|(w, _)| w == v) {
                    out.push((*v, *f));
                }
                if let Some(b) = body {
                    cond(b, out);
                }
            }
            Cond::And(cs) | Cond::Or(cs) => cs.iter().for_each(|c| cond(c, out)),
            Cond::Not(c) => cond(c, out),
            _ => {}
        }
    }
    for r in &chain.rules {
        cond(&r.cond, out);
        if let Some(e) = &r.except {
            exists_vars(e, out);
        }
    }
}

impl Emitter<'_> {
    /// The frame that declares a slot of the knowledge base.
    fn declaring(&self, s: &Slot) -> FrameId {
        self.kb
            .frames
            .iter()
            .position(|fr| fr.slots.iter().any(|x| std::ptr::eq(x, s)))
            .expect("every slot is declared by a frame of the knowledge base")
    }

    /// Whether the slot seen from `f` is decided by looking at other instances.
    fn uses_world(&self, f: FrameId, slot: &str) -> bool {
        self.kb
            .slot(f, slot)
            .is_some_and(|(declaring, _)| self.world.iter().any(|w| w.frame == declaring && w.slot == slot))
    }

    /// Every instance as one type, in creation order: what `exists` looks through.
    fn instances(&mut self) {
        let kb = self.kb;
        let mut o = String::new();
        let _ = writeln!(o, "/// An instance of any generic frame; a slice of them, in creation order, is the world that\n/// `exists` looks through.\n#[derive(Debug, Clone, PartialEq)]\npub enum Instance {{");
        for f in kb.frames.iter() {
            let _ = writeln!(o, "    {0}({0}),", camel(&f.name));
        }
        let _ = writeln!(o, "}}\n\nimpl Instance {{\n    pub fn frame(&self) -> Frame {{\n        match self {{");
        for f in kb.frames.iter() {
            let _ = writeln!(o, "            Instance::{0}(_) => Frame::{0},", camel(&f.name));
        }
        let _ = writeln!(o, "        }}\n    }}\n");
        for DeclaredSlot { frame: declaring, slot } in self.accessors.borrow().iter() {
            let decl = kb.frames[*declaring].slots.iter().find(|s| &s.name == slot).expect("declared");
            let world = self.uses_world(*declaring, slot);
            let (generics, this, param, arg) =
                if world { ("<'w>", "&'w self", ", world: &'w [Named]", "world") } else { ("", "&self", "", "") };
            let t = self.read_type(decl, world);
            let name = ident(&format!("{}_{}", kb.frames[*declaring].name, slot));
            let _ = writeln!(
                o,
                "    /// `{slot}` (declared by `{}`) of this instance, if its frame has it.",
                kb.frames[*declaring].name
            );
            let _ = writeln!(o, "    pub fn {name}{generics}({this}{param}) -> Option<{t}> {{\n        match self {{");
            for (g, frame) in kb.frames.iter().enumerate() {
                if kb.slot(g, slot).is_some_and(|(d, _)| d == *declaring) {
                    let _ = writeln!(o, "            Instance::{}(x) => x.{}({arg}),", camel(&frame.name), ident(slot));
                }
            }
            let _ = writeln!(o, "            _ => None,\n        }}\n    }}\n");
        }
        let _ = writeln!(o, "}}\n");
        for f in kb.frames.iter() {
            let _ = writeln!(
                o,
                "impl From<{0}> for Instance {{\n    fn from(x: {0}) -> Self {{\n        Instance::{0}(x)\n    }}\n}}\n",
                camel(&f.name)
            );
        }
        self.out.push_str(&o);
    }

    fn frame_type(&self, f: FrameId) -> String {
        camel(&self.kb.frames[f].name)
    }

    fn enum_name(&self, declaring: FrameId, slot: &str) -> String {
        format!("{}{}", self.frame_type(declaring), camel(slot))
    }

    /// Every generic frame as a value, for relation parameters.
    fn prelude(&mut self) {
        let kb = self.kb;
        let mut o = String::new();
        let _ = writeln!(o, "/// A generic frame, as the parameters of relation slots take them.");
        let _ = writeln!(o, "#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]");
        let _ = writeln!(o, "pub enum Frame {{");
        for f in kb.frames.iter() {
            let _ = writeln!(o, "    {},", camel(&f.name));
        }
        let _ = writeln!(o, "}}\n");
        let _ = writeln!(o, "impl Frame {{");
        let _ = writeln!(o, "    /// The frame's name in FrameScript.");
        let _ = writeln!(o, "    pub fn as_str(self) -> &'static str {{");
        let _ = writeln!(o, "        match self {{");
        for f in kb.frames.iter() {
            let _ = writeln!(o, "            Frame::{} => {:?},", camel(&f.name), f.name);
        }
        let _ = writeln!(o, "        }}\n    }}\n");
        let _ = writeln!(o, "    /// Whether this frame is `other` or one of its descendants.");
        let _ = writeln!(o, "    pub fn is_a(self, other: Frame) -> bool {{");
        let _ = writeln!(o, "        match self {{");
        for f in kb.frames.iter() {
            let ancestors: Vec<String> =
                f.ancestry.iter().map(|&a| format!("Frame::{}", camel(&kb.frames[a].name))).collect();
            let _ = writeln!(o, "            Frame::{} => matches!(other, {}),", camel(&f.name), ancestors.join(" | "));
        }
        let _ = writeln!(o, "        }}\n    }}\n}}\n");
        let _ = writeln!(o, "/// A decided value with the instances its conclusion names: `unbury(P)` is `unbury` with\n/// the instance P that `exists` found.\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Decided<'w, T, const N: usize> {{\n    pub value: T,\n    pub args: [Option<&'w Named>; N],\n}}\n");
        let _ = writeln!(o, "/// An instance with its name, as the world holds it. The world is a slice of them in creation\n/// order: `exists` looks through it, and a slot that refers to an instance holds its name.\n#[derive(Debug, Clone, PartialEq)]\npub struct Named {{\n    pub name: String,\n    pub instance: Instance,\n}}\n");
        let _ = writeln!(o, "impl Named {{\n    pub fn new(name: impl Into<String>, instance: impl Into<Instance>) -> Self {{\n        Named {{ name: name.into(), instance: instance.into() }}\n    }}\n}}\n");
        let _ = writeln!(o, "/// The instance of the world with this name (names are unique in a world).\npub fn named<'w>(world: &'w [Named], name: &str) -> Option<&'w Named> {{\n    world.iter().find(|x| x.name == name)\n}}\n");
        self.out.push_str(&o);
    }

    /// The most arguments a conclusion of the slot's rules has (0: no conclusion terms).
    fn term_arity(&self, s: &Slot) -> usize {
        fn chain(c: &Chain) -> usize {
            c.rules
                .iter()
                .map(|r| {
                    let own = match &r.concl {
                        Concl::Term(_, args) => args.len().max(1),
                        _ => 0,
                    };
                    own.max(r.except.as_ref().map_or(0, chain))
                })
                .max()
                .unwrap_or(0)
        }
        s.rule.as_ref().map_or(0, |r| chain(&r.chain))
    }

    fn enumeration(&mut self, f: FrameId, slot: &Slot, values: &[String]) {
        let name = self.enum_name(f, &slot.name);
        let variants = variants(values);
        let mut o = String::new();
        let _ = writeln!(
            o,
            "/// The range of `{}` in `{}`.\n#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ::serde::Serialize, ::serde::Deserialize)]\npub enum {name} {{",
            slot.name, self.kb.frames[f].name
        );
        for (v, c) in values.iter().zip(&variants) {
            let _ = writeln!(o, "    #[serde(rename = {v:?})]\n    {c},");
        }
        let _ = writeln!(o, "}}\n\nimpl {name} {{\n    /// Every value, in the order of the range.\n    pub const ALL: [{name}; {}] = [{}];\n", values.len(), variants.iter().map(|c| format!("{name}::{c}")).collect::<Vec<_>>().join(", "));
        let _ = writeln!(o, "    /// The value as FrameScript writes it.\n    pub fn as_str(self) -> &'static str {{\n        match self {{");
        for (v, c) in values.iter().zip(&variants) {
            let _ = writeln!(o, "            {name}::{c} => {v:?},");
        }
        let _ = writeln!(o, "        }}\n    }}\n}}\n");
        let _ = writeln!(o, "impl ::std::fmt::Display for {name} {{\n    fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {{\n        f.write_str(self.as_str())\n    }}\n}}\n");
        let _ = writeln!(o, "impl ::std::str::FromStr for {name} {{\n    type Err = String;\n\n    fn from_str(s: &str) -> Result<Self, String> {{\n        match s {{");
        for (v, c) in values.iter().zip(&variants) {
            let _ = writeln!(o, "            {v:?} => Ok({name}::{c}),");
        }
        let _ = writeln!(
            o,
            "            other => Err(format!(\"`{{other}}` is not in the range of `{}`: [{}]\")),\n        }}\n    }}\n}}\n",
            slot.name,
            values.join(", ")
        );
        self.out.push_str(&o);
    }

    /// The Rust type of a slot's value.
    fn value_type(&self, slot: &Slot) -> String {
        let declaring = self.declaring(slot);
        match &slot.range {
            Range::Enum(_) => self.enum_name(declaring, &slot.name),
            r if r.is_numeric() => "f64".into(),
            // References (by instance name), strings and untyped values.
            _ => "String".into(),
        }
    }

    /// The type a slot's reader returns (inside its `Option`): the value, borrowed when not
    /// `Copy`, with the instances its conclusion names when its conclusions are terms.
    fn read_type(&self, slot: &Slot, world: bool) -> String {
        let base = match (self.is_copy(slot), world) {
            (true, _) => self.value_type(slot),
            (false, true) => "&'w str".to_string(),
            (false, false) => "&str".to_string(),
        };
        match self.term_arity(slot) {
            0 => base,
            n => format!("Decided<'w, {base}, {n}>"),
        }
    }

    fn is_copy(&self, slot: &Slot) -> bool {
        matches!(slot.range, Range::Enum(_)) || slot.range.is_numeric()
    }

    fn structure(&mut self, f: FrameId) -> Result<(), Unsupported> {
        let kb = self.kb;
        let name = self.frame_type(f);
        let slots: Vec<(FrameId, &Slot)> = kb.visible_slots(f);
        let mut o = String::new();
        let _ = writeln!(o, "/// An instance of `{}`: the values stated for it.", kb.frames[f].name);
        let _ = writeln!(o, "#[derive(Debug, Clone, Default, PartialEq, ::serde::Serialize, ::serde::Deserialize)]\npub struct {name} {{");
        for (_, s) in slots.iter().filter(|(_, s)| s.params.is_empty()) {
            let t = self.value_type(s);
            let t = if s.multivalued { format!("Vec<{t}>") } else { format!("Option<{t}>") };
            let _ = writeln!(o, "    #[serde(default, rename = {:?})]\n    pub {}: {t},", s.name, ident(&s.name));
        }
        let _ = writeln!(o, "}}\n\nimpl {name} {{\n    pub const FRAME: Frame = Frame::{name};\n");
        for (_, s) in &slots {
            if !s.params.is_empty() {
                self.relation(&mut o, f, s)?;
                continue;
            }
            let field = ident(&s.name);
            if s.multivalued && (s.rule.is_some() || s.default.is_some()) {
                // Read as a condition reads it, such a slot is a set when stored and one value
                // when decided or defaulted: no one Rust type says both yet.
                return Err(Unsupported(
                    format!("the multivalued slot `{}` has rules or a default: no Rust form yet", s.name),
                    Some(s.span),
                ));
            }
            if s.multivalued {
                let t = self.value_type(s);
                let _ = writeln!(o, "    /// The values of `{}`.\n    pub fn {field}(&self) -> &[{t}] {{\n        &self.{field}\n    }}\n", s.name);
                continue;
            }
            self.reader(&mut o, f, s, &name)?;
        }
        let _ = writeln!(o, "}}\n");
        self.out.push_str(&o);
        Ok(())
    }

    /// The method that reads a single-valued slot as a condition does, and for a slot with
    /// rules the methods that decide it for one instance and for a slice.
    fn reader(&self, o: &mut String, f: FrameId, s: &Slot, name: &str) -> Result<(), Unsupported> {
        let field = ident(&s.name);
        let world = self.uses_world(f, &s.name);
        let arity = self.term_arity(s);
        // Decisions that look through the world may answer with what it holds (a name, an
        // instance found), so they borrow the instance and the world for as long.
        let (this, param, arg) = if world { ("&'w self", ", world: &'w [Named]", "world") } else { ("&self", "", "") };
        let generics = if world || arity > 0 { "<'w>" } else { "" };
        let t = self.read_type(s, world);
        // Values that are not `Copy` (names, strings) are read as borrowed `&str`, so that
        // no decision allocates.
        let copy = self.is_copy(s);
        let mut read = if copy { format!("self.{field}") } else { format!("self.{field}.as_deref()") };
        if arity > 0 {
            read.push_str(&format!(".map(|value| Decided {{ value, args: [None; {arity}] }})"));
        }
        if s.rule.is_some() {
            read.push_str(&format!(".or_else(|| self.{}({arg}))", ident(&format!("decide_{}", s.name))));
        }
        if let Some(v) = &s.default {
            let v = self.value(s, v)?;
            let v = if arity > 0 { format!("Decided {{ value: {v}, args: [None; {arity}] }}") } else { v };
            read.push_str(&format!(".or(Some({v}))"));
        }
        let _ = writeln!(
            o,
            "    /// `{}` as a condition reads it: stored, else decided by its rules, else its default.",
            s.name
        );
        let _ = writeln!(o, "    pub fn {field}{generics}({this}{param}) -> Option<{t}> {{\n        {read}\n    }}\n");
        if let Some(rules) = &s.rule {
            let reading = Reading { f, s, name, field: &field, this, param, arg, generics, t: &t, copy, world, arity };
            self.decider(o, rules, &reading)?;
        }
        Ok(())
    }

    /// The methods that decide a slot by its rules: for one instance, and for a slice.
    fn decider(&self, o: &mut String, rules: &RuleSet, r: &Reading<'_>) -> Result<(), Unsupported> {
        let Reading { f, s, name, field, this, param, arg, generics, t, copy, world, arity } = *r;
        let decide = ident(&format!("decide_{}", s.name));
        let _ = writeln!(
            o,
            "    /// What the rules of `{}` decide, whatever is stored (`None` when no rule concludes).",
            s.name
        );
        let _ = writeln!(
            o,
            "    #[allow(unused_mut, unused_assignments)]\n    pub fn {decide}{generics}({this}{param}) -> Option<{t}> {{"
        );
        let mut body = String::new();
        self.bind_vars(&mut body, &rules.chain, 2);
        self.chain(&mut body, f, s, &rules.chain, 2, &[])?;
        o.push_str(&body);
        let _ = writeln!(o, "        None\n    }}\n");
        let batch = ident(&format!("{}_batch", s.name));
        let _ = writeln!(o, "    /// `{}` of every instance of a slice; `out` has room for one value each.", s.name);
        let (batch_generics, items, out_t) = match (copy, world) {
            (_, true) => ("<'w>".to_string(), format!("&'w [{name}]"), t.to_string()),
            (true, false) => (generics.to_string(), format!("&[{name}]"), t.to_string()),
            (false, false) => {
                let lifetimes = if arity > 0 { "<'a, 'w>" } else { "<'a>" };
                (lifetimes.to_string(), format!("&'a [{name}]"), t.replace("&str", "&'a str"))
            }
        };
        let _ = writeln!(
            o,
            "    pub fn {batch}{batch_generics}(instances: {items}{param}, out: &mut [Option<{out_t}>]) {{"
        );
        let _ = writeln!(o, "        for (instance, out) in instances.iter().zip(out.iter_mut()) {{\n            *out = instance.{field}({arg});\n        }}\n    }}\n");
        Ok(())
    }

    /// A relation slot: a method taking its parameters as frames.
    fn relation(&self, o: &mut String, f: FrameId, s: &Slot) -> Result<(), Unsupported> {
        let world = self.uses_world(f, &s.name);
        let t = self.read_type(s, world);
        let mut params: Vec<String> = s.params.iter().map(|(p, _)| format!("{}: Frame", ident(p))).collect();
        let names: Vec<String> = s.params.iter().map(|(p, _)| ident(p)).collect();
        let default = match &s.default {
            Some(v) => match self.term_arity(s) {
                0 => format!("Some({})", self.value(s, v)?),
                n => format!("Some(Decided {{ value: {}, args: [None; {n}] }})", self.value(s, v)?),
            },
            None => "None".into(),
        };
        if world {
            params.push("world: &'w [Named]".into());
        }
        let (generics, this) = match (world, self.term_arity(s) > 0) {
            (true, _) => ("<'w>", "&'w self"),
            (false, true) => ("<'w>", "&self"),
            (false, false) => ("", "&self"),
        };
        let _ = writeln!(o, "    /// The relation `{}`, its parameters given as frames.", s.name);
        let _ = writeln!(
            o,
            "    #[allow(unused_mut, unused_assignments)]\n    pub fn {}{generics}({this}, {}) -> Option<{t}> {{",
            ident(&s.name),
            params.join(", ")
        );
        match &s.rule {
            Some(rules) => {
                let _ = writeln!(o, "        (|| {{");
                let mut body = String::new();
                self.bind_vars(&mut body, &rules.chain, 3);
                self.vars.borrow_mut().extend(s.params.iter().enumerate().map(|(i, (_, frame))| (i, *frame)));
                self.chain(&mut body, f, s, &rules.chain, 3, &names)?;
                o.push_str(&body);
                let _ = writeln!(o, "            None\n        }})()\n        .or({default})\n    }}\n");
            }
            None => {
                let _ = writeln!(o, "        let _ = ({});\n        {default}\n    }}\n", names.join(", "));
            }
        }
        Ok(())
    }

    /// Declares the variables `exists` binds in a rule set, and remembers their frames.
    fn bind_vars(&self, o: &mut String, chain: &Chain, depth: usize) {
        let mut vars = Vec::new();
        exists_vars(chain, &mut vars);
        let pad = "    ".repeat(depth);
        for (v, _) in &vars {
            let _ = writeln!(o, "{pad}let mut var_{v}: Option<&Named> = None;");
        }
        *self.vars.borrow_mut() = vars;
    }

    /// A constant of a slot's range as a Rust expression.
    fn value(&self, s: &Slot, v: &Value) -> Result<String, Unsupported> {
        match (&s.range, v) {
            (Range::Enum(values), Value::Atom(a)) => {
                let declaring = self.declaring(s);
                let i = values
                    .iter()
                    .position(|x| x == a)
                    .ok_or_else(|| unsupported(format!("`{a}` outside the range")))?;
                let variant = &variants(values)[i];
                Ok(format!("{}::{variant}", self.enum_name(declaring, &s.name)))
            }
            (_, Value::Number(x)) => Ok(number(*x)),
            (_, Value::Atom(a) | Value::Ref(a) | Value::Str(a)) => Ok(format!("{a:?}")),
            (_, other) => Err(unsupported(format!("the value `{other}` has no Rust form yet"))),
        }
    }

    fn chain(
        &self,
        o: &mut String,
        f: FrameId,
        s: &Slot,
        chain: &Chain,
        depth: usize,
        params: &[String],
    ) -> Result<(), Unsupported> {
        let pad = "    ".repeat(depth);
        for rule in &chain.rules {
            let at = |e: Unsupported| {
                let span = s.rule.as_ref().and_then(|r| r.rules.get(rule.id)).map(|info| info.span);
                Unsupported(e.0, e.1.or(span))
            };
            let cond = self.cond(f, &rule.cond, params).map_err(at)?;
            let concl = self.conclusion(s, &rule.concl, params).map_err(at)?;
            let _ = writeln!(o, "{pad}if {cond} {{");
            if let Some(except) = &rule.except {
                self.chain(o, f, s, except, depth + 1, params)?;
            }
            let _ = writeln!(o, "{pad}    return {concl};\n{pad}}}");
        }
        Ok(())
    }

    /// A rule's conclusion as an `Option` of the slot's reader type. Like the interpreter, a
    /// conclusion naming a variable that holds nothing (an `exists` on a branch of `or` not
    /// taken) gives no value.
    fn conclusion(&self, s: &Slot, c: &Concl, params: &[String]) -> Result<String, Unsupported> {
        let arity = self.term_arity(s);
        let decided = |value: String, args: Vec<String>| {
            let mut args = args;
            args.resize(arity, "None".into());
            format!("Decided {{ value: {value}, args: [{}] }}", args.join(", "))
        };
        let plain = |value: String| if arity == 0 { value } else { decided(value, Vec::new()) };
        match c {
            Concl::Value(v) => Ok(format!("Some({})", plain(self.value(s, v)?))),
            Concl::Var(_) if self.is_copy(s) => Err(unsupported(format!(
                "slot `{}`: a variable as the conclusion of a numeric or enumerated slot has no Rust form",
                s.name
            ))),
            Concl::Var(v) => Ok(match params.get(*v) {
                Some(p) => format!("Some({})", plain(format!("{p}.as_str()"))),
                None => format!("var_{v}.map(|x| {})", plain("x.name.as_str()".into())),
            }),
            Concl::Term(functor, args) => {
                let value = self.value(s, &Value::Atom(functor.clone()))?;
                let mut named = Vec::new();
                for a in args {
                    match a {
                        Concl::Var(v) if *v >= params.len() => named.push(format!("Some(var_{v}?)")),
                        Concl::Var(_) => {
                            return Err(unsupported(
                                "a relation's parameter as an argument of a conclusion has no Rust form yet".into(),
                            ))
                        }
                        _ => {
                            return Err(unsupported(format!(
                                "slot `{}`: a conclusion term's arguments must be variables bound by `exists` in the Rust form",
                                s.name
                            )))
                        }
                    }
                }
                Ok(format!("(|| Some({}))()", decided(value, named)))
            }
        }
    }

    /// An operand as an `Option` of its value, and the slot it reads.
    fn operand<'s>(
        &'s self,
        f: FrameId,
        o: &Operand,
        params: &[String],
    ) -> Result<(String, Option<&'s Slot>), Unsupported> {
        match o {
            Operand::This(slot) => {
                let (_, decl) = self.kb.slot(f, slot).ok_or_else(|| unsupported(format!("no slot `{slot}`")))?;
                if decl.multivalued {
                    if decl.rule.is_some() || decl.default.is_some() {
                        return Err(unsupported(format!(
                            "conditions on the multivalued slot `{slot}`, which has rules or a default, have no Rust form yet"
                        )));
                    }
                    let mut sets = self.sets.borrow_mut();
                    let one = format!("v{}", sets.len());
                    sets.push((one.clone(), format!("self.{}", ident(slot))));
                    let value =
                        if self.is_copy(decl) { format!("Some(*{one})") } else { format!("Some({one}.as_str())") };
                    return Ok((value, Some(decl)));
                }
                let arg = if self.uses_world(f, slot) { "world" } else { "" };
                let value = if self.term_arity(decl) > 0 { ".map(|d| d.value)" } else { "" };
                Ok((format!("self.{}({arg}){value}", ident(slot)), Some(decl)))
            }
            Operand::SlotOf(inner, slot) => {
                let (target, frame) = self.target(f, inner, params)?;
                let (declaring, decl) =
                    self.kb.slot(frame, slot).ok_or_else(|| unsupported(format!("no slot `{slot}`")))?;
                if decl.multivalued {
                    return Err(unsupported(format!(
                        "the multivalued slot `{slot}` of another instance has no Rust form yet"
                    )));
                }
                let key = DeclaredSlot { frame: declaring, slot: slot.clone() };
                if !self.accessors.borrow().contains(&key) {
                    self.accessors.borrow_mut().push(key);
                }
                let accessor = ident(&format!("{}_{}", self.kb.frames[declaring].name, slot));
                let arg = if self.uses_world(declaring, slot) { "world" } else { "" };
                let value = if self.term_arity(decl) > 0 { ".map(|d| d.value)" } else { "" };
                Ok((format!("{target}.and_then(|i| i.instance.{accessor}({arg})){value}"), Some(decl)))
            }
            Operand::Const(Value::Number(x)) => Ok((format!("Some({})", number(*x)), None)),
            // An instance found by `exists` is its name; a relation's parameter, its frame's.
            Operand::Var(v) => Ok(match params.get(*v) {
                Some(p) => (format!("Some({p}.as_str())"), None),
                None => (format!("var_{v}.map(|x| x.name.as_str())"), None),
            }),
            Operand::Const(v) => Err(unsupported(format!("the constant `{v}` has no Rust form here"))),
        }
    }

    /// The instance an operand refers to, as an `Option<&Named>` expression, and its frame.
    fn target(&self, f: FrameId, o: &Operand, params: &[String]) -> Result<(String, FrameId), Unsupported> {
        match o {
            Operand::Var(v) => {
                let frame = self.vars.borrow().iter().find(|(w, _)| w == v).map(|(_, f)| *f);
                let frame = frame.ok_or_else(|| unsupported("a variable bound nowhere".into()))?;
                // A relation's parameter names a frame, not an instance: it has no slots.
                let target = if *v < params.len() { "None::<&Named>".to_string() } else { format!("var_{v}") };
                Ok((target, frame))
            }
            // A slot whose range is a frame holds an instance's name.
            other => {
                let (name, decl) = self.operand(f, other, params)?;
                match decl.map(|d| &d.range) {
                    Some(Range::Frame(g)) => Ok((format!("{name}.and_then(|n| named(world, n))"), *g)),
                    _ => Err(unsupported("`of` needs a variable or a slot whose range is a frame".into())),
                }
            }
        }
    }

    fn cond(&self, f: FrameId, c: &Cond, params: &[String]) -> Result<String, Unsupported> {
        Ok(match c {
            Cond::True => "true".into(),
            Cond::False => "false".into(),
            Cond::Not(inner) => format!("!({})", self.cond(f, inner, params)?),
            Cond::And(cs) | Cond::Or(cs) if cs.is_empty() => (matches!(c, Cond::And(_))).to_string(),
            Cond::And(cs) => {
                let parts = cs
                    .iter()
                    .map(|c| self.cond(f, c, params).map(|s| format!("({s})")))
                    .collect::<Result<Vec<_>, _>>()?;
                parts.join(" && ")
            }
            Cond::Or(cs) => {
                let parts = cs
                    .iter()
                    .map(|c| self.cond(f, c, params).map(|s| format!("({s})")))
                    .collect::<Result<Vec<_>, _>>()?;
                parts.join(" || ")
            }
            Cond::IsA(var, frame) => match params.get(*var) {
                Some(p) => format!("{p}.is_a(Frame::{})", self.frame_type(*frame)),
                None => {
                    format!("var_{var}.is_some_and(|i| i.instance.frame().is_a(Frame::{}))", self.frame_type(*frame))
                }
            },
            Cond::Exists(frame, var, body) => {
                // The first instance in creation order for which the body holds; the variable
                // keeps it for the rest of the rule.
                let body = match body {
                    Some(b) => self.cond(f, b, params)?,
                    None => "true".into(),
                };
                format!(
                    "{{ var_{var} = world.iter().find(|x| {{ let var_{var} = Some(x); x.instance.frame().is_a(Frame::{}) && ({body}) }}); var_{var}.is_some() }}",
                    self.frame_type(*frame)
                )
            }
            Cond::InList(..) | Cond::InInterval(..) => {
                let (c, sets) = self.over_sets(|| self.membership(f, c, params))?;
                quantified(&sets, c)
            }
            Cond::Cmp(l, op, r) => {
                // Over sets, `!=` is "none is equal" ([`Value::compare`]).
                let (eq, sets) = self.over_sets(|| self.compare(f, l, CmpOp::Eq, r, params))?;
                match (*op, sets.is_empty()) {
                    (_, true) => self.compare(f, l, *op, r, params)?,
                    (CmpOp::Ne, false) => {
                        let filled: Vec<String> = sets.iter().map(|(_, set)| format!("!{set}.is_empty()")).collect();
                        format!("{} && !({})", filled.join(" && "), quantified(&sets, eq))
                    }
                    (op, false) => {
                        let (c, sets) = self.over_sets(|| self.compare(f, l, op, r, params))?;
                        quantified(&sets, c)
                    }
                }
            }
        })
    }

    /// `in [...]` and `in LO .. HI`.
    fn membership(&self, f: FrameId, c: &Cond, params: &[String]) -> Result<String, Unsupported> {
        Ok(match c {
            Cond::InList(o, values) => {
                let (x, decl) = self.operand(f, o, params)?;
                let decl = decl.ok_or_else(|| unsupported("`in` needs a slot".into()))?;
                let mut items = values.iter().map(|v| self.value(decl, v)).collect::<Result<Vec<_>, _>>()?;
                // `in [a, a]` is `in [a]`: a pattern listed twice would be unreachable.
                let mut seen = Vec::new();
                items.retain(|i| {
                    if seen.contains(i) {
                        false
                    } else {
                        seen.push(i.clone());
                        true
                    }
                });
                match decl.range {
                    Range::Enum(_) => format!("matches!({x}, Some({}))", items.join(" | ")),
                    _ => format!(
                        "{x}.is_some_and(|x| {})",
                        items.iter().map(|i| format!("x == {i}")).collect::<Vec<_>>().join(" || ")
                    ),
                }
            }
            Cond::InInterval(o, lo, hi) => {
                let (x, _) = self.operand(f, o, params)?;
                format!("{x}.is_some_and(|x| {} <= x && x <= {})", number(*lo), number(*hi))
            }
            _ => unreachable!("only memberships"),
        })
    }

    /// Writes a leaf condition, and gives the sets it compares (see [`Emitter::sets`]).
    fn over_sets(
        &self,
        write: impl FnOnce() -> Result<String, Unsupported>,
    ) -> Result<(String, Vec<(String, String)>), Unsupported> {
        let before = self.sets.borrow().len();
        let cond = write()?;
        let sets = self.sets.borrow_mut().split_off(before);
        Ok((cond, sets))
    }

    /// A comparison; false when either side has no value (`docs/language.md`, "Rules"), and an ordering
    /// between non-numbers is false ([`Value::compare`]).
    fn compare(
        &self,
        f: FrameId,
        l: &Operand,
        op: CmpOp,
        r: &Operand,
        params: &[String],
    ) -> Result<String, Unsupported> {
        if matches!(l, Operand::Const(_)) && !matches!(r, Operand::Const(_)) {
            return self.compare(f, r, op.flipped(), l, params);
        }
        let sym = op.symbol();
        let is_enum = |d: Option<&Slot>| d.is_some_and(|d| matches!(d.range, Range::Enum(_)));
        if let Operand::Const(v @ (Value::Atom(_) | Value::Ref(_) | Value::Str(_))) = r {
            let (x, decl) = self.operand(f, l, params)?;
            if op.is_ordering() {
                return Ok("false".into());
            }
            // A constant of an enumerated slot's range is that slot's enum; otherwise a name.
            let c = match (decl, v) {
                (Some(d), _) if is_enum(Some(d)) => self.value(d, v)?,
                (_, Value::Atom(a) | Value::Ref(a) | Value::Str(a)) => format!("{a:?}"),
                _ => unreachable!("matched above"),
            };
            return Ok(match op {
                CmpOp::Eq => format!("{x} == Some({c})"),
                _ => format!("matches!({x}, Some(x) if x {sym} {c})"),
            });
        }
        let (x, dx) = self.operand(f, l, params)?;
        let (y, dy) = self.operand(f, r, params)?;
        let numeric = |o: &Operand, d: Option<&Slot>| match d {
            Some(d) => d.range.is_numeric(),
            None => matches!(o, Operand::Const(Value::Number(_))),
        };
        if numeric(l, dx) && numeric(r, dy) {
            return Ok(format!("matches!(({x}, {y}), (Some(x), Some(y)) if x {sym} y)"));
        }
        if op.is_ordering() {
            return Ok("false".into());
        }
        // Names compare by their text: each enumerated slot has its own enum.
        let text = |e: String, d: Option<&Slot>| if is_enum(d) { format!("{e}.map(|x| x.as_str())") } else { e };
        Ok(format!("matches!(({}, {}), (Some(x), Some(y)) if x {sym} y)", text(x, dx), text(y, dy)))
    }
}
