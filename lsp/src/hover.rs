//! What hovering shows: a frame's parents and slots; a slot's range, help, facets and the
//! frame that declares it; the ranges that admit a value; a rule's number and its cornerstone
//! case; an instance's slots with their values and what decided each, through the reference
//! interpreter.

use crate::document::Document;
use crate::index::Symbol;
use framescript::interp::{Interpreter, Source};
use framescript::kb::{FrameId, Instance, KnowledgeBase, Range as SlotRange, Slot};
use framescript::syntax::ast::{InstanceKind, Item};

/// Markdown for the thing at a byte offset.
pub fn hover(doc: &Document, offset: usize) -> Option<String> {
    let kb = &doc.checked.kb;
    if let Some(at) = doc.index.at(offset) {
        if let Some(text) = instance_key(doc, offset) {
            return Some(text);
        }
        return match &at.symbol {
            Symbol::Frame(name) => kb.frame(name).map(|f| frame(kb, f)),
            Symbol::Slot { frame, slot: name } => {
                let f = kb.frame(frame)?;
                let (_, decl) = kb.slot(f, name)?;
                Some(slot(kb, f, decl))
            }
            Symbol::Value(v) => Some(value(kb, v)),
            Symbol::Instance(name) => kb.instance(name).map(|i| instance(kb, i, "instance")),
            Symbol::Case(name) => Some(match kb.case(name) {
                Some(c) => instance(kb, c, "cornerstone case"),
                None => format!("cornerstone case `{name}`: no `case` declares it, so it stands for an empty case"),
            }),
        };
    }
    let site = doc.index.rule_at(offset)?;
    let f = kb.frame(&site.frame)?;
    let (_, decl) = kb.slot(f, &site.slot)?;
    let info = decl.rule.as_ref()?.rules.get(site.index)?;
    let mut out = format!(
        "rule {} of `{}.{}`, as explanations number it\n\n```framescript\n{}\n```",
        info.number, site.frame, site.slot, info.text
    );
    match &info.cornerstone {
        Some(name) => match kb.case(name) {
            Some(case) => out.push_str(&format!("\n\ncornerstone case `{name}`:\n\n{}", values(&case.values))),
            None => out.push_str(&format!("\n\ncornerstone case `{name}`: an empty case (no `case` declares it)")),
        },
        None => out.push_str("\n\nno cornerstone case (its `because` names none)"),
    }
    Some(out)
}

fn frame(kb: &KnowledgeBase, f: FrameId) -> String {
    let frame = &kb.frames[f];
    let parents: Vec<&str> = frame.parents.iter().map(|&p| kb.frames[p].name.as_str()).collect();
    let mut out = format!("frame `{}`", frame.name);
    if !parents.is_empty() {
        out.push_str(&format!(" ako {}", parents.join(", ")));
    }
    let slots = kb.visible_slots(f);
    if !slots.is_empty() {
        out.push_str("\n\n| slot | range | from |\n|---|---|---|");
        for (from, s) in slots {
            out.push_str(&format!("\n| `{}` | {} | `{}` |", s.name, s.range.text(kb), kb.frames[from].name));
        }
    }
    out
}

fn slot(kb: &KnowledgeBase, declared: FrameId, s: &Slot) -> String {
    let mut out = format!("slot `{}` of `{}`", s.name, kb.frames[declared].name);
    if !s.params.is_empty() {
        let params: Vec<String> = s.params.iter().map(|(v, f)| format!("{v}: {}", kb.frames[*f].name)).collect();
        out = format!("slot `{}({})` of `{}`", s.name, params.join(", "), kb.frames[declared].name);
    }
    out.push_str(&format!("\n\nrange: {}", s.range.phrase(kb)));
    if let Some(help) = &s.help {
        out.push_str(&format!("\n\nhelp: {help}"));
    }
    let mut facets = Vec::new();
    if let Some(d) = &s.default {
        facets.push(format!("`default {d}`"));
    }
    if let Some(rules) = &s.rule {
        facets.push(format!(
            "`if_needed`, {} rule{}",
            rules.rules.len(),
            if rules.rules.len() == 1 { "" } else { "s" }
        ));
    }
    if s.cache {
        facets.push("`cache true`".into());
    }
    if s.multivalued {
        facets.push("`multivalued true`".into());
    }
    for (kind, action) in &s.daemons {
        facets.push(format!("`{} {}`", kind.keyword(), framescript::format::term(action)));
    }
    if !facets.is_empty() {
        out.push_str(&format!("\n\nfacets: {}", facets.join(", ")));
    }
    out
}

