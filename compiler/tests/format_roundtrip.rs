//! The formatter's promise: printing a tree and parsing it again gives the
//! same tree, for every tree, and formatting is idempotent.
//!
//! A generator builds random syntactically valid programs directly as trees (spans all
//! `Span::default()`, no comments): generic frames with parents, parameterised slots and every
//! facet kind, instance frames and cases, and `if_needed` chains with `except` chains nested
//! deeply, long `else` chains, short `else CONCL` rules, and conditions and terms of every form.

use framescript::format::format_program;
use framescript::span::Span;
use framescript::syntax::ast::*;
use framescript::syntax::erase::erase_spans;
use framescript::syntax::parse;
use framescript::syntax::token::{FACET_WORDS, KEYWORDS};
use proptest::collection::vec;
use proptest::prelude::*;

const S: Span = Span { start: 0, end: 0 };

/// Whether the lexer turns `s` into a keyword or a facet name.
fn reserved(s: &str) -> bool {
    KEYWORDS.iter().any(|(w, _)| *w == s) || FACET_WORDS.iter().any(|(w, _)| *w == s)
}

fn n(text: impl Into<String>) -> Name {
    Name::new(text, S)
}

// ----------------------------------------------------------------------------------------------
// Names

/// A lower-case atom that is no keyword: mostly short familiar words, sometimes random ones
/// (including near-misses of keywords such as `iff`, `elsewhere`, `if_needed_x`).
fn atom() -> impl Strategy<Value = Name> {
    prop_oneof![
        3 => prop::sample::select(&[
            "a", "b", "c", "x", "human", "goal", "none", "buried", "number", "integer", "object",
            "iff", "elsewhere", "notable", "of_x", "if_needed_x", "true_", "thisx", "e1", "case0",
        ][..])
        .prop_map(n),
        2 => "[a-z][a-z0-9_]{0,6}".prop_filter("a keyword", |s| !reserved(s)).prop_map(n),
    ]
}

/// An atom, or `true`/`false` where the grammar takes a value (ranges, terms, the right side of
/// a comparison).
fn value_atom() -> impl Strategy<Value = Name> {
    prop_oneof![6 => atom(), 1 => Just(n("true")), 1 => Just(n("false"))]
}

fn var() -> impl Strategy<Value = Name> {
    prop_oneof![
        3 => prop::sample::select(&["X", "P", "GoalA", "GoalB", "Y2"][..]).prop_map(n),
        2 => "[A-Z][A-Za-z0-9_]{0,5}".prop_map(n),
        1 => "_[a-z0-9]{0,3}".prop_map(n),
    ]
}

/// Integers, decimals (negative too), and now and then any finite double.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-1000i64..1000).prop_map(|i| i as f64),
        3 => (-100_000i64..100_000).prop_map(|i| i as f64 / 100.0),
        1 => prop::num::f64::NORMAL | prop::num::f64::ZERO | prop::num::f64::SUBNORMAL,
    ]
}

/// Text of a string, with quotes, backslashes, comment and escape look-alikes, line breaks, tabs
/// and other characters.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => r#"[a-z "\\%/*\n\tnt'.]{0,12}"#,
        1 => any::<String>(),
    ]
}

// ----------------------------------------------------------------------------------------------
// Terms and operands

fn term() -> impl Strategy<Value = Term> {
    let leaf = prop_oneof![
        3 => value_atom().prop_map(Term::Atom),
        2 => var().prop_map(Term::Var),
        2 => number().prop_map(|x| Term::Number(x, S)),
        2 => text().prop_map(|s| Term::Str(s, S)),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            (value_atom(), vec(inner.clone(), 0..4)).prop_map(|(functor, args)| Term::Compound {
                functor,
                args,
                span: S
            }),
            vec(inner, 0..4).prop_map(|items| Term::List(items, S)),
        ]
    })
}

