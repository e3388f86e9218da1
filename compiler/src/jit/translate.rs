//! Translation of one decision into Cranelift IR, one method per construct. Two forms:
//! `Branching` follows one path through the rules per instance, with short-circuit tests;
//! `Selecting` evaluates every test and combines the answers with `select`, without branches,
//! which pays off while the rule set is small. The batch function of the selecting form decides
//! 16 instances at a time with SIMD: code columns as `i8x16`, number columns as eight `f64x2`,
//! every test a lane mask, every rule a `bitselect`; the rows left over go through the scalar
//! loop. Where the inputs are a few small enumerations, the selecting form decides one
//! instance by reading its answer out of a [`PackedTable`] instead.

use crate::ir::{Chain, ColumnKind, Decision, Expr, Test, MISSING};
use crate::syntax::ast::CmpOp;
use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use cranelift_codegen::ir::{
    types, AbiParam, Block, BlockArg, ConstantData, Endianness, InstBuilder, MemFlagsData, SourceLoc, Value,
};
use cranelift_codegen::Context;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_module::Module;

/// How a decision function evaluates its rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    Branching,
    Selecting,
}

/// The cost model, in nanoseconds per entity, fitted on this project's benchmarks (random
/// instances, `cargo bench -p framescript-benches`): the selecting form pays for every vector
/// operation of every rule, shared by 16 rows; the branching form pays mostly for the branches
/// it mispredicts on the path it follows.
const SELECT_NS_PER_OP: f64 = 0.02;
/// The same operations on one instance, for the per-instance entry point.
const SCALAR_NS_PER_OP: f64 = 0.1;
const BRANCH_NS_PER_TEST: f64 = 3.5;
/// Beyond this many tests the selecting form's code outgrows the registers and the
/// instruction cache, and its compile time doubles the branching form's for little gain.
const SELECT_MAX_TESTS: usize = 512;

impl Form {
    /// Chooses the form that the cost model expects to decide a batch faster.
    pub fn choose(d: &Decision) -> Form {
        let (selecting, branching) = Form::estimates(d);
        Form::cheaper(d, selecting, branching)
    }

    /// Chooses the form of the per-instance entry point, where no lanes share the work.
    pub fn choose_single(d: &Decision) -> Form {
        // A packed table is a handful of instructions, whatever the rules.
        if PackedTable::of(d).is_some() {
            return Form::Selecting;
        }
        let (selecting, branching) = Form::estimates(d);
        Form::cheaper(d, selecting * SCALAR_NS_PER_OP / SELECT_NS_PER_OP, branching)
    }

    fn cheaper(d: &Decision, selecting: f64, branching: f64) -> Form {
        if d.tests <= SELECT_MAX_TESTS && selecting <= branching {
            Form::Selecting
        } else {
            Form::Branching
        }
    }

    /// The expected cost per entity of the two forms, `(selecting, branching)`: the selecting
    /// form's vector operations, and the tests the branching form evaluates on average when
    /// every test holds for half the instances.
    pub fn estimates(d: &Decision) -> (f64, f64) {
        let ops = chain_ops(&d.chain) as f64;
        let path = chain_path(&d.chain);
        (ops * SELECT_NS_PER_OP, path * BRANCH_NS_PER_TEST)
    }
}

/// Vector operations of the selecting form: a number test compares eight pairs of lanes and
/// packs the masks (about four times a code test); every rule adds a select.
fn chain_ops(chain: &Chain) -> usize {
    chain.rules.iter().map(|r| 1 + expr_ops(&r.cond) + r.except.as_ref().map_or(0, chain_ops)).sum()
}

fn expr_ops(e: &Expr) -> usize {
    match e {
        Expr::True | Expr::False => 0,
        Expr::Not(inner) => 1 + expr_ops(inner),
        Expr::And(es) | Expr::Or(es) => es.iter().map(|e| 1 + expr_ops(e)).sum(),
        Expr::Test(t) => match t {
            Test::Code { negated, .. } => 1 + usize::from(*negated) * 2,
            Test::Present { .. } => 1,
            // A table lookup and a compare when every code fits the table.
            Test::CodeIn { codes, .. } if codes.iter().all(|&c| c < 16) => 2,
            Test::CodeIn { codes, .. } => 2 * codes.len(),
            Test::Number { .. } | Test::NumberColumns { .. } => 4,
            Test::NumberIn { .. } => 6,
        },
    }
}

