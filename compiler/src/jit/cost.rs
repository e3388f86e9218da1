//! The two forms of a decision function and the cost model that chooses between them.

use super::packed::PackedTable;
use crate::ir::{Chain, Decision, Expr, Test};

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