fn value(kb: &KnowledgeBase, v: &str) -> String {
    let mut ranges = Vec::new();
    for frame in kb.frames.iter() {
        for s in &frame.slots {
            if matches!(&s.range, SlotRange::Enum(vs) if vs.iter().any(|x| x == v)) {
                ranges.push(format!("- `{}.{}`: {}", frame.name, s.name, s.range.text(kb)));
            }
        }
    }
    format!("value `{v}`, admitted by\n\n{}", ranges.join("\n"))
}

fn values(vs: &[(String, framescript::kb::Value)]) -> String {
    if vs.is_empty() {
        return "no slot values".into();
    }
    vs.iter().map(|(s, v)| format!("- `{s}`: `{v}`")).collect::<Vec<_>>().join("\n")
}

/// An instance's every slot: its value now and what gave it.
fn instance(kb: &KnowledgeBase, i: &Instance, what: &str) -> String {
    let frames: Vec<&str> = i.frames.iter().map(|&f| kb.frames[f].name.as_str()).collect();
    let mut out = format!("{what} `{}` of [{}]", i.name, frames.join(", "));
    let interp = Interpreter::new(kb);
    let mut seen = Vec::new();
    let mut rows = Vec::new();
    for &f in &i.frames {
        for (_, s) in kb.visible_slots(f) {
            if seen.contains(&s.name) || !s.params.is_empty() {
                continue;
            }
            seen.push(s.name.clone());
            rows.push(format!("\n| `{}` | {} |", s.name, decided(kb, &interp, i, &s.name)));
        }
    }
    if !rows.is_empty() {
        out.push_str("\n\n| slot | value |\n|---|---|");
        out.extend(rows);
    }
    out
}

/// A slot's value as the interpreter reads it, and where it came from.
fn decided(kb: &KnowledgeBase, interp: &Interpreter, i: &Instance, slot: &str) -> String {
    let Ok(d) = interp.query(i, slot, &[]) else { return "—".into() };
    let value = d.value.as_ref().map_or("no value".to_string(), |v| format!("`{v}`"));
    match d.source {
        Source::Stored => format!("{value}, stored"),
        Source::Default => format!("{value}, the default"),
        Source::Missing => value,
        Source::Rule => {
            let fired = d.trace.as_ref().and_then(|t| t.fired);
            let rule = kb.instance_slot(i, slot).and_then(|(_, s)| s.rule.as_ref()).zip(fired);
            match rule {
                Some((rules, r)) => format!("{value}, by rule {}", rules.rules[r].number),
                None => format!("{value}, by the rules"),
            }
        }
    }
}

/// A slot named in an instance's values: the value stored, and what the rules would decide
/// without it.
fn instance_key(doc: &Document, offset: usize) -> Option<String> {
    let kb = &doc.checked.kb;
    for item in &doc.program.items {
        let Item::Instance(decl) = item else { continue };
        if offset < decl.span.start || offset > decl.span.end {
            continue;
        }
        let (key, _) = decl.values.iter().find(|(k, _)| k.span.start <= offset && offset <= k.span.end)?;
        let instance = match decl.kind {
            InstanceKind::Frame => kb.instance(&decl.id.text),
            InstanceKind::Case => kb.case(&decl.id.text),
        }?;
        let (declared, s) = kb.instance_slot(instance, &key.text)?;
        let mut out = slot(kb, declared, s);
        let interp = Interpreter::new(kb);
        out.push_str(&format!("\n\nin `{}`: {}", instance.name, decided(kb, &interp, instance, &key.text)));
        if s.rule.is_some() {
            let mut without = instance.clone();
            without.values.retain(|(k, _)| k != &key.text);
            out.push_str(&format!("; without it, {}", decided(kb, &interp, &without, &key.text)));
        }
        return Some(out);
    }
    None
}