/// Expected tests evaluated along a chain, each test holding with probability one half.
fn chain_path(chain: &Chain) -> f64 {
    let (mut cost, mut reached) = (0.0, 1.0);
    for rule in &chain.rules {
        let (tests, holds) = expr_path(&rule.cond);
        cost += reached * tests;
        cost += reached * holds * rule.except.as_ref().map_or(0.0, chain_path);
        reached *= 1.0 - holds;
    }
    cost
}

/// `(expected tests evaluated, probability of holding)` of a short-circuit condition.
fn expr_path(e: &Expr) -> (f64, f64) {
    match e {
        Expr::True => (0.0, 1.0),
        Expr::False => (0.0, 0.0),
        Expr::Test(_) => (1.0, 0.5),
        Expr::Not(inner) => {
            let (tests, holds) = expr_path(inner);
            (tests, 1.0 - holds)
        }
        Expr::And(es) | Expr::Or(es) => {
            let and = matches!(e, Expr::And(_));
            // `going`: the probability that evaluation reaches the next part.
            let (mut cost, mut going) = (0.0, 1.0);
            for inner in es {
                let (tests, holds) = expr_path(inner);
                cost += going * tests;
                going *= if and { holds } else { 1.0 - holds };
            }
            (cost, if and { going } else { 1.0 - going })
        }
    }
}

/// A decision over a few small enumerations as one 64-bit immediate: the answer for every
/// combination of input codes (no value included) is an entry of `width` bits at bit
/// `sum(code << shifts[k]) mod 64`, where no value (255) lands on a position of its own. The
/// per-instance entry point then reads the codes, adds, shifts and masks: no branches, no
/// loads besides the codes, fewer instructions than selecting over the tests. Assumes codes
/// below the range's size or [`MISSING`], as every column holds.
#[derive(Debug, Clone, PartialEq, Eq)]
struct PackedTable {
    bits: u64,
    width: u32,
    /// Per input, the shift of its code.
    shifts: Vec<u32>,
    /// Entries hold the code plus one (wrapping), for answers that include no value.
    plus_one: bool,
}

impl PackedTable {
    fn of(d: &Decision) -> Option<PackedTable> {
        let sizes: Vec<usize> = d
            .inputs
            .iter()
            .map(|i| match &i.kind {
                ColumnKind::Code(values) if values.len() < 64 => Some(values.len()),
                _ => None,
            })
            .collect::<Option<_>>()?;
        // Every code and no value, per input.
        let combos = sizes.iter().try_fold(1usize, |n, &s| n.checked_mul(s + 1).filter(|&n| n <= 64))?;
        // Beyond four inputs the search for shifts below grows (6^n) for tables that rarely fit.
        if sizes.is_empty() || sizes.len() > 4 {
            return None;
        }
        let mut answers = Vec::with_capacity(combos);
        let mut codes = vec![0u8; sizes.len()];
        for mut c in 0..combos {
            for (k, &s) in sizes.iter().enumerate() {
                let i = c % (s + 1);
                c /= s + 1;
                codes[k] = if i == s { MISSING } else { i as u8 };
            }
            answers.push((codes.clone(), eval_chain(&d.chain, &codes, d.default)?));
        }
        let plus_one = answers.iter().any(|(_, a)| *a == MISSING);
        let entry = |a: u8| u64::from(if plus_one { a.wrapping_add(1) } else { a });
        let largest = answers.iter().map(|(_, a)| entry(*a)).max().unwrap_or(0);
        let width = (64 - largest.leading_zeros()).max(1);
        if combos * width as usize > 64 {
            return None;
        }
        // The cheapest shifts that give every combination a window of its own: fewest
        // shift instructions, then the smallest shifts.
        let n = sizes.len();
        let mut best: Option<(u32, Vec<u32>)> = None;
        let mut shifts = vec![0u32; n];
        'all: for mut s in 0..6usize.pow(n as u32) {
            for sh in shifts.iter_mut() {
                *sh = (s % 6) as u32;
                s /= 6;
            }
            let mut used = 0u64;
            for (codes, _) in &answers {
                let at = PackedTable::position(codes, &shifts);
                if at + u64::from(width) > 64 {
                    continue 'all;
                }
                let window = ((1u64 << width) - 1) << at;
                if used & window != 0 {
                    continue 'all;
                }
                used |= window;
            }
            let low = *shifts.iter().min().unwrap_or(&0);
            let cost = shifts.iter().filter(|&&sh| sh > low + 3).count() as u32 + u32::from(low > 0);
            let cost = cost * 64 + shifts.iter().sum::<u32>();
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, shifts.clone()));
            }
        }
        let (_, shifts) = best?;
        let bits = answers.iter().fold(0u64, |t, (codes, a)| t | entry(*a) << PackedTable::position(codes, &shifts));
        Some(PackedTable { bits, width, shifts, plus_one })
    }

    /// The bit at which a combination's entry starts, as the compiled code computes it: the
    /// sum wraps, and a shift takes its amount modulo 64.
    fn position(codes: &[u8], shifts: &[u32]) -> u64 {
        codes.iter().zip(shifts).fold(0u64, |at, (&c, &sh)| at.wrapping_add(u64::from(c) << sh)) % 64
    }
}

