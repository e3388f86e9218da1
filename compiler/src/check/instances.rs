//! Instance frames and cornerstone cases: names, frames, and every value against its range.

use super::checker::Checker;
use super::suggest::did_you_mean;
use crate::diagnostic::Diagnostic;
use crate::kb::Instance;
use crate::syntax::ast::{InstanceKind, Item};
use std::sync::Arc;

impl Checker<'_> {
    /// Names of live instances first, so values and rules may refer to any of them.
    pub(crate) fn declare_instances(&mut self) {
        let program = self.program;
        for item in &program.items {
            let Item::Instance(i) = item else { continue };
            if i.kind != InstanceKind::Frame {
                continue;
            }
            if let Some(&first) = self.kb.instance_ids.get(&i.id.text) {
                let first_span = self.kb.instances[first].span;
                self.report(Diagnostic::twice(
                    "E0250",
                    format!("instance `{}` is declared twice", i.id.text),
                    i.id.span,
                    first_span,
                    "declared",
                    "give each instance its own name",
                ));
                continue;
            }
            let id = self.kb.instances.len();
            // Its frames too (unknown ones are reported when its values are checked), so that
            // a reference to an instance declared further down knows what it refers to.
            let frames = i.parents.iter().filter_map(|p| self.kb.frame(&p.text)).collect();
            std::sync::Arc::make_mut(&mut self.kb.instance_ids).insert(i.id.text.clone(), id);
            std::sync::Arc::make_mut(&mut self.kb.instances).push(Instance {
                name: i.id.text.clone(),
                frames,
                values: Vec::new(),
                span: i.id.span,
            });
        }
    }

    pub(crate) fn check_instances(&mut self) {
        let program = self.program;
        for item in &program.items {
            let Item::Instance(decl) = item else { continue };
            let mut frames = Vec::new();
            for p in &decl.parents {
                if let Some(f) = self.resolve_frame(p, "the frame of an instance") {
                    frames.push(f);
                }
            }
            let mut instance = Instance { name: decl.id.text.clone(), frames, values: Vec::new(), span: decl.id.span };
            if decl.kind == InstanceKind::Case && self.kb.cases.iter().any(|c| c.name == decl.id.text) {
                self.report(
                    Diagnostic::error("E0250", format!("case `{}` is declared twice", decl.id.text), decl.id.span)
                        .with_label("declared again here")
                        .with_help("give each cornerstone case its own name"),
                );
                continue;
            }
            for (key, term) in &decl.values {
                if let Some((first, _)) = decl.values.iter().find(|(k, _)| k.text == key.text) {
                    if first.span != key.span {
                        self.report(Diagnostic::twice(
                            "E0252",
                            format!("slot `{}` is given twice", key.text),
                            key.span,
                            first.span,
                            "given",
                            "keep one value",
                        ));
                        continue;
                    }
                }
                if instance.frames.is_empty() {
                    continue;
                }
                let Some((_, slot)) = self.kb.instance_slot(&instance, &key.text) else {
                    let mut names = Vec::new();
                    for &f in &instance.frames {
                        names.extend(self.kb.visible_slots(f).into_iter().map(|(_, s)| s.name.clone()));
                    }
                    let suggestion = did_you_mean(&key.text, key.span, names.iter().map(String::as_str));
                    let frames: Vec<&str> = instance.frames.iter().map(|&f| self.kb.frames[f].name.as_str()).collect();
                    self.report(
                        Diagnostic::error(
                            "E0210",
                            format!("`{}` has no slot `{}`", frames.join(", "), key.text),
                            key.span,
                        )
                        .with_label("unknown slot")
                        .with_suggestion(suggestion),
                    );
                    continue;
                };
                let slot = slot.clone();
                let what = format!("the value of `{}`", key.text);
                if let Some(v) = self.value(term, &slot, &what) {
                    instance.values.push((key.text.clone(), v));
                }
            }
            match decl.kind {
                InstanceKind::Frame => {
                    if let Some(&id) = self.kb.instance_ids.get(&decl.id.text) {
                        if self.kb.instances[id].span == decl.id.span {
                            std::sync::Arc::make_mut(&mut self.kb.instances)[id] = instance;
                        }
                    }
                }
                InstanceKind::Case => Arc::make_mut(&mut self.kb.cases).push(instance),
            }
        }
    }
}
