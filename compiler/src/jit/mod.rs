//! The Cranelift JIT back end: every lowered rule set ([`crate::ir::Decision`]) becomes two
//! native functions, one deciding a whole batch of instances held in columns and one deciding
//! a single instance. A [`RuleSetVersion`] owns the machine code of one version of a rule base;
//! building a new version leaves the old one untouched, and dropping the last handle of a
//! version frees its code.

mod cost;
mod packed;
pub(crate) mod translate;

pub use crate::ir::Column;
use crate::ir::{Decision, MISSING};
use cranelift_codegen::isa::OwnedTargetIsa;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_codegen::Context;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Linkage, Module, ModuleReloc};
use std::fmt;
use std::sync::LazyLock;

pub use cost::Form;
use translate::Entry;
pub use translate::LANES;

/// The host's instruction set, configured once per process: for run speed ([`Tier::Optimized`]),
/// and for compile speed ([`Tier::Quick`]: no optimiser, single-pass register allocation).
/// `is_pic` is off and libcalls are not colocated, as the JIT's own constructors set.
static FAST_ISA: LazyLock<Result<OwnedTargetIsa, JitError>> = LazyLock::new(|| host_isa(&[("opt_level", "speed")]));
static QUICK_ISA: LazyLock<Result<OwnedTargetIsa, JitError>> =
    LazyLock::new(|| host_isa(&[("opt_level", "none"), ("regalloc_algorithm", "single_pass")]));

fn host_isa(flags: &[(&str, &str)]) -> Result<OwnedTargetIsa, JitError> {
    let codegen = |e: &dyn fmt::Display| JitError::Codegen(e.to_string());
    let mut b = settings::builder();
    for (k, v) in flags.iter().chain(&[
        ("use_colocated_libcalls", "false"),
        ("is_pic", "false"),
        // The IR is well-formed by construction; the tests run the verifier (debug builds).
        ("enable_verifier", if cfg!(debug_assertions) { "true" } else { "false" }),
    ]) {
        b.set(k, v).map_err(|e| codegen(&e))?;
    }
    cranelift_native::builder().map_err(|e| codegen(&e))?.finish(settings::Flags::new(b)).map_err(|e| codegen(&e))
}

/// Rule sets with more tests than this are compiled for compile speed rather than run speed.
pub const HUGE_TESTS: usize = 4096;

/// How much the code generator works on a version. Register allocation dominates compile time
/// (more than half on small rule sets), so a quick version is ready in about half the time and
/// runs 10 to 40% slower: the runtime serves a fresh rule set from a quick version at once and
/// swaps in the optimised one when it is ready.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tier {
    Quick,
    #[default]
    Optimized,
}

/// How to compile a version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// The form of every function; `None` lets the cost model choose per rule set.
    pub form: Option<Form>,
    pub tier: Tier,
    /// Leave out the per-instance entry points (callers that always decide batches save
    /// about a third of the compile time).
    pub batch_only: bool,
}

impl Options {
    pub fn form(form: Form) -> Options {
        Options { form: Some(form), ..Options::default() }
    }

    pub fn quick() -> Options {
        Options { tier: Tier::Quick, ..Options::default() }
    }
}

/// The batch entry point: input column base pointers, the number of instances, the output.
type BatchFn = unsafe extern "C" fn(*const *const u8, u64, *mut u8);
/// The per-instance entry point: input column base pointers, the instance's row.
type SingleFn = unsafe extern "C" fn(*const *const u8, u64) -> u8;

/// Where a column's values start, for compiled code.
fn base(column: &Column) -> *const u8 {
    match column {
        Column::Codes(v) => v.as_ptr(),
        Column::Numbers(v) => v.as_ptr().cast(),
    }
}