/// The chain's answer for one combination of codes, as the compiled forms decide it; `None`
/// for a test of numbers.
fn eval_chain(chain: &Chain, codes: &[u8], fallback: u8) -> Option<u8> {
    for rule in &chain.rules {
        if eval_expr(&rule.cond, codes)? {
            return match &rule.except {
                Some(except) => eval_chain(except, codes, rule.concl),
                None => Some(rule.concl),
            };
        }
    }
    Some(fallback)
}

fn eval_expr(e: &Expr, codes: &[u8]) -> Option<bool> {
    Some(match e {
        Expr::True => true,
        Expr::False => false,
        Expr::Not(inner) => !eval_expr(inner, codes)?,
        Expr::And(es) => {
            let mut all = true;
            for e in es {
                all &= eval_expr(e, codes)?;
            }
            all
        }
        Expr::Or(es) => {
            let mut any = false;
            for e in es {
                any |= eval_expr(e, codes)?;
            }
            any
        }
        Expr::Test(t) => match *t {
            Test::Code { input, negated: false, code } => codes[input] == code,
            Test::Code { input, negated: true, code } => codes[input] != code && codes[input] != MISSING,
            Test::Present { input } => codes[input] != MISSING,
            Test::CodeIn { input, codes: ref set } => codes[input] != MISSING && set.contains(&codes[input]),
            Test::Number { .. } | Test::NumberIn { .. } | Test::NumberColumns { .. } => return None,
        },
    })
}

/// Which entry point to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Entry {
    /// `(columns, row) -> code`
    One,
    /// `(columns, rows, out)`. Without `scalar_tail` the selecting form decides only whole
    /// blocks of 16 rows, and the caller pads the last block; that halves the code to compile
    /// where compile time matters (the JIT), while object files keep complete functions.
    Batch { scalar_tail: bool },
}

/// The source location of the per-instance entry point's return, which marks the machine code
/// of the return (the frame's teardown with it) for `define_leaf` in `mod.rs`.
pub(crate) fn return_loc() -> SourceLoc {
    SourceLoc::new(1)
}