/// `lhs`: the operand that starts a condition, where `true`/`false` are conditions, not atoms.
fn operand(lhs: bool) -> impl Strategy<Value = Operand> {
    let base = prop_oneof![
        atom().prop_map(|s| Operand::This(s, S)),
        (atom(), var()).prop_map(|(s, x)| Operand::SlotOf(s, x, S)),
        var().prop_map(Operand::Var),
        value_atom().prop_map(Operand::Atom),
        number().prop_map(|x| Operand::Number(x, S)),
    ];
    (vec(atom(), 0..4), base).prop_map(move |(slots, base)| {
        let base = match base {
            Operand::Atom(a) if lhs && slots.is_empty() && (a.text == "true" || a.text == "false") => {
                Operand::Atom(n(format!("{}_", a.text)))
            }
            other => other,
        };
        slots.into_iter().rev().fold(base, |inner, slot| Operand::Of(slot, Box::new(inner), S))
    })
}

// ----------------------------------------------------------------------------------------------
// Conditions

fn cmp_op() -> impl Strategy<Value = CmpOp> {
    prop::sample::select(&[CmpOp::Eq, CmpOp::Ne, CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge][..])
}

fn cond() -> impl Strategy<Value = Cond> {
    let in_set = prop_oneof![
        vec(term(), 0..4).prop_map(InSet::List),
        (number(), number()).prop_map(|(lo, hi)| InSet::Interval { lo, hi }),
    ];
    let leaf = prop_oneof![
        1 => Just(Cond::True(S)),
        1 => Just(Cond::False(S)),
        4 => (operand(true), cmp_op(), operand(false)).prop_map(|(lhs, op, rhs)| Cond::Cmp { lhs, op, rhs, span: S }),
        2 => (operand(true), in_set).prop_map(|(operand, set)| Cond::In { operand, set, span: S }),
        2 => (atom(), var()).prop_map(|(functor, arg)| Cond::Test { functor, arg, span: S }),
        1 => (atom(), var()).prop_map(|(frame, var)| Cond::Exists { frame, var, body: None, span: S }),
    ];
    leaf.prop_recursive(5, 32, 4, |inner| {
        prop_oneof![
            3 => vec(inner.clone(), 2..5).prop_map(Cond::And),
            2 => vec(inner.clone(), 2..5).prop_map(Cond::Or),
            2 => inner.clone().prop_map(|c| Cond::Not(Box::new(c), S)),
            2 => (atom(), var(), inner)
                .prop_map(|(frame, var, body)| Cond::Exists { frame, var, body: Some(Box::new(body)), span: S }),
        ]
    })
}

// ----------------------------------------------------------------------------------------------
// Rules and chains

fn rule_with(except: BoxedStrategy<Option<Chain>>) -> impl Strategy<Value = Rule> {
    // One rule in three is `if true then ...`, printed as `else CONCL` when it is not first.
    let cond = prop_oneof![1 => Just(Cond::True(S)), 2 => cond()];
    (cond, term(), prop::option::of(term()), except).prop_map(|(cond, concl, because, except)| Rule {
        comments: Vec::new(),
        cond,
        concl,
        because,
        except,
        span: S,
        broken: false,
    })
}

/// A chain whose except chains nest at most `depth` deep.
fn chain(depth: u32) -> BoxedStrategy<Chain> {
    let except = if depth == 0 {
        Just(None).boxed()
    } else {
        prop_oneof![2 => Just(None), 1 => chain(depth - 1).prop_map(Some)].boxed()
    };
    vec(rule_with(except), 1..5).prop_map(|rules| Chain { rules }).boxed()
}

/// A chain with at least one path of except chains exactly `depth` deep below it, hung from a
/// random rule (so that rules with an except chain are often followed by `else` rules).
fn spine(depth: u32) -> BoxedStrategy<Chain> {
    if depth == 0 {
        return chain(1);
    }
    (chain(1), any::<prop::sample::Index>(), spine(depth - 1))
        .prop_map(|(mut c, at, deeper)| {
            let i = at.index(c.rules.len());
            c.rules[i].except = Some(deeper);
            c
        })
        .boxed()
}

fn if_needed() -> BoxedStrategy<Chain> {
    prop_oneof![
        3 => chain(2),
        2 => (1u32..=4).prop_flat_map(spine),
        1 => (5u32..=8).prop_flat_map(spine),
        // A long flat else chain.
        1 => vec(rule_with(Just(None).boxed()), 8..40).prop_map(|rules| Chain { rules }),
    ]
    .boxed()
}

