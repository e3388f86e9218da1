//! Translation of one decision into Cranelift IR, one method per construct. Two forms:
//! `Branching` follows one path through the rules per instance, with short-circuit tests;
//! `Selecting` evaluates every test and combines the answers with `select`, without branches,
//! which pays off while the rule set is small. The batch function of the selecting form decides
//! 16 instances at a time with SIMD: code columns as `i8x16`, number columns as eight `f64x2`,
//! every test a lane mask, every rule a `bitselect`; the rows left over go through the scalar
//! loop. Where the inputs are a few small enumerations, the selecting form decides one
//! instance by reading its answer out of a [`PackedTable`] instead.

use super::cost::Form;
use super::packed::PackedTable;
use crate::ir::{Chain, ColumnKind, Decision, Expr, Test, MISSING};
use crate::syntax::ast::CmpOp;
use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use cranelift_codegen::ir::{
    types, AbiParam, Block, BlockArg, ConstantData, Endianness, InstBuilder, MemFlagsData, SourceLoc, Value,
};
use cranelift_codegen::Context;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_module::Module;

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