/// Builds one entry point of a decision into `ctx`.
pub(crate) fn function<M: Module>(
    module: &mut M,
    ctx: &mut Context,
    fctx: &mut FunctionBuilderContext,
    d: &Decision,
    form: Form,
    entry_point: Entry,
) {
    let single = entry_point == Entry::One;
    let ptr = module.target_config().pointer_type();
    ctx.func.signature = module.make_signature();
    ctx.func.signature.params.push(AbiParam::new(ptr));
    ctx.func.signature.params.push(AbiParam::new(types::I64));
    if single {
        ctx.func.signature.returns.push(AbiParam::new(types::I8));
    } else {
        ctx.func.signature.params.push(AbiParam::new(ptr));
    }
    let mut b = FunctionBuilder::new(&mut ctx.func, fctx);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    let params = b.block_params(entry).to_vec();
    let flags = MemFlagsData::trusted();
    let bases: Vec<Value> =
        (0..d.inputs.len()).map(|k| b.ins().load(ptr, flags, params[0], (k * ptr.bytes() as usize) as i32)).collect();
    let mut t = Translator { b, d, bases, values: Vec::new(), lanes: Vec::new() };
    if single {
        let v = t.decide(form, params[1]);
        t.b.set_srcloc(return_loc());
        t.b.ins().return_(&[v]);
    } else {
        let header = t.b.create_block();
        let body = t.b.create_block();
        let exit = t.b.create_block();
        t.b.append_block_param(header, types::I64);
        let zero = t.b.ins().iconst(types::I64, 0);
        if form == Form::Selecting {
            let vheader = t.b.create_block();
            let vbody = t.b.create_block();
            t.b.append_block_param(vheader, types::I64);
            t.b.ins().jump(vheader, &[BlockArg::Value(zero)]);
            t.b.switch_to_block(vheader);
            let i = t.b.block_params(vheader)[0];
            let end = t.b.ins().iadd_imm_u(i, LANES as i64);
            let whole = t.b.ins().icmp(IntCC::UnsignedLessThanOrEqual, end, params[1]);
            if entry_point == (Entry::Batch { scalar_tail: false }) {
                t.b.ins().brif(whole, vbody, &[], exit, &[]);
            } else {
                t.b.ins().brif(whole, vbody, &[], header, &[BlockArg::Value(i)]);
            }
            t.b.switch_to_block(vbody);
            let v = t.vector_decide(i);
            let at = t.b.ins().iadd(params[2], i);
            t.b.ins().store(MemFlagsData::new().with_notrap(), v, at, 0);
            t.b.ins().jump(vheader, &[BlockArg::Value(end)]);
        } else {
            t.b.ins().jump(header, &[BlockArg::Value(zero)]);
        }
        t.b.switch_to_block(header);
        let i = t.b.block_params(header)[0];
        let more = t.b.ins().icmp(IntCC::UnsignedLessThan, i, params[1]);
        t.b.ins().brif(more, body, &[], exit, &[]);
        t.b.switch_to_block(body);
        let v = t.decide(form, i);
        let at = t.b.ins().iadd(params[2], i);
        t.b.ins().store(flags, v, at, 0);
        let next = t.b.ins().iadd_imm_u(i, 1);
        t.b.ins().jump(header, &[BlockArg::Value(next)]);
        t.b.switch_to_block(exit);
        t.b.ins().return_(&[]);
    }
    t.b.seal_all_blocks();
    t.b.finalize(module.target_config());
}

struct Translator<'a> {
    b: FunctionBuilder<'a>,
    d: &'a Decision,
    bases: Vec<Value>,
    /// The current instance's value of each input.
    values: Vec<Value>,
    /// The current 16 rows of each input, loaded when first used.
    lanes: Vec<Option<Lanes>>,
}

/// Rows processed at once by the vector loop.
pub const LANES: usize = 16;

#[derive(Clone, Copy)]
enum Lanes {
    Codes(Value),
    Numbers([Value; 8]),
}

