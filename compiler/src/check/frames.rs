//! Generic frames: declarations, inheritance (multiple parents, cycles), slots and facets.

use super::checker::Checker;
use super::suggest::did_you_mean;
use crate::diagnostic::Diagnostic;
use crate::kb::{Frame, FrameId, Range, Slot, Value};
use crate::span::Span;
use crate::syntax::ast::{self, FacetKind, Item, RangeSpec, Term};
use crate::syntax::token::FACET_WORDS;
use framescript_stdlib::{builtin, BUILTINS, ROOT_FRAME};
use std::sync::Arc;

impl Checker<'_> {
    pub(crate) fn frame_names(&self) -> impl Iterator<Item = &str> {
        self.kb.frames.iter().map(|f| f.name.as_str())
    }

    /// Resolves a frame name, reporting an unknown one.
    pub(crate) fn resolve_frame(&mut self, name: &ast::Name, what: &str) -> Option<FrameId> {
        if let Some(id) = self.kb.frame(&name.text) {
            return Some(id);
        }
        let suggestion = did_you_mean(&name.text, name.span, self.frame_names().collect::<Vec<_>>());
        self.report(
            Diagnostic::error("E0200", format!("unknown frame `{}`", name.text), name.span)
                .with_label(format!("no generic frame of this name ({what})"))
                .with_help(format!("declare it: `{} ako {ROOT_FRAME};`", name.text))
                .with_suggestion(suggestion),
        );
        None
    }

    pub(crate) fn declare_frames(&mut self) {
        Arc::make_mut(&mut self.kb.frames).push(Frame {
            name: ROOT_FRAME.to_string(),
            parents: Vec::new(),
            slots: Vec::new(),
            ancestry: vec![0],
            span: Span::default(),
        });
        Arc::make_mut(&mut self.kb.frame_ids).insert(ROOT_FRAME.to_string(), 0);
        let program = self.program;
        let mut decls = Vec::new();
        for item in &program.items {
            let Item::Frame(f) = item else { continue };
            if f.name.text == ROOT_FRAME {
                self.report(
                    Diagnostic::error(
                        "E0201",
                        format!("`{ROOT_FRAME}` is the root frame and cannot be declared"),
                        f.name.span,
                    )
                    .with_label("declared here")
                    .with_help(format!(
                        "give the frame another name; every frame already descends from `{ROOT_FRAME}`"
                    )),
                );
                continue;
            }
            if let Some(&first) = self.kb.frame_ids.get(&f.name.text) {
                let first_span = self.kb.frames[first].span;
                self.report(Diagnostic::twice(
                    "E0201",
                    format!("frame `{}` is declared twice", f.name.text),
                    f.name.span,
                    first_span,
                    "declared",
                    "merge the two declarations or rename one",
                ));
                continue;
            }
            let id = self.kb.frames.len();
            Arc::make_mut(&mut self.kb.frame_ids).insert(f.name.text.clone(), id);
            Arc::make_mut(&mut self.kb.frames).push(Frame {
                name: f.name.text.clone(),
                parents: Vec::new(),
                slots: Vec::new(),
                ancestry: Vec::new(),
                span: f.name.span,
            });
            decls.push((id, f));
        }
        for (id, f) in &decls {
            let mut parents = Vec::new();
            for p in &f.parents {
                if let Some(pid) = self.resolve_frame(p, "a parent") {
                    if parents.contains(&pid) {
                        self.report(
                            Diagnostic::warning("W0302", format!("parent `{}` is listed twice", p.text), p.span)
                                .with_label("listed again here")
                                .with_help("remove the repetition"),
                        );
                    } else {
                        parents.push(pid);
                    }
                }
            }
            Arc::make_mut(&mut self.kb.frames)[*id].parents = parents;
        }
        self.break_inheritance_cycles(&decls.iter().map(|(id, f)| (*id, f.span)).collect::<Vec<_>>());
        for id in 0..self.kb.frames.len() {
            let ancestry = self.ancestry(id);
            Arc::make_mut(&mut self.kb.frames)[id].ancestry = ancestry;
        }
    }

    /// Finds cycles of `ako`, reports each, and cuts the edge that closes it.
    fn break_inheritance_cycles(&mut self, decls: &[(FrameId, Span)]) {
        let edges: Vec<Vec<usize>> = self.kb.frames.iter().map(|f| f.parents.clone()).collect();
        let mut cut: Vec<(FrameId, usize)> = Vec::new();
        for cycle in super::graph::cycles(&edges, decls.iter().map(|(id, _)| *id)) {
            let last = *cycle.nodes.last().expect("a cycle has a node");
            let closing = edges[last][cycle.closing];
            let mut path: Vec<&str> = cycle.nodes.iter().map(|&g| self.kb.frames[g].name.as_str()).collect();
            path.push(&self.kb.frames[closing].name);
            let message = format!("inheritance cycle: {}", path.join(" ako "));
            let label = format!("this frame's parent `{}` descends from it", self.kb.frames[closing].name);
            let span = self.kb.frames[last].span;
            self.report(
                Diagnostic::error("E0202", message, span)
                    .with_label(label)
                    .with_help("a frame cannot be its own ancestor; remove one `ako` link of the cycle"),
            );
            cut.push((last, cycle.closing));
        }
        // Later indices first, so earlier ones stay valid.
        cut.sort_by(|a, b| b.cmp(a));
        for (f, i) in cut {
            Arc::make_mut(&mut self.kb.frames)[f].parents.remove(i);
        }
    }

    /// Depth first, left to right, each ancestor once.
    fn ancestry(&self, id: FrameId) -> Vec<FrameId> {
        let mut out = Vec::new();
        let mut stack = vec![id];
        while let Some(f) = stack.pop() {
            if out.contains(&f) {
                continue;
            }
            out.push(f);
            for &p in self.kb.frames[f].parents.iter().rev() {
                stack.push(p);
            }
        }
        if id != 0 && !out.contains(&0) {
            out.push(0);
        }
        out
    }

    pub(crate) fn declare_slots(&mut self) {
        let program = self.program;
        for item in &program.items {
            let Item::Frame(f) = item else { continue };
            let Some(&id) = self.kb.frame_ids.get(&f.name.text) else {
                continue;
            };
            if self.kb.frames[id].span != f.name.span {
                continue; // a second declaration, already reported
            }
            let mut slots: Vec<Slot> = Vec::new();
            for decl in &f.slots {
                if let Some(first) = slots.iter().find(|s| s.name == decl.name.text) {
                    let first_span = first.span;
                    self.report(Diagnostic::twice(
                        "E0203",
                        format!("slot `{}` is declared twice in `{}`", decl.name.text, f.name.text),
                        decl.name.span,
                        first_span,
                        "declared",
                        "merge the facets into one declaration",
                    ));
                    continue;
                }
                let slot = self.slot(id, decl);
                slots.push(slot);
            }
            Arc::make_mut(&mut self.kb.frames)[id].slots = slots;
        }
    }

    fn slot(&mut self, frame: FrameId, decl: &ast::SlotDecl) -> Slot {
        let mut slot = Slot {
            name: decl.name.text.clone(),
            params: Vec::new(),
            range: Range::Any,
            default: None,
            rule: None,
            cache: false,
            multivalued: false,
            help: None,
            rdr_slots: None,
            daemons: Vec::new(),
            span: decl.name.span,
        };
        for p in &decl.params {
            if slot.params.iter().any(|(v, _)| *v == p.var.text) {
                self.report(
                    Diagnostic::error("E0271", format!("parameter `{}` is declared twice", p.var.text), p.var.span)
                        .with_label("repeated here")
                        .with_help("give each parameter its own name"),
                );
                continue;
            }
            if let Some(pf) = self.resolve_frame(&p.frame, "the type of a parameter") {
                slot.params.push((p.var.text.clone(), pf));
            }
        }
        let mut seen: Vec<(&str, Span)> = Vec::new();
        for facet in &decl.facets {
            if let FacetKind::Unknown(name) = &facet.kind {
                let suggestion = did_you_mean(&name.text, name.span, FACET_WORDS.iter().map(|(w, _)| *w));
                self.report(
                    Diagnostic::error("E0204", format!("unknown facet `{}`", name.text), name.span)
                        .with_label("not a facet")
                        .with_help("facets are range, default, if_needed, cache, if_new, if_added, if_replaced, if_removed, help and multivalued; a slot declaration needs `:` after its name")
                        .with_suggestion(suggestion),
                );
                continue;
            }
            let word = facet.kind.keyword();
            if let Some((_, first)) = seen.iter().find(|(w, _)| *w == word) {
                self.report(Diagnostic::twice(
                    "E0205",
                    format!("facet `{word}` is given twice for slot `{}`", decl.name.text),
                    facet.keyword,
                    *first,
                    "given",
                    "keep one of them",
                ));
                continue;
            }
            seen.push((word, facet.keyword));
            match &facet.kind {
                FacetKind::Range(r) => slot.range = self.range(r),
                FacetKind::Cache(b) => slot.cache = *b,
                FacetKind::Multivalued(b) => slot.multivalued = *b,
                FacetKind::Help(text) => slot.help = Some(text.clone()),
                FacetKind::Daemon(kind, action) => {
                    let rdr = self.daemon(frame, decl, *kind, action);
                    if rdr.is_some() {
                        slot.rdr_slots = rdr.flatten();
                    }
                    slot.daemons.push((*kind, action.clone()));
                }
                FacetKind::Default(_) | FacetKind::IfNeeded(_) | FacetKind::Unknown(_) | FacetKind::Error => {}
            }
        }
        // `default` is checked once the range is known, whatever the order of the facets.
        for facet in &decl.facets {
            if let FacetKind::Default(t) = &facet.kind {
                if let Some(v) = self.value(t, &slot, "the default") {
                    slot.default = Some(v);
                }
            }
        }
        let has_rule = decl.facets.iter().any(|f| matches!(f.kind, FacetKind::IfNeeded(_)));
        if slot.cache && !has_rule {
            if let Some(f) = decl.facets.iter().find(|f| matches!(f.kind, FacetKind::Cache(_))) {
                self.report(
                    Diagnostic::warning(
                        "W0301",
                        format!("`cache true` on slot `{}`, which has no `if_needed`", decl.name.text),
                        f.span,
                    )
                    .with_label("nothing is computed, so nothing is cached")
                    .with_help("remove `cache`, or add an `if_needed` rule"),
                );
            }
        }
        slot
    }

    fn range(&mut self, r: &RangeSpec) -> Range {
        match r {
            RangeSpec::Enum(values, _) => {
                let mut out: Vec<String> = Vec::new();
                for v in values {
                    if out.contains(&v.text) {
                        self.report(
                            Diagnostic::error("E0207", format!("`{}` is listed twice in the range", v.text), v.span)
                                .with_label("repeated here")
                                .with_help("list each value once"),
                        );
                    } else {
                        out.push(v.text.clone());
                    }
                }
                Range::Enum(std::sync::Arc::new(out))
            }
            RangeSpec::Number(_) => Range::Number,
            RangeSpec::Integer(_) => Range::Integer,
            RangeSpec::Interval { lo, hi, span } => {
                if lo > hi {
                    self.report(
                        Diagnostic::error("E0206", format!("empty range: {lo} is greater than {hi}"), *span)
                            .with_label("no number lies in this range")
                            .with_help(format!("write `{hi} .. {lo}`")),
                    );
                }
                Range::Interval(*lo, *hi)
            }
            RangeSpec::Frame(name) => {
                self.resolve_frame(name, "the range of a slot").map(Range::Frame).unwrap_or(Range::Any)
            }
        }
    }

    /// Checks a daemon's action. Gives `Some(slots)` for `rdr_frame`.
    fn daemon(
        &mut self,
        frame: FrameId,
        decl: &ast::SlotDecl,
        kind: ast::DaemonKind,
        action: &Term,
    ) -> Option<Option<Vec<String>>> {
        let (name, args) = match action {
            Term::Atom(n) => (n, &[][..]),
            Term::Compound { functor, args, .. } => (functor, &args[..]),
            other => {
                self.report(
                    Diagnostic::error(
                        "E0260",
                        format!("the `{}` daemon must call a built-in", kind.keyword()),
                        other.span(),
                    )
                    .with_label("not a call")
                    .with_help(format!(
                        "for example `{} rdr_frame([{}])`",
                        kind.keyword(),
                        decl.name.text
                    )),
                );
                return None;
            }
        };
        let Some(b) = builtin(&name.text) else {
            let suggestion = did_you_mean(&name.text, name.span, BUILTINS.iter().map(|b| b.name));
            self.report(
                Diagnostic::error("E0260", format!("unknown built-in `{}`", name.text), name.span)
                    .with_label("no built-in of this name")
                    .with_help(format!(
                        "the built-ins are {}",
                        BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
                    ))
                    .with_suggestion(suggestion),
            );
            return None;
        };
        if !b.arity.accepts(args.len()) {
            self.report(
                Diagnostic::error(
                    "E0262",
                    format!("`{}` takes {}, not {}", b.name, b.arity, args.len()),
                    action.span(),
                )
                .with_label("wrong number of arguments")
                .with_help(format!("write `{}`", b.signature)),
            );
            return None;
        }
        if b.name != "rdr_frame" {
            return None;
        }
        let Some(arg) = args.first() else {
            return Some(None);
        };
        let Term::List(items, _) = arg else {
            self.report(
                Diagnostic::error("E0261", "`rdr_frame` takes a list of slot names", arg.span())
                    .with_label("not a list")
                    .with_help(format!("write `rdr_frame([{}])`", decl.name.text)),
            );
            return Some(None);
        };
        let mut slots = Vec::new();
        for item in items {
            let Term::Atom(n) = item else {
                self.report(
                    Diagnostic::error("E0261", "`rdr_frame` lists slot names", item.span())
                        .with_label("not a slot name")
                        .with_help("write the names of slots of this frame"),
                );
                continue;
            };
            let known = self.kb.frames[frame]
                .ancestry
                .iter()
                .any(|&f| self.kb.frames[f].slots.iter().any(|s| s.name == n.text))
                || self.own_slot_names(frame).contains(&n.text.as_str());
            if !known {
                let names = self.own_slot_names(frame);
                let suggestion = did_you_mean(&n.text, n.span, names.clone());
                self.report(
                    Diagnostic::error(
                        "E0261",
                        format!("`rdr_frame` names `{}`, which is no slot of `{}`", n.text, self.kb.frames[frame].name),
                        n.span,
                    )
                    .with_label("unknown slot")
                    .with_suggestion(suggestion),
                );
                continue;
            }
            slots.push(n.text.clone());
        }
        Some(if slots.is_empty() { None } else { Some(slots) })
    }

    /// Names of the slots a frame declares or inherits, straight from the source (slots of
    /// later frames may not be in the knowledge base yet).
    pub(crate) fn own_slot_names(&self, frame: FrameId) -> Vec<&str> {
        let mut out = Vec::new();
        for &f in &self.kb.frames[frame].ancestry {
            let name = &self.kb.frames[f].name;
            for item in &self.program.items {
                if let Item::Frame(d) = item {
                    if &d.name.text == name {
                        out.extend(d.slots.iter().map(|s| s.name.text.as_str()));
                    }
                }
            }
        }
        out
    }

    /// Checks a value given for a slot (an instance value or a default) against its range.
    pub(crate) fn value(&mut self, t: &Term, slot: &Slot, what: &str) -> Option<Value> {
        if let (Term::List(items, _), true) = (t, slot.multivalued) {
            let values: Option<Vec<Value>> = items.iter().map(|i| self.value(i, slot, what)).collect();
            return values.map(Value::List);
        }
        match (&slot.range, t) {
            (Range::Any, t) => Some(term_value(t)),
            (Range::Enum(values), t) => self.enum_value(t, values, slot, what),
            (Range::Number | Range::Integer | Range::Interval(..), Term::Number(n, span)) => {
                self.number_value(*n, *span, slot)
            }
            (Range::Number | Range::Integer | Range::Interval(..), other) => {
                self.report(
                    Diagnostic::error(
                        "E0212",
                        format!("slot `{}` holds numbers, not {}", slot.name, describe(other)),
                        other.span(),
                    )
                    .with_label(format!("{what} must be a number"))
                    .with_help_opt(slot.help.clone()),
                );
                None
            }
            (Range::Frame(f), Term::Atom(a)) => self.instance_value(a, *f, slot),
            (Range::Frame(f), other) => {
                let name = self.kb.frames[*f].name.clone();
                self.report(
                    Diagnostic::error(
                        "E0215",
                        format!("slot `{}` refers to an instance of `{name}`, not {}", slot.name, describe(other)),
                        other.span(),
                    )
                    .with_label("not an instance name")
                    .with_help_opt(slot.help.clone()),
                );
                None
            }
        }
    }

    /// A value of an enumerated slot: one of its names.
    fn enum_value(&mut self, t: &Term, values: &[String], slot: &Slot, what: &str) -> Option<Value> {
        let (message, suggestion) = match t {
            Term::Atom(a) if values.contains(&a.text) => return Some(Value::Atom(a.text.clone())),
            Term::Atom(a) => (
                format!("`{}` is not in the range of slot `{}`", a.text, slot.name),
                did_you_mean(&a.text, a.span, values.iter().map(String::as_str)),
            ),
            other => {
                (format!("slot `{}` holds one of [{}], not {}", slot.name, values.join(", "), describe(other)), None)
            }
        };
        self.report(
            Diagnostic::error("E0211", message, t.span())
                .with_label(format!("{what} must be one of [{}]", values.join(", ")))
                .with_suggestion(suggestion)
                .with_help_opt(slot.help.clone()),
        );
        None
    }

    /// A value of a numeric slot: an integer where it holds integers, inside its interval.
    fn number_value(&mut self, n: f64, span: Span, slot: &Slot) -> Option<Value> {
        let help_text = slot.help.clone();
        if let Range::Integer = slot.range {
            if n.fract() != 0.0 {
                self.report(
                    Diagnostic::error("E0214", format!("slot `{}` holds integers, not {n}", slot.name), span)
                        .with_label("not an integer")
                        .with_help_opt(help_text.or_else(|| Some(format!("write {}", n.round())))),
                );
                return None;
            }
        }
        if let Range::Interval(lo, hi) = slot.range {
            if n < lo || n > hi {
                self.report(
                    Diagnostic::error(
                        "E0213",
                        format!("{n} is outside the range {lo} .. {hi} of slot `{}`", slot.name),
                        span,
                    )
                    .with_label(format!("must lie in {lo} .. {hi}"))
                    .with_help_opt(help_text.or_else(|| Some(format!("give a number from {lo} to {hi}")))),
                );
                return None;
            }
        }
        Some(Value::Number(n))
    }

    /// A value of a slot that refers to instances of `frame`: the name of one.
    fn instance_value(&mut self, a: &ast::Name, frame: FrameId, slot: &Slot) -> Option<Value> {
        let help_text = slot.help.clone();
        match self.kb.instance(&a.text) {
            Some(i) if self.kb.instance_is_a(i, frame) => Some(Value::Ref(a.text.clone())),
            Some(_) => {
                self.report(
                    Diagnostic::error(
                        "E0215",
                        format!("`{}` is not an instance of `{}`", a.text, self.kb.frames[frame].name),
                        a.span,
                    )
                    .with_label(format!("slot `{}` refers to a `{}`", slot.name, self.kb.frames[frame].name))
                    .with_help_opt(help_text),
                );
                None
            }
            None => {
                let names: Vec<&str> = self.kb.instance_ids.keys().map(String::as_str).collect();
                let suggestion = did_you_mean(&a.text, a.span, names);
                self.report(
                    Diagnostic::error("E0215", format!("no instance named `{}`", a.text), a.span)
                        .with_label(format!(
                            "slot `{}` refers to an instance of `{}`",
                            slot.name, self.kb.frames[frame].name
                        ))
                        .with_help_opt(help_text)
                        .with_suggestion(suggestion),
                );
                None
            }
        }
    }
}

/// A value for an untyped slot.
pub(crate) fn term_value(t: &Term) -> Value {
    match t {
        Term::Atom(n) | Term::Var(n) => Value::Atom(n.text.clone()),
        Term::Number(n, _) => Value::Number(*n),
        Term::Str(s, _) => Value::Str(s.clone()),
        Term::Compound { functor, args, .. } => {
            Value::Term(functor.text.clone(), args.iter().map(term_value).collect())
        }
        Term::List(items, _) => Value::List(items.iter().map(term_value).collect()),
    }
}

pub(crate) fn describe(t: &Term) -> String {
    match t {
        Term::Atom(n) => format!("the name `{}`", n.text),
        Term::Var(n) => format!("the variable `{}`", n.text),
        Term::Number(n, _) => format!("the number {n}"),
        Term::Str(..) => "a string".to_string(),
        Term::Compound { functor, .. } => format!("the term `{}(...)`", functor.text),
        Term::List(..) => "a list".to_string(),
    }
}
