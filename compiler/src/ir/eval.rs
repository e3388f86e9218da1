//! The IR evaluated directly, over the codes of enumerated inputs: what the compiled forms
//! decide, for building answers ahead of time (the JIT's packed tables).

use super::decision::{Chain, Expr, Test, MISSING};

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