impl Translator<'_> {
    /// Loads the instance's inputs and decides it; the result is an `i8` code.
    fn decide(&mut self, form: Form, row: Value) -> Value {
        let flags = MemFlagsData::trusted();
        self.values = (0..self.d.inputs.len())
            .map(|k| match self.d.inputs[k].kind {
                ColumnKind::Code(_) => {
                    let at = self.b.ins().iadd(self.bases[k], row);
                    self.b.ins().load(types::I8, flags, at, 0)
                }
                ColumnKind::Number => {
                    let offset = self.b.ins().ishl_imm_u(row, 3);
                    let at = self.b.ins().iadd(self.bases[k], offset);
                    self.b.ins().load(types::F64, flags, at, 0)
                }
            })
            .collect();
        match form {
            Form::Selecting => {
                if let Some(table) = PackedTable::of(self.d) {
                    return self.packed(&table);
                }
                let default = self.b.ins().iconst(types::I8, self.d.default as i64);
                self.select_chain(&self.d.chain, default)
            }
            Form::Branching => {
                let done = self.b.create_block();
                self.b.append_block_param(done, types::I8);
                let nothing = self.b.create_block();
                self.branch_chain(&self.d.chain, nothing, done);
                self.b.switch_to_block(nothing);
                let default = self.b.ins().iconst(types::I8, self.d.default as i64);
                self.b.ins().jump(done, &[BlockArg::Value(default)]);
                self.b.switch_to_block(done);
                self.b.block_params(done)[0]
            }
        }
    }

    /// The answer read out of a [`PackedTable`]: shift the immediate by the entry's position,
    /// mask the entry.
    fn packed(&mut self, table: &PackedTable) -> Value {
        let low = *table.shifts.iter().min().expect("a table reads at least one input");
        let mut at: Option<Value> = None;
        for (k, &shift) in table.shifts.iter().enumerate() {
            let x = self.b.ins().uextend(types::I64, self.values[k]);
            // Relative shifts up to 3 and the add fold into one `lea`.
            let x = if shift > low { self.b.ins().ishl_imm_u(x, i64::from(shift - low)) } else { x };
            at = Some(match at {
                Some(a) => self.b.ins().iadd(a, x),
                None => x,
            });
        }
        let mut at = at.expect("a table reads at least one input");
        if low > 0 {
            at = self.b.ins().ishl_imm_u(at, i64::from(low));
        }
        let bits = self.b.ins().iconst(types::I64, table.bits as i64);
        let entry = self.b.ins().ushr(bits, at);
        let entry = self.b.ins().band_imm_u(entry, (1i64 << table.width) - 1);
        let entry = self.b.ins().ireduce(types::I8, entry);
        if table.plus_one {
            self.b.ins().iadd_imm_u(entry, -1)
        } else {
            entry
        }
    }

    /// Tries the rules of a chain in order; jumps to `done` with a code, or to `nothing`.
    fn branch_chain(&mut self, chain: &Chain, nothing: Block, done: Block) {
        if chain.rules.is_empty() {
            self.b.ins().jump(nothing, &[]);
            return;
        }
        let last = chain.rules.len() - 1;
        for (i, rule) in chain.rules.iter().enumerate() {
            let fired = self.b.create_block();
            let next = if i == last { nothing } else { self.b.create_block() };
            self.branch(&rule.cond, fired, next);
            self.b.switch_to_block(fired);
            if let Some(except) = &rule.except {
                let own = self.b.create_block();
                self.branch_chain(except, own, done);
                self.b.switch_to_block(own);
            }
            let v = self.b.ins().iconst(types::I8, rule.concl as i64);
            self.b.ins().jump(done, &[BlockArg::Value(v)]);
            if i != last {
                self.b.switch_to_block(next);
            }
        }
    }

    /// Jumps to `t` when the condition holds, to `f` otherwise, testing no more than needed.
    fn branch(&mut self, e: &Expr, t: Block, f: Block) {
        match e {
            Expr::True => {
                self.b.ins().jump(t, &[]);
            }
            Expr::False => {
                self.b.ins().jump(f, &[]);
            }
            Expr::Not(inner) => self.branch(inner, f, t),
            Expr::And(es) | Expr::Or(es) if es.is_empty() => {
                let to = if matches!(e, Expr::And(_)) { t } else { f };
                self.b.ins().jump(to, &[]);
            }
            Expr::And(es) => {
                for inner in &es[..es.len() - 1] {
                    let mid = self.b.create_block();
                    self.branch(inner, mid, f);
                    self.b.switch_to_block(mid);
                }
                self.branch(&es[es.len() - 1], t, f);
            }
            Expr::Or(es) => {
                for inner in &es[..es.len() - 1] {
                    let mid = self.b.create_block();
                    self.branch(inner, t, mid);
                    self.b.switch_to_block(mid);
                }
                self.branch(&es[es.len() - 1], t, f);
            }
            Expr::Test(test) => {
                let v = self.test(test);
                self.b.ins().brif(v, t, &[], f, &[]);
            }
        }
    }

    /// The chain's code without branches: later rules first, each rule selecting its own
    /// answer (or its except chain's) over the answer of the rules after it.
    fn select_chain(&mut self, chain: &Chain, fallback: Value) -> Value {
        let mut answer = fallback;
        for rule in chain.rules.iter().rev() {
            let holds = self.bool(&rule.cond);
            let own = self.b.ins().iconst(types::I8, rule.concl as i64);
            let own = match &rule.except {
                Some(except) => self.select_chain(except, own),
                None => own,
            };
            answer = self.b.ins().select(holds, own, answer);
        }
        answer
    }

    /// The condition as an `i8` 0 or 1, every part evaluated.
    fn bool(&mut self, e: &Expr) -> Value {
        match e {
            Expr::True => self.b.ins().iconst(types::I8, 1),
            Expr::False => self.b.ins().iconst(types::I8, 0),
            Expr::Not(inner) => {
                let v = self.bool(inner);
                self.b.ins().bxor_imm_u(v, 1)
            }
            Expr::And(es) | Expr::Or(es) => {
                let and = matches!(e, Expr::And(_));
                let mut acc = self.b.ins().iconst(types::I8, i64::from(and));
                for inner in es {
                    let v = self.bool(inner);
                    acc = if and { self.b.ins().band(acc, v) } else { self.b.ins().bor(acc, v) };
                }
                acc
            }
            Expr::Test(test) => self.test(test),
        }
    }

    fn code_is(&mut self, input: usize, cc: IntCC, code: u8) -> Value {
        let x = self.values[input];
        self.b.ins().icmp_imm_u(cc, x, i64::from(code))
    }

    fn test(&mut self, test: &Test) -> Value {
        match test {
            Test::Code { input, negated: false, code } => self.code_is(*input, IntCC::Equal, *code),
            Test::Code { input, negated: true, code } => {
                let ne = self.code_is(*input, IntCC::NotEqual, *code);
                let present = self.code_is(*input, IntCC::NotEqual, MISSING);
                self.b.ins().band(ne, present)
            }
            Test::Present { input } => self.code_is(*input, IntCC::NotEqual, MISSING),
            // Membership as one bit of a mask: shifts take their amount modulo 64, so no value
            // (255) reads bit 63, which no code below 63 sets.
            Test::CodeIn { input, codes } if codes.iter().all(|&c| c < 63) => {
                let mask = codes.iter().fold(0u64, |m, &c| m | 1 << c);
                let mask = self.b.ins().iconst(types::I64, mask as i64);
                let x = self.b.ins().uextend(types::I64, self.values[*input]);
                let bit = self.b.ins().ushr(mask, x);
                let bit = self.b.ins().band_imm_u(bit, 1);
                self.b.ins().ireduce(types::I8, bit)
            }
            Test::CodeIn { input, codes } => {
                let mut acc = self.b.ins().iconst(types::I8, 0);
                for &code in codes {
                    let eq = self.code_is(*input, IntCC::Equal, code);
                    acc = self.b.ins().bor(acc, eq);
                }
                acc
            }
            Test::Number { input, op, value } => {
                let c = self.b.ins().f64const(*value);
                self.b.ins().fcmp(float_cc(*op), self.values[*input], c)
            }
            Test::NumberIn { input, lo, hi } => {
                let (lo, hi) = (self.b.ins().f64const(*lo), self.b.ins().f64const(*hi));
                let x = self.values[*input];
                let above = self.b.ins().fcmp(FloatCC::GreaterThanOrEqual, x, lo);
                let below = self.b.ins().fcmp(FloatCC::LessThanOrEqual, x, hi);
                self.b.ins().band(above, below)
            }
            Test::NumberColumns { a, op, b } => self.b.ins().fcmp(float_cc(*op), self.values[*a], self.values[*b]),
        }
    }
}

