//! Ahead-of-time decision functions: an object file of C-ABI functions (cranelift-object) and
//! a C header that describes them: the column layout of each function's inputs and the codes
//! of every enumerated value.

use crate::ir::{self, ColumnKind, Decision, Source, TermArg};
use crate::jit::translate::{self, Entry};
use crate::jit::Form;
use crate::kb::KnowledgeBase;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_module::{default_libcall_names, Linkage, Module};
use cranelift_object::{ObjectBuilder, ObjectModule};
use std::fmt::Write;

/// What `fsc build` produces.
pub struct Artifact {
    pub object: Vec<u8>,
    pub header: String,
    /// Rule sets left out, with the reason (they have no native form yet).
    pub skipped: Vec<(String, String)>,
    pub decisions: Vec<Decision>,
}

/// A C identifier from FrameScript names.
fn c_name(parts: &[&str]) -> String {
    parts.join("_").chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect()
}

/// The names of the two functions of a decision.
pub fn symbols(kb: &KnowledgeBase, d: &Decision) -> (String, String) {
    let base = c_name(&["fs", &kb.frames[d.frame].name, &d.slot]);
    (format!("{base}_batch"), format!("{base}_one"))
}

/// Every rule set of the knowledge base that has a native form, in frame order, each followed
/// by the tests of its `exists` (decisions over the other frame's table, named
/// `for_FRAME_SLOT_existsK`).
pub fn decisions(kb: &KnowledgeBase) -> (Vec<Decision>, Vec<(String, String)>) {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for (f, frame) in kb.frames.iter().enumerate() {
        for slot in &frame.slots {
            if slot.rule.is_none() {
                continue;
            }
            match ir::lower(kb, f, &slot.name) {
                Ok(d) => {
                    for (k, w) in d.witnesses.iter().enumerate() {
                        let mut test = (*w.test).clone();
                        test.slot = format!("for_{}_{}_exists{}", frame.name, slot.name, k + 1);
                        out.push(test);
                    }
                    out.push(d);
                }
                Err(e) => skipped.push((format!("{}.{}", frame.name, slot.name), e.to_string())),
            }
        }
    }
    (out, skipped)
}

/// Why an object file could not be built: Cranelift refused a setting or the host, or could
/// not compile or write a function. The message is Cranelift's own.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ObjectError(pub String);

fn cranelift(e: impl std::fmt::Display) -> ObjectError {
    ObjectError(e.to_string())
}

pub fn build(kb: &KnowledgeBase, source_name: &str) -> Result<Artifact, ObjectError> {
    let (decisions, skipped) = decisions(kb);
    let mut flags = settings::builder();
    flags.set("opt_level", "speed").map_err(cranelift)?;
    // Position-independent, so the object links into PIE executables and shared libraries.
    flags.set("is_pic", "true").map_err(cranelift)?;
    let isa = cranelift_native::builder().map_err(cranelift)?.finish(settings::Flags::new(flags)).map_err(cranelift)?;
    let builder = ObjectBuilder::new(isa, "framescript", default_libcall_names()).map_err(cranelift)?;
    let mut module = ObjectModule::new(builder);
    let mut ctx = module.make_context();
    let mut fctx = cranelift_frontend::FunctionBuilderContext::new();
    for d in &decisions {
        let (batch, one) = symbols(kb, d);
        for (entry, form, name) in
            [(Entry::Batch { scalar_tail: true }, Form::choose(d), batch), (Entry::One, Form::choose_single(d), one)]
        {
            translate::function(&mut module, &mut ctx, &mut fctx, d, form, entry);
            let id = module.declare_function(&name, Linkage::Export, &ctx.func.signature).map_err(cranelift)?;
            module.define_function(id, &mut ctx).map_err(|e| ObjectError(format!("{e:?}")))?;
            module.clear_context(&mut ctx);
        }
    }
    let object = module.finish().emit().map_err(cranelift)?;
    let header = header(kb, &decisions, source_name);
    Ok(Artifact { object, header, skipped, decisions })
}