// ----------------------------------------------------------------------------------------------
// Frames, instances, programs

fn range_spec() -> impl Strategy<Value = RangeSpec> {
    prop_oneof![
        3 => vec(value_atom(), 0..5).prop_map(|v| RangeSpec::Enum(v, S)),
        1 => Just(RangeSpec::Number(S)),
        1 => Just(RangeSpec::Integer(S)),
        2 => (number(), number()).prop_map(|(lo, hi)| RangeSpec::Interval { lo, hi, span: S }),
        // `number` and `integer` read as the numeric ranges, not as frames.
        1 => atom()
            .prop_filter("a numeric range word", |a| a.text != "number" && a.text != "integer")
            .prop_map(RangeSpec::Frame),
    ]
}

fn facet() -> impl Strategy<Value = Facet> {
    let daemon = prop::sample::select(
        &[DaemonKind::IfNew, DaemonKind::IfAdded, DaemonKind::IfReplaced, DaemonKind::IfRemoved][..],
    );
    let kind = prop_oneof![
        3 => range_spec().prop_map(FacetKind::Range),
        1 => term().prop_map(FacetKind::Default),
        4 => if_needed().prop_map(FacetKind::IfNeeded),
        1 => any::<bool>().prop_map(FacetKind::Cache),
        1 => any::<bool>().prop_map(FacetKind::Multivalued),
        2 => (daemon, term()).prop_map(|(k, t)| FacetKind::Daemon(k, t)),
        1 => text().prop_map(FacetKind::Help),
    ];
    kind.prop_map(|kind| Facet { comments: Vec::new(), kind, keyword: S, span: S })
}

fn slot() -> impl Strategy<Value = SlotDecl> {
    let param = (var(), atom()).prop_map(|(var, frame)| Param { var, frame });
    (atom(), vec(param, 0..3), vec(facet(), 0..4)).prop_map(|(name, params, facets)| SlotDecl {
        comments: Vec::new(),
        name,
        params,
        facets,
        span: S,
    })
}

fn frame_decl() -> impl Strategy<Value = FrameDecl> {
    (atom(), vec(atom(), 1..4), vec(slot(), 0..4)).prop_map(|(name, parents, slots)| FrameDecl {
        comments: Vec::new(),
        name,
        parents,
        slots,
        span: S,
    })
}

fn instance_decl() -> impl Strategy<Value = InstanceDecl> {
    let kind = prop_oneof![Just(InstanceKind::Frame), Just(InstanceKind::Case)];
    let key = prop_oneof![3 => atom(), 1 => var()];
    (kind, atom(), vec(atom(), 1..4), vec((key, term()), 0..4)).prop_map(|(kind, id, parents, values)| InstanceDecl {
        comments: Vec::new(),
        kind,
        id,
        parents,
        values,
        span: S,
    })
}

fn program() -> impl Strategy<Value = Program> {
    let item = prop_oneof![2 => frame_decl().prop_map(Item::Frame), 1 => instance_decl().prop_map(Item::Instance)];
    vec(item, 0..5).prop_map(|items| Program { items, trailing_comments: Vec::new() })
}

// ----------------------------------------------------------------------------------------------
// Properties

fn erased(mut p: Program) -> Program {
    erase_spans(&mut p);
    p
}

/// Depth of the deepest except chain (0 for a flat chain), for the coverage check below.
fn except_depth(chain: &Chain) -> usize {
    chain.rules.iter().filter_map(|r| r.except.as_ref()).map(|c| 1 + except_depth(c)).max().unwrap_or(0)
}

/// 2000 cases per property, or `PROPTEST_CASES` when it is set.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(2000);
    ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(cases) }
}

proptest! {
    #![proptest_config(config())]

    /// (a) `parse(format(x))` has no diagnostics and equals `x`.
    #[test]
    fn format_then_parse_gives_the_same_tree(program in program()) {
        let text = format_program(&program);
        let (parsed, diagnostics) = parse(&text);
        prop_assert!(diagnostics.is_empty(), "diagnostics {:#?}\nfor\n{}", diagnostics, text);
        let parsed = erased(parsed);
        prop_assert!(
            parsed == erased(program),
            "the tree read back differs; text:\n{}\nread back and printed again:\n{}",
            text,
            format_program(&parsed)
        );
    }

    /// (b) `format(parse(format(x))) == format(x)`.
    #[test]
    fn formatting_is_idempotent(program in program()) {
        let text = format_program(&program);
        let (parsed, _) = parse(&text);
        let again = format_program(&parsed);
        prop_assert!(again == text, "printed:\n{}\nread back and printed again:\n{}", text, again);
    }
}

