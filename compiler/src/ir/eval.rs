//! The IR evaluated directly: over the codes of enumerated inputs, for building answers ahead
//! of time (the JIT's packed tables); and over whole columns, a rule at a time over the rows
//! not yet decided, which serves a new rule while its native code is being built.

use super::column::Column;
use super::decision::{Chain, Decision, Expr, Test, MISSING};
use crate::syntax::ast::CmpOp;

/// The chain's answer for one combination of codes, as the compiled forms decide it; `None`
/// for a test of numbers.
pub fn chain(c: &Chain, codes: &[u8], fallback: u8) -> Option<u8> {
    for rule in &c.rules {
        if expr(&rule.cond, codes)? {
            return match &rule.except {
                Some(except) => chain(except, codes, rule.concl),
                None => Some(rule.concl),
            };
        }
    }
    Some(fallback)
}

/// A condition's answer for one combination of codes; `None` for a test of numbers.
pub fn expr(e: &Expr, codes: &[u8]) -> Option<bool> {
    Some(match e {
        Expr::True => true,
        Expr::False => false,
        Expr::Not(inner) => !expr(inner, codes)?,
        Expr::And(es) => {
            let mut all = true;
            for e in es {
                all &= expr(e, codes)?;
            }
            all
        }
        Expr::Or(es) => {
            let mut any = false;
            for e in es {
                any |= expr(e, codes)?;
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

/// Decides `out.len()` rows from the decision's input columns, as its compiled functions
/// would: `out[r]` is the code of row r's value ([`MISSING`] for none). Each rule is tried
/// over the rows no earlier rule took, so the work is one test per rule and row still open.
pub fn decide_rows(d: &Decision, columns: &[&Column], out: &mut [u8]) -> Result<(), String> {
    d.check_columns(columns, out.len())?;
    let rows: Vec<u32> = (0..out.len() as u32).collect();
    walk(&d.chain, columns, rows, d.default, out);
    Ok(())
}

fn walk(c: &Chain, columns: &[&Column], mut open: Vec<u32>, fallback: u8, out: &mut [u8]) {
    let mut pass = Vec::new();
    for rule in &c.rules {
        if open.is_empty() {
            return;
        }
        pass.clear();
        select(&rule.cond, columns, &open, &mut pass);
        let mut held = Vec::new();
        let mut k = 0;
        open.retain(|&r| {
            let holds = pass[k];
            k += 1;
            if holds {
                held.push(r);
            }
            !holds
        });
        match &rule.except {
            Some(except) => walk(except, columns, held, rule.concl, out),
            None => held.into_iter().for_each(|r| out[r as usize] = rule.concl),
        }
    }
    for r in open {
        out[r as usize] = fallback;
    }
}

/// Whether a condition holds, for each of `rows`, appended to `pass`: a node at a time over
/// all the rows, as the compiled forms test it. Every test of a column with no value is
/// false, and numbers compare as IEEE ordered comparisons.
fn select(e: &Expr, columns: &[&Column], rows: &[u32], pass: &mut Vec<bool>) {
    let codes = |input: usize| match columns[input] {
        Column::Codes(c) => c.as_slice(),
        Column::Numbers(_) => &[],
    };
    let numbers = |input: usize| match columns[input] {
        Column::Numbers(x) => x.as_slice(),
        Column::Codes(_) => &[],
    };
    fn each(pass: &mut Vec<bool>, rows: &[u32], test: impl Fn(usize) -> bool) {
        pass.extend(rows.iter().map(|&r| test(r as usize)));
    }
    match e {
        Expr::True => pass.extend(std::iter::repeat_n(true, rows.len())),
        Expr::False => pass.extend(std::iter::repeat_n(false, rows.len())),
        Expr::Not(inner) => {
            let start = pass.len();
            select(inner, columns, rows, pass);
            pass[start..].iter_mut().for_each(|p| *p = !*p);
        }
        Expr::And(es) | Expr::Or(es) => {
            let all = matches!(e, Expr::And(_));
            let start = pass.len();
            pass.extend(std::iter::repeat_n(all, rows.len()));
            let mut part = Vec::with_capacity(rows.len());
            for e in es {
                part.clear();
                select(e, columns, rows, &mut part);
                for (p, &q) in pass[start..].iter_mut().zip(&part) {
                    *p = if all { *p && q } else { *p || q };
                }
            }
        }
        Expr::Test(t) => match *t {
            Test::Code { input, negated: false, code } => {
                let c = codes(input);
                each(pass, rows, |r| c[r] == code)
            }
            Test::Code { input, negated: true, code } => {
                let c = codes(input);
                each(pass, rows, |r| c[r] != code && c[r] != MISSING)
            }
            Test::Present { input } => match columns[input] {
                Column::Codes(c) => each(pass, rows, |r| c[r] != MISSING),
                Column::Numbers(x) => each(pass, rows, |r| !x[r].is_nan()),
            },
            Test::CodeIn { input, codes: ref set } => {
                let c = codes(input);
                each(pass, rows, |r| c[r] != MISSING && set.contains(&c[r]))
            }
            Test::Number { input, op, value } => {
                let x = numbers(input);
                each(pass, rows, |r| compare(op, x[r], value))
            }
            Test::NumberIn { input, lo, hi } => {
                let x = numbers(input);
                each(pass, rows, |r| x[r] >= lo && x[r] <= hi)
            }
            Test::NumberColumns { a, op, b } => {
                let (x, y) = (numbers(a), numbers(b));
                each(pass, rows, |r| compare(op, x[r], y[r]))
            }
        },
    }
}

/// `x op y`, false where either is NaN (`!=` too: an ordered "not equal").
fn compare(op: CmpOp, x: f64, y: f64) -> bool {
    match op {
        CmpOp::Eq => x == y,
        CmpOp::Ne => x != y && !x.is_nan() && !y.is_nan(),
        CmpOp::Lt => x < y,
        CmpOp::Le => x <= y,
        CmpOp::Gt => x > y,
        CmpOp::Ge => x >= y,
    }
}