impl Translator<'_> {
    /// Decides 16 rows starting at `row`; an `i8x16` of codes.
    fn vector_decide(&mut self, row: Value) -> Value {
        self.lanes = vec![None; self.d.inputs.len()];
        self.values = vec![row];
        let default = self.splat(self.d.default);
        self.vector_chain(&self.d.chain, default)
    }

    fn splat(&mut self, code: u8) -> Value {
        let c = self.b.ins().iconst(types::I8, i64::from(code));
        self.b.ins().splat(types::I8X16, c)
    }

    fn vector_chain(&mut self, chain: &Chain, fallback: Value) -> Value {
        let mut answer = fallback;
        for rule in chain.rules.iter().rev() {
            let holds = self.mask(&rule.cond);
            let own = self.splat(rule.concl);
            let own = match &rule.except {
                Some(except) => self.vector_chain(except, own),
                None => own,
            };
            answer = self.b.ins().bitselect(holds, own, answer);
        }
        answer
    }

    /// The input's 16 rows, loaded once per block of rows.
    fn lanes(&mut self, input: usize) -> Lanes {
        if let Some(l) = self.lanes[input] {
            return l;
        }
        let row = self.values[0];
        let flags = MemFlagsData::new().with_notrap();
        let l = match self.d.inputs[input].kind {
            ColumnKind::Code(_) => {
                let at = self.b.ins().iadd(self.bases[input], row);
                Lanes::Codes(self.b.ins().load(types::I8X16, flags, at, 0))
            }
            ColumnKind::Number => {
                let offset = self.b.ins().ishl_imm_u(row, 3);
                let at = self.b.ins().iadd(self.bases[input], offset);
                let halves = std::array::from_fn(|j| self.b.ins().load(types::F64X2, flags, at, (16 * j) as i32));
                Lanes::Numbers(halves)
            }
        };
        self.lanes[input] = Some(l);
        l
    }

    fn codes(&mut self, input: usize) -> Value {
        match self.lanes(input) {
            Lanes::Codes(v) => v,
            Lanes::Numbers(_) => unreachable!("the lowering types every test"),
        }
    }

    fn numbers(&mut self, input: usize) -> [Value; 8] {
        match self.lanes(input) {
            Lanes::Numbers(v) => v,
            Lanes::Codes(_) => unreachable!("the lowering types every test"),
        }
    }

    fn codes_are(&mut self, input: usize, cc: IntCC, code: u8) -> Value {
        let x = self.codes(input);
        let c = self.splat(code);
        self.b.ins().icmp(cc, x, c)
    }

    /// Eight `i64x2` lane masks (16 rows) narrowed to one `i8x16` mask.
    fn pack(&mut self, m: [Value; 8]) -> Value {
        let little = MemFlagsData::new().with_endianness(Endianness::Little);
        let low_words: Vec<u8> = [0u8, 8, 16, 24].iter().flat_map(|&o| o..o + 4).collect();
        let select = self.b.func.dfg.immediates.push(ConstantData::from(low_words));
        let mut words = Vec::with_capacity(4);
        for pair in m.chunks(2) {
            let a = self.b.ins().bitcast(types::I8X16, little, pair[0]);
            let b = self.b.ins().bitcast(types::I8X16, little, pair[1]);
            let picked = self.b.ins().shuffle(a, b, select);
            words.push(self.b.ins().bitcast(types::I32X4, little, picked));
        }
        let q0 = self.b.ins().snarrow(words[0], words[1]);
        let q1 = self.b.ins().snarrow(words[2], words[3]);
        self.b.ins().snarrow(q0, q1)
    }

    fn numbers_compare(&mut self, input: usize, cc: FloatCC, value: f64) -> [Value; 8] {
        let xs = self.numbers(input);
        let c = self.b.ins().f64const(value);
        let c = self.b.ins().splat(types::F64X2, c);
        xs.map(|x| self.vfcmp(cc, x, c))
    }

    /// A lane-wise float comparison; "ordered and not equal" has no SIMD instruction on every
    /// target, so it is `<` or `>`.
    fn vfcmp(&mut self, cc: FloatCC, x: Value, y: Value) -> Value {
        if cc == FloatCC::OrderedNotEqual {
            let lt = self.b.ins().fcmp(FloatCC::LessThan, x, y);
            let gt = self.b.ins().fcmp(FloatCC::GreaterThan, x, y);
            return self.b.ins().bor(lt, gt);
        }
        self.b.ins().fcmp(cc, x, y)
    }

    /// The condition over 16 rows: an `i8x16` whose lanes are all ones where it holds.
    fn mask(&mut self, e: &Expr) -> Value {
        match e {
            Expr::True => self.splat(MISSING),
            Expr::False => self.splat(0),
            Expr::Not(inner) => {
                let m = self.mask(inner);
                self.b.ins().bnot(m)
            }
            Expr::And(es) | Expr::Or(es) => {
                let and = matches!(e, Expr::And(_));
                let mut acc = self.splat(if and { MISSING } else { 0 });
                for inner in es {
                    let m = self.mask(inner);
                    acc = if and { self.b.ins().band(acc, m) } else { self.b.ins().bor(acc, m) };
                }
                acc
            }
            Expr::Test(test) => match test {
                Test::Code { input, negated: false, code } => self.codes_are(*input, IntCC::Equal, *code),
                Test::Code { input, negated: true, code } => {
                    let ne = self.codes_are(*input, IntCC::NotEqual, *code);
                    let present = self.codes_are(*input, IntCC::NotEqual, MISSING);
                    self.b.ins().band(ne, present)
                }
                Test::Present { input } => self.codes_are(*input, IntCC::NotEqual, MISSING),
                // Membership as a table lookup: `swizzle` gives 0 for indices from 16 up, so
                // no value (255) is in no set.
                Test::CodeIn { input, codes } if codes.iter().all(|&c| c < 16) => {
                    let mut table = [0u8; 16];
                    for &c in codes {
                        table[c as usize] = 0xff;
                    }
                    let table = self.b.func.dfg.constants.insert(ConstantData::from(table.to_vec()));
                    let table = self.b.ins().vconst(types::I8X16, table);
                    let x = self.codes(*input);
                    self.b.ins().swizzle(table, x)
                }
                Test::CodeIn { input, codes } => {
                    let mut acc = self.splat(0);
                    for &code in codes {
                        let eq = self.codes_are(*input, IntCC::Equal, code);
                        acc = self.b.ins().bor(acc, eq);
                    }
                    acc
                }
                Test::Number { input, op, value } => {
                    let m = self.numbers_compare(*input, float_cc(*op), *value);
                    self.pack(m)
                }
                Test::NumberIn { input, lo, hi } => {
                    let above = self.numbers_compare(*input, FloatCC::GreaterThanOrEqual, *lo);
                    let below = self.numbers_compare(*input, FloatCC::LessThanOrEqual, *hi);
                    let both = std::array::from_fn(|j| self.b.ins().band(above[j], below[j]));
                    self.pack(both)
                }
                Test::NumberColumns { a, op, b } => {
                    let (xs, ys) = (self.numbers(*a), self.numbers(*b));
                    let m = std::array::from_fn(|j| self.vfcmp(float_cc(*op), xs[j], ys[j]));
                    self.pack(m)
                }
            },
        }
    }
}