/// The generator reaches what the properties are about: except chains nested 5 deep and more,
/// rules with both an except chain and `else` rules after them, short `else CONCL` rules.
#[test]
fn the_generator_covers_deep_and_mixed_chains() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut deep, mut except_then_else, mut short_else) = (0, 0, 0);
    for _ in 0..300 {
        let chain = if_needed().new_tree(&mut runner).expect("a tree").current();
        if except_depth(&chain) >= 5 {
            deep += 1;
        }
        let mut stack = vec![&chain];
        while let Some(c) = stack.pop() {
            for (i, r) in c.rules.iter().enumerate() {
                if r.except.is_some() && i + 1 < c.rules.len() {
                    except_then_else += 1;
                }
                if i > 0 && matches!(r.cond, Cond::True(_)) {
                    short_else += 1;
                }
                stack.extend(r.except.as_ref());
            }
        }
    }
    assert!(deep >= 20, "{deep} chains 5 deep");
    assert!(except_then_else >= 100, "{except_then_else}");
    assert!(short_else >= 100, "{short_else}");
}

/// Hand-written cases of the layout rule, printed and parsed again.
#[test]
fn known_tricky_trees_round_trip() {
    let cases = [
        // An else after a deep except chain goes back to the right chain.
        "h ako o with\n s:\n  if_needed\n   if a == b then x\n    except\n    if c == d then y\n     except\n     if e == f then z\n    else w\n   else v\n",
        // `exists` that is not last in its conjunction.
        "h ako o with s: if_needed if (exists f(X)) and a == b then x",
        "h ako o with s: if_needed if exists f(X) and (a == b or c == d) then x",
        "h ako o with s: if_needed if not exists f(X) and a(X) then x",
        // `not exists` that is not last in its conjunction (the formatter used to drop these
        // parentheses, so the `exists` took in the rest of the conjunction).
        "h ako o with s: if_needed if (not exists f(X)) and a == b then x",
        "h ako o with s: if_needed if (not not exists f(X) and g(X)) and h(X) and a == b then x",
        "h ako o with s: if_needed if exists f(X) and (not exists g(Y)) and a == b then x",
    ];
    for src in cases {
        let (tree, diagnostics) = parse(src);
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let text = format_program(&tree);
        let (again, diagnostics) = parse(&text);
        assert!(diagnostics.is_empty(), "{diagnostics:?}\n{text}");
        assert_eq!(erased(again), erased(tree), "{text}");
    }
}

/// Comments of a short `else CONCL` rule are printed (above its `else`), not dropped.
#[test]
fn comments_of_short_else_rules_are_kept() {
    let src = "h ako o with s: if_needed if a == b then x\nelse % one\n y\nelse z % two\nelse if true then w\n";
    let (tree, diagnostics) = parse(src);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let text = format_program(&tree);
    assert!(text.contains("% one") && text.contains("% two"), "{text}");
    let (again, _) = parse(&text);
    assert_eq!(format_program(&again), text);
    assert_eq!(again, parse(&format_program(&again)).0);
}

/// Runs of more than 64 `not` (through parentheses, which leave no trace in the tree) are printed
/// with parentheses again, since the parser refuses a longer run.
#[test]
fn long_runs_of_not_round_trip() {
    // 124 `not` in two bracketed runs: within the condition depth limit of 128.
    let c = format!("({}({}a(X)))", "not ".repeat(64), "not ".repeat(60));
    let src = format!("h ako o with s: if_needed if {c} and b == c then x\n");
    let (tree, diagnostics) = parse(&src);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    let text = format_program(&tree);
    let (again, diagnostics) = parse(&text);
    assert!(diagnostics.is_empty(), "{diagnostics:?}\n{text}");
    assert_eq!(erased(again), erased(tree));
}