/// The rows from `start` on, as one block of [`LANES`] rows padded with "no value".
fn padded_block(column: &Column, start: usize) -> Column {
    match column {
        Column::Codes(v) => {
            let mut block = vec![MISSING; LANES];
            let rest = &v[start.min(v.len())..];
            let n = rest.len().min(LANES);
            block[..n].copy_from_slice(&rest[..n]);
            Column::Codes(block)
        }
        Column::Numbers(v) => {
            let mut block = vec![f64::NAN; LANES];
            let rest = &v[start.min(v.len())..];
            let n = rest.len().min(LANES);
            block[..n].copy_from_slice(&rest[..n]);
            Column::Numbers(block)
        }
    }
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum JitError {
    #[error("code generation failed: {0}")]
    Codegen(String),
    /// The columns given do not match the decision's inputs.
    #[error("wrong input columns: {0}")]
    Columns(String),
}

/// One compiled decision function.
pub struct Compiled {
    pub decision: Decision,
    /// The form of the batch entry point, and of the per-instance one.
    pub form: Form,
    pub single_form: Form,
    batch: BatchFn,
    single: Option<SingleFn>,
}

impl Compiled {
    fn check(&self, columns: &[&Column], rows: usize) -> Result<(), JitError> {
        self.decision.check_columns(columns, rows).map_err(JitError::Columns)
    }

    /// Decides `rows` instances; `out[i]` is the code of instance i's value ([`MISSING`] for none).
    pub fn decide_batch(&self, columns: &[&Column], rows: usize, out: &mut [u8]) -> Result<(), JitError> {
        self.check(columns, rows)?;
        if out.len() < rows {
            return Err(JitError::Columns("the output is shorter than the batch".into()));
        }
        let whole = if self.form == Form::Selecting { rows / LANES * LANES } else { rows };
        let bases: Vec<*const u8> = columns.iter().map(|c| base(c)).collect();
        // SAFETY: the columns match the inputs in kind and hold at least `rows` rows, `out` has
        // room for `rows` codes, and the code lives as long as `self` (owned by its version).
        unsafe { (self.batch)(bases.as_ptr(), whole as u64, out.as_mut_ptr()) };
        if whole < rows {
            // The last partial block of 16 rows, padded with "no value".
            let padded: Vec<Column> = columns.iter().map(|c| padded_block(c, whole)).collect();
            let bases: Vec<*const u8> = padded.iter().map(base).collect();
            let mut block = [MISSING; LANES];
            // SAFETY: every padded column holds exactly LANES rows, as does `block`.
            unsafe { (self.batch)(bases.as_ptr(), LANES as u64, block.as_mut_ptr()) };
            out[whole..rows].copy_from_slice(&block[..rows - whole]);
        }
        Ok(())
    }

    fn single_entry(&self) -> Result<SingleFn, JitError> {
        self.single.ok_or_else(|| JitError::Columns("compiled without per-instance entry points".into()))
    }

    /// Decides the instance at `row`.
    pub fn decide_one(&self, columns: &[&Column], row: usize) -> Result<u8, JitError> {
        self.check(columns, row + 1)?;
        let bases: Vec<*const u8> = columns.iter().map(|c| base(c)).collect();
        // SAFETY: as in `decide_batch`, with `row` inside every column.
        Ok(unsafe { (self.single_entry()?)(bases.as_ptr(), row as u64) })
    }

    /// Decides every row through the per-instance entry point, one call per row (what a
    /// caller deciding instances one at a time pays).
    pub fn decide_each(&self, columns: &[&Column], rows: usize, out: &mut [u8]) -> Result<(), JitError> {
        self.check(columns, rows)?;
        if out.len() < rows {
            return Err(JitError::Columns("the output is shorter than the batch".into()));
        }
        let bases: Vec<*const u8> = columns.iter().map(|c| base(c)).collect();
        let single = self.single_entry()?;
        let (bases, out) = (bases.as_ptr(), &mut out[..rows]);
        // Indexed rather than enumerated: rustc then keeps the loop's five values in
        // callee-saved registers without moving them around each call (7 instructions a row
        // instead of 12).
        #[allow(clippy::needless_range_loop)]
        for row in 0..out.len() {
            // SAFETY: checked above: every column has `rows` rows.
            out[row] = unsafe { single(bases, row as u64) };
        }
        Ok(())
    }

    /// Whether the per-instance entry point opens without a frame (`Some(false)`: with
    /// Cranelift's frame; `None`: not compiled, or neither), for the tests of `define_leaf`.
    #[doc(hidden)]
    #[cfg(target_arch = "x86_64")]
    pub fn single_entry_is_leaf(&self) -> Option<bool> {
        // SAFETY: the code is mapped readable and every entry point is longer than four bytes.
        let start = unsafe { std::ptr::read(self.single? as *const [u8; 4]) };
        match start {
            X64_LEAF_SETUP => Some(true),
            X64_FRAME_SETUP => Some(false),
            _ => None,
        }
    }

    /// The value a code stands for.
    pub fn value_of(&self, code: u8) -> Option<&str> {
        (code != MISSING).then(|| self.decision.outputs.get(code as usize).map(String::as_str)).flatten()
    }
}

/// The compiled functions of one version of a rule base, with the memory that holds them.
pub struct RuleSetVersion {
    functions: Vec<Compiled>,
    /// Only touched again to free it; the mutex makes a version shareable between threads
    /// (the compiled functions are pure and safe to call from any thread).
    module: std::sync::Mutex<Option<JITModule>>,
}

impl RuleSetVersion {
    /// Compiles each decision, choosing its form by the cost model unless `options` says.
    pub fn compile(decisions: Vec<Decision>, options: Options) -> Result<RuleSetVersion, JitError> {
        // Very large rule sets are always compiled quickly: the optimiser and the backtracking
        // register allocator cost more than quadratic time on functions of tens of thousands of
        // blocks, while a long chain gains little from them.
        let largest = decisions.iter().map(|d| d.tests).max().unwrap_or(0);
        let quick = options.tier == Tier::Quick || largest > HUGE_TESTS;
        let isa = if quick { &*QUICK_ISA } else { &*FAST_ISA };
        let isa = isa.as_ref().map_err(JitError::clone)?.clone();
        let builder = JITBuilder::with_isa(isa, default_libcall_names());
        let mut module = JITModule::new(builder);
        let mut ctx = module.make_context();
        let mut fctx = cranelift_frontend::FunctionBuilderContext::new();
        let mut ids = Vec::new();
        for (k, d) in decisions.iter().enumerate() {
            let form = options.form.unwrap_or_else(|| Form::choose(d));
            let single_form = options.form.unwrap_or_else(|| Form::choose_single(d));
            let mut pair = Vec::new();
            let entries: &[(Entry, Form)] = &[(Entry::Batch { scalar_tail: false }, form), (Entry::One, single_form)];
            for &(entry, form) in &entries[..if options.batch_only { 1 } else { 2 }] {
                translate::function(&mut module, &mut ctx, &mut fctx, d, form, entry);
                let name = format!("decide_{k}_{entry:?}");
                let id = module
                    .declare_function(&name, Linkage::Local, &ctx.func.signature)
                    .map_err(|e| JitError::Codegen(e.to_string()))?;
                if entry == Entry::One {
                    define_leaf(&mut module, id, &mut ctx)?;
                } else {
                    module.define_function(id, &mut ctx).map_err(|e| JitError::Codegen(format!("{e:?}")))?;
                }
                module.clear_context(&mut ctx);
                pair.push(id);
            }
            ids.push(((form, single_form), pair));
        }
        module.finalize_definitions().map_err(|e| JitError::Codegen(e.to_string()))?;
        let functions = decisions
            .into_iter()
            .zip(ids)
            .map(|(decision, ((form, single_form), pair))| {
                let batch = module.get_finalized_function(pair[0]);
                let single = pair.get(1).map(|&id| module.get_finalized_function(id));
                // SAFETY: the functions were built with exactly these signatures.
                unsafe {
                    Compiled {
                        decision,
                        form,
                        single_form,
                        batch: std::mem::transmute::<*const u8, BatchFn>(batch),
                        single: single.map(|p| std::mem::transmute::<*const u8, SingleFn>(p)),
                    }
                }
            })
            .collect();
        Ok(RuleSetVersion { functions, module: std::sync::Mutex::new(Some(module)) })
    }

    pub fn function(&self, slot: &str) -> Option<&Compiled> {
        self.functions.iter().find(|c| c.decision.slot == slot)
    }

    pub fn functions(&self) -> &[Compiled] {
        &self.functions
    }
}

/// `push rbp; mov rbp, rsp`, and `mov rsp, rbp; pop rbp; ret`: Cranelift's x64 frame.
const X64_FRAME_SETUP: [u8; 4] = [0x55, 0x48, 0x89, 0xe5];
const X64_FRAME_RETURN: [u8; 5] = [0x48, 0x89, 0xec, 0x5d, 0xc3];
/// What they become in a leaf: a 4-byte `nop`, and `ret` padded with `int3`.
const X64_LEAF_SETUP: [u8; 4] = [0x0f, 0x1f, 0x40, 0x00];
const X64_LEAF_RETURN: [u8; 5] = [0xc3, 0xcc, 0xcc, 0xcc, 0xcc];

/// Defines a per-instance entry point, without a frame where it needs none. Cranelift's x64
/// back end gives every function a frame, leaves that never touch the stack too (no setting
/// turns it off). Called once per instance in a loop, the frame's four instructions store
/// and reload `rbp` on every call, a large share of a small rule set's time (the buildings of
/// `tests/golden/buildings.fs`, a packed table, in `cargo bench --bench rust_backend`).
/// Where the compiled code keeps nothing
/// on the stack (no spill slots, saved registers, calls, relocations or traps), opens with
/// exactly [`X64_FRAME_SETUP`] and closes every return (found by the source location that
/// marks it) with exactly [`X64_FRAME_RETURN`], those bytes are overwritten in place, so that
/// every offset, and so every relative jump and constant reference, stays as it was; `rbp` is
/// not allocatable, so nothing else uses it. Other code is defined as compiled.
fn define_leaf(module: &mut JITModule, id: FuncId, ctx: &mut Context) -> Result<(), JitError> {
    let codegen = |e: &dyn fmt::Debug| JitError::Codegen(format!("{e:?}"));
    if module.isa().name() != "x64" {
        return module.define_function(id, ctx).map_err(|e| codegen(&e));
    }
    ctx.compile(module.isa(), &mut Default::default()).map_err(|e| codegen(&e))?;
    let code = ctx.compiled_code().expect("compiled above");
    let buffer = &code.buffer;
    let mut bytes = buffer.data().to_vec();
    let relocs: Vec<ModuleReloc> =
        buffer.relocs().iter().map(|r| ModuleReloc::from_mach_reloc(r, &ctx.func, id)).collect();
    let returns: Vec<std::ops::Range<usize>> = buffer
        .get_srclocs_sorted()
        .iter()
        .filter(|l| l.loc == translate::return_loc())
        .map(|l| l.start as usize..l.end as usize)
        .collect();
    let leaf = buffer.frame_layout().is_some_and(|f| f.frame_to_fp_offset == 0)
        && relocs.is_empty()
        && buffer.traps().is_empty()
        && buffer.call_sites().next().is_none()
        && bytes.starts_with(&X64_FRAME_SETUP)
        && !returns.is_empty()
        && returns.iter().all(|r| bytes.get(r.clone()) == Some(&X64_FRAME_RETURN[..]));
    let mut alignment = u64::from(buffer.alignment);
    if leaf {
        bytes[..X64_FRAME_SETUP.len()].copy_from_slice(&X64_LEAF_SETUP);
        for r in returns {
            bytes[r].copy_from_slice(&X64_LEAF_RETURN);
        }
        // A leaf that fits a cache line gets one of its own, so that the front end fetches
        // the whole call at once: the roads of `tests/golden/roads.fs` (60 bytes) cross a line
        // at 16-byte alignment, and run measurably slower for it.
        if bytes.len() <= 64 {
            alignment = alignment.max(64);
        }
    }
    module.define_function_bytes(id, alignment, &bytes, &relocs).map_err(|e| codegen(&e))
}

impl Drop for RuleSetVersion {
    fn drop(&mut self) {
        self.functions.clear();
        let module = match self.module.get_mut() {
            Ok(m) => m.take(),
            Err(poisoned) => poisoned.into_inner().take(),
        };
        if let Some(module) = module {
            // SAFETY: the only pointers into this module's code are in `functions`, cleared
            // above, and `Compiled` values never leave the version (they are borrowed).
            unsafe { module.free_memory() };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::packed::PackedTable;
    use super::{Column, Form, Options, RuleSetVersion};
    use crate::check::check_source;
    use crate::ir::{lower, ColumnKind, Decision, MISSING};

    /// Every combination of codes (no value included) as rows of columns.
    fn every_combination(d: &Decision) -> (Vec<Column>, usize) {
        let sizes: Vec<usize> = d
            .inputs
            .iter()
            .map(|i| match &i.kind {
                ColumnKind::Code(values) => values.len() + 1,
                ColumnKind::Number => unreachable!("code inputs only"),
            })
            .collect();
        let rows: usize = sizes.iter().product();
        let columns = (0..sizes.len())
            .map(|k| {
                let step: usize = sizes[..k].iter().product();
                Column::Codes(
                    (0..rows)
                        .map(|r| {
                            let i = r / step % sizes[k];
                            if i == sizes[k] - 1 {
                                MISSING
                            } else {
                                i as u8
                            }
                        })
                        .collect(),
                )
            })
            .collect();
        (columns, rows)
    }

    /// The packed table's answers are those of the branching form and of the vector form, for
    /// every combination of inputs.
    #[test]
    fn packed_tables_decide_as_the_other_forms() {
        let texts = [
            (include_str!("../../../tests/golden/buildings.fs"), "building"),
            (include_str!("../../../tests/golden/roads.fs"), "road"),
            // No default, so some combinations have no value; `!=`, `not`, `or` and `in`.
            (
                r"thing ako object with
    a:
        range [x, y, z]
    b:
        range [p, q]
    goal:
        range [one, two, three]
        if_needed
            if this a == x and not this b == p then one because r1
                except
                if this b != q then two because r2
            else
            if this b != q or this a in [y] then three because r3
",
                "thing",
            ),
            // One input.
            (
                r"thing ako object with
    a:
        range [x, y, z, w]
    goal:
        range [one, two]
        if_needed
            if this a in [y, w] then two because r1
",
                "thing",
            ),
        ];
        let mut no_value = false;
        for (text, frame) in texts {
            let (_, checked) = check_source(text);
            assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
            let kb = &checked.kb;
            let d = lower(kb, kb.frame(frame).unwrap(), "goal").unwrap();
            let table = PackedTable::of(&d).expect("a packed table");
            no_value |= table.plus_one;
            assert_eq!(Form::choose_single(&d), Form::Selecting);
            let (columns, rows) = every_combination(&d);
            let refs: Vec<&Column> = columns.iter().collect();
            let decide = |form: Form, batch: bool| {
                let version = RuleSetVersion::compile(vec![d.clone()], Options::form(form)).unwrap();
                let f = version.function("goal").unwrap();
                let mut out = vec![0u8; rows];
                if batch {
                    f.decide_batch(&refs, rows, &mut out).unwrap();
                } else {
                    f.decide_each(&refs, rows, &mut out).unwrap();
                }
                out
            };
            let packed = decide(Form::Selecting, false);
            assert_eq!(packed, decide(Form::Branching, false), "{text}");
            assert_eq!(packed, decide(Form::Selecting, true), "{text}");
        }
        assert!(no_value, "a table whose answers include no value");
    }
}