fn header(kb: &KnowledgeBase, decisions: &[Decision], source_name: &str) -> String {
    let guard = c_name(&["FRAMESCRIPT", source_name]).to_uppercase();
    let mut h = String::new();
    let _ = writeln!(h, "/* Decision functions compiled by fsc from {source_name}. Do not edit. */");
    let _ = writeln!(h, "#ifndef {guard}_H\n#define {guard}_H\n\n#include <stdint.h>\n");
    let _ = writeln!(h, "#ifdef __cplusplus\nextern \"C\" {{\n#endif\n");
    let _ = writeln!(
        h,
        "/* The code of \"no value\" in a code column and in an output. A number column holds NaN for no value. */"
    );
    let _ = writeln!(h, "#define FS_MISSING {}\n", ir::MISSING);
    for d in decisions {
        let frame = &kb.frames[d.frame].name;
        let (batch, one) = symbols(kb, d);
        let rules = if d.rules.len() == 1 { "1 rule".to_string() } else { format!("{} rules", d.rules.len()) };
        let _ = writeln!(h, "/* {frame}.{slot}: {rules}. */", slot = d.slot);
        let _ = writeln!(h, "enum {} {{", c_name(&["fs", frame, &d.slot]));
        for (i, v) in d.outputs.iter().enumerate() {
            let _ = writeln!(h, "    {} = {i},", c_name(&["FS", frame, &d.slot, v]).to_uppercase());
        }
        for (j, t) in d.terms.iter().enumerate() {
            let args: Vec<String> = t
                .args
                .iter()
                .map(|a| match a {
                    TermArg::Witness(k) => format!("the instance `exists` number {} found", k + 1),
                    TermArg::Value(v) => v.to_string(),
                })
                .collect();
            let (name, text) = match &t.functor {
                Some(functor) => (functor.as_str(), format!("{functor}({})", args.join(", "))),
                None => ("value", args.concat()),
            };
            let _ = writeln!(
                h,
                "    {} = {}, /* {text} */",
                c_name(&["FS", frame, &d.slot, name, &format!("term{j}")]).to_uppercase(),
                d.outputs.len() + j,
            );
        }
        let _ = writeln!(h, "}};");
        let _ = writeln!(h, "/* Inputs: `columns[k]` points at row 0 of column k.");
        for (k, input) in d.inputs.iter().enumerate() {
            let what = match (&input.source, &input.kind) {
                (Source::IsA { param, frame: f }, _) => format!(
                    "const uint8_t *, 1 where parameter {} is a `{}` (or an instance of one), else 0",
                    param + 1,
                    kb.frames[*f].name
                ),
                (Source::Exists(k), _) => format!(
                    "const uint8_t *, 1 where some live `{}` passes fs_{}_for_{}_{}_exists{}, else 0",
                    kb.frames[d.witnesses[*k].frame].name,
                    kb.frames[d.witnesses[*k].frame].name,
                    frame,
                    d.slot,
                    k + 1
                ),
                (Source::Slot, kind) => column_type(kind),
                (Source::Of { via }, kind) => {
                    let mut path = input.slot.clone();
                    for r in via.iter().skip(1).rev() {
                        let _ = write!(path, " of {r}");
                    }
                    let _ = write!(path, " of this {}", via[0]);
                    format!("{}, `{path}`: its value at the instance reached", column_type(kind))
                }
            };
            let decided = if input.decided {
                format!(
                    " (decided by rules: where no value is stated, fill it with fs_{frame}_{}_batch first)",
                    input.slot
                )
            } else if let Some(v) = &input.default {
                format!(" (where no value is stated, the default {v})")
            } else {
                String::new()
            };
            let _ = writeln!(h, " *   [{k}] {}: {what}{decided}", input.slot);
        }
        let _ = writeln!(h, " * Output: the code of the value, FS_MISSING for none. */");
        let _ = writeln!(h, "void {batch}(const void *const *columns, uint64_t rows, uint8_t *out);");
        let _ = writeln!(h, "uint8_t {one}(const void *const *columns, uint64_t row);\n");
    }
    let _ = writeln!(h, "#ifdef __cplusplus\n}}\n#endif\n\n#endif");
    h
}

/// The C type of a slot's column, with the codes of an enumerated one.
fn column_type(kind: &ColumnKind) -> String {
    match kind {
        ColumnKind::Code(values) => {
            let codes: Vec<String> = values.iter().enumerate().map(|(i, v)| format!("{v}={i}")).collect();
            format!("const uint8_t *, codes {}", codes.join(" "))
        }
        ColumnKind::Number => "const double *".to_string(),
    }
}