/// Ordered comparisons: false when either side is NaN (no value).
fn float_cc(op: CmpOp) -> FloatCC {
    match op {
        CmpOp::Eq => FloatCC::Equal,
        CmpOp::Ne => FloatCC::OrderedNotEqual,
        CmpOp::Lt => FloatCC::LessThan,
        CmpOp::Le => FloatCC::LessThanOrEqual,
        CmpOp::Gt => FloatCC::GreaterThan,
        CmpOp::Ge => FloatCC::GreaterThanOrEqual,
    }
}

#[cfg(test)]
mod tests {
    use super::{Form, PackedTable};
    use crate::bench::generated_rule_base;
    use crate::check::check_source;
    use crate::ir::{lower, ColumnKind, Decision, MISSING};
    use crate::jit::{Column, Options, RuleSetVersion};

    fn forms(rules: usize) -> (Form, Form) {
        let (_, checked) = check_source(&generated_rule_base(rules, true, 5));
        let kb = &checked.kb;
        let d = lower(kb, kb.frame("thing").unwrap(), "goal").unwrap();
        (Form::choose(&d), Form::choose_single(&d))
    }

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

    /// The choices the benchmarks bear out: SIMD selection wins batches up to about a hundred
    /// rules on random instances, branching wins beyond, and sooner for single instances.
    #[test]
    fn the_cost_model_follows_the_measurements() {
        assert_eq!(forms(10), (Form::Selecting, Form::Selecting));
        assert_eq!(forms(50), (Form::Selecting, Form::Branching));
        assert_eq!(forms(1000), (Form::Branching, Form::Branching));
    }
}
