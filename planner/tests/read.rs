//! Reading PDDL: every benchmark domain and problem reads cleanly into what it says; each kind
//! of bad PDDL gives the diagnostics in its snapshot, and what is read is dropped exactly when
//! one of them is an error; no text, however broken, makes reading panic.

use diagnostics::SourceFile;
use pddl_planner::{read, File, Read};
use proptest::prelude::*;

const BENCHMARKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/planning");
const DOMAINS: [&str; 4] = ["blocks", "gripper", "logistics", "miconic"];

fn benchmark(domain: &str, file: &str) -> String {
    let path = format!("{BENCHMARKS}/{domain}/{file}");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The problem files of a benchmark domain, in order.
fn tasks(domain: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(format!("{BENCHMARKS}/{domain}"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("task") && n.ends_with(".pddl"))
        .collect();
    names.sort();
    names
}

/// Every diagnostic of a read, rendered against the file it points into.
fn rendered(read: &Read, domain: &str, problem: &str) -> String {
    let domain_file = SourceFile::new("domain.pddl", domain);
    let problem_file = SourceFile::new("problem.pddl", problem);
    read.diagnostics
        .iter()
        .map(|(file, d)| match file {
            File::Domain => domain_file.render(d, false),
            File::Problem => problem_file.render(d, false),
        })
        .collect()
}

fn has_error(read: &Read) -> bool {
    read.diagnostics.iter().any(|(_, d)| d.is_error())
}

/// Reads a case, checks that the domain and problem are kept exactly when no diagnostic is an
/// error and that there is at least one diagnostic, and gives them rendered.
fn case(domain: &str, problem: &str) -> (Read, String) {
    let r = read(domain, problem);
    assert!(!r.diagnostics.is_empty(), "the case gives no diagnostic");
    let failed = has_error(&r);
    assert_eq!(r.domain.is_none(), failed, "the domain is dropped exactly when there is an error");
    assert_eq!(r.problem.is_none(), failed, "the problem is dropped exactly when there is an error");
    let text = rendered(&r, domain, problem);
    (r, text)
}

fn error_case(domain: &str, problem: &str) -> String {
    let (r, text) = case(domain, problem);
    assert!(has_error(&r), "the case gives no error:\n{text}");
    text
}

fn warning_case(domain: &str, problem: &str) -> String {
    let (r, text) = case(domain, problem);
    assert!(!has_error(&r), "the case gives an error:\n{text}");
    text
}

// A small well-formed domain and problem, which the cases below change in one place.
const POST: &str = "\
(define (domain post)
  (:requirements :strips :typing)
  (:types letter box)
  (:predicates (in ?l - letter ?b - box) (open ?b - box))
  (:action post
    :parameters (?l - letter ?b - box)
    :precondition (open ?b)
    :effect (in ?l ?b)))
";

const POST_PROBLEM: &str = "\
(define (problem one)
  (:domain post)
  (:objects a - letter b - box)
  (:init (open b))
  (:goal (in a b)))
";

#[test]
fn the_case_domain_and_problem_read_cleanly() {
    let r = read(POST, POST_PROBLEM);
    assert!(r.diagnostics.is_empty(), "{}", rendered(&r, POST, POST_PROBLEM));
    assert!(r.domain.is_some() && r.problem.is_some());
}

#[test]
fn every_benchmark_domain_and_problem_reads_without_errors() {
    let mut problems = 0;
    for domain in DOMAINS {
        let domain_text = benchmark(domain, "domain.pddl");
        let names = tasks(domain);
        assert!(!names.is_empty(), "{domain} has no problems");
        for name in names {
            let problem_text = benchmark(domain, &name);
            let r = read(&domain_text, &problem_text);
            assert!(!has_error(&r), "{domain}/{name}:\n{}", rendered(&r, &domain_text, &problem_text));
            assert!(r.domain.is_some() && r.problem.is_some(), "{domain}/{name}");
            problems += 1;
        }
    }
    assert_eq!(problems, 35 + 20 + 28 + 30);
}

#[test]
fn logistics_reads_as_six_actions_over_a_type_hierarchy() {
    let r = read(&benchmark("logistics", "domain.pddl"), &benchmark("logistics", "task01.pddl"));
    let d = r.domain.expect("logistics reads");
    assert_eq!(d.name.text, "logistics");
    let actions: Vec<&str> = d.actions.iter().map(|a| a.name.text.as_str()).collect();
    // Names are read in lower case: the file writes `LOAD-TRUCK`.
    assert_eq!(
        actions,
        ["load-truck", "load-airplane", "unload-truck", "unload-airplane", "drive-truck", "fly-airplane"]
    );
    let parent = |ty: &str| d.types.iter().find(|t| t.name.text == ty).map(|t| t.ty.text.clone());
    assert_eq!(parent("truck").as_deref(), Some("vehicle"));
    assert_eq!(parent("airplane").as_deref(), Some("vehicle"));
    assert_eq!(parent("vehicle").as_deref(), Some("physobj"));
    assert_eq!(parent("airport").as_deref(), Some("place"));
    assert_eq!(parent("city").as_deref(), Some("object"));
    assert!(d.is_a("truck", "physobj"));
    assert!(!d.is_a("truck", "place"));
    let drive = d.action("drive-truck").unwrap();
    let params: Vec<(&str, &str)> = drive.params.iter().map(|p| (p.name.text.as_str(), p.ty.text.as_str())).collect();
    assert_eq!(params, [("?truck", "truck"), ("?loc-from", "place"), ("?loc-to", "place"), ("?city", "city")]);
    assert_eq!(drive.precondition.len(), 3);
    assert_eq!((drive.add.len(), drive.del.len()), (1, 1));

    let p = r.problem.expect("task01 reads");
    assert_eq!(p.domain.text, "logistics");
    assert_eq!(p.objects.len(), 1 + 2 + 2 + 2 + 2 + 6);
    assert_eq!(p.init.len(), 13);
    assert_eq!(p.goal.len(), 4);
    assert!(!p.minimize_cost);
}

#[test]
fn gripper_task01_has_the_objects_it_declares() {
    let r = read(&benchmark("gripper", "domain.pddl"), &benchmark("gripper", "task01.pddl"));
    let d = r.domain.expect("gripper reads");
    assert_eq!(d.actions.len(), 3);
    assert_eq!(d.predicates.len(), 7);
    // Untyped: every parameter is an `object`.
    assert!(d.actions.iter().flat_map(|a| &a.params).all(|p| p.ty.text == "object"));
    let p = r.problem.expect("task01 reads");
    assert_eq!(p.name.text, "strips-gripper-x-1");
    let objects: Vec<(&str, &str)> = p.objects.iter().map(|o| (o.name.text.as_str(), o.ty.text.as_str())).collect();
    let want = ["rooma", "roomb", "ball4", "ball3", "ball2", "ball1", "left", "right"].map(|n| (n, "object"));
    assert_eq!(objects, want);
    assert_eq!(p.init.len(), 15);
    assert_eq!(p.goal.len(), 4);
}

#[test]
fn an_unclosed_paren_is_pointed_at_where_it_opens() {
    // The domain's last `)` is missing, so the `(` of `(define` is the one left open.
    let domain = POST.trim_end().strip_suffix(')').unwrap();
    let r = read(domain, POST_PROBLEM);
    let (_, d) = r.diagnostics.iter().find(|(f, d)| *f == File::Domain && d.is_error()).unwrap();
    assert_eq!((d.span.start, d.span.end), (0, 1));
    insta::assert_snapshot!("unclosed_paren", error_case(domain, POST_PROBLEM));
}

#[test]
fn an_unclosed_inner_paren_is_pointed_at_where_it_opens() {
    let domain = "(define (domain post) (:predicates (open ?b)";
    let r = read(domain, POST_PROBLEM);
    let (_, d) = r.diagnostics.iter().find(|(f, d)| *f == File::Domain && d.is_error()).unwrap();
    let at = domain.find("(:predicates").unwrap();
    assert_eq!((d.span.start, d.span.end), (at, at + 1));
    insta::assert_snapshot!("unclosed_inner_paren", error_case(domain, POST_PROBLEM));
}

#[test]
fn a_stray_close_paren_is_an_error() {
    let problem = POST_PROBLEM.replace("(:init (open b))", "(:init (open b)))");
    insta::assert_snapshot!("stray_close_paren", error_case(POST, &problem));
}

#[test]
fn an_unknown_predicate_in_a_precondition_is_an_error() {
    let domain = POST.replace(":precondition (open ?b)", ":precondition (and (open ?b) (empty ?b))");
    insta::assert_snapshot!("unknown_predicate", error_case(&domain, POST_PROBLEM));
}

#[test]
fn a_wrong_arity_in_an_effect_is_an_error() {
    let domain = POST.replace(":effect (in ?l ?b)", ":effect (and (in ?l) (not (open ?b)))");
    insta::assert_snapshot!("wrong_arity", error_case(&domain, POST_PROBLEM));
}

#[test]
fn an_unknown_parameter_type_is_an_error() {
    let domain = POST.replace(":parameters (?l - letter ?b - box)", ":parameters (?l - parcel ?b - box)");
    insta::assert_snapshot!("unknown_type", error_case(&domain, POST_PROBLEM));
}

#[test]
fn an_undeclared_variable_is_an_error() {
    let domain = POST.replace(":effect (in ?l ?b)", ":effect (in ?letter ?b)");
    insta::assert_snapshot!("undeclared_variable", error_case(&domain, POST_PROBLEM));
}

#[test]
fn a_duplicate_action_is_an_error() {
    let domain = POST.replace(
        "\n    :effect (in ?l ?b)))",
        "\n    :effect (in ?l ?b))\n  (:action post\n    :parameters (?b - box)\n    :effect (open ?b)))",
    );
    insta::assert_snapshot!("duplicate_action", error_case(&domain, POST_PROBLEM));
}

#[test]
fn an_or_precondition_is_unsupported() {
    let domain = POST.replace(":precondition (open ?b)", ":precondition (or (open ?b) (in ?l ?b))");
    insta::assert_snapshot!("or_precondition", error_case(&domain, POST_PROBLEM));
}

#[test]
fn an_either_type_is_unsupported() {
    let domain = POST.replace(":parameters (?l - letter ?b - box)", ":parameters (?l - (either letter box) ?b - box)");
    insta::assert_snapshot!("either_type", error_case(&domain, POST_PROBLEM));
}

#[test]
fn an_unknown_object_in_init_is_an_error() {
    let problem = POST_PROBLEM.replace("(:init (open b))", "(:init (open b) (open c))");
    insta::assert_snapshot!("unknown_object_in_init", error_case(POST, &problem));
}

#[test]
fn an_object_of_the_wrong_type_in_the_goal_is_an_error() {
    let problem = POST_PROBLEM.replace("(:goal (in a b))", "(:goal (in b b))");
    insta::assert_snapshot!("wrong_type_in_goal", error_case(POST, &problem));
}

#[test]
fn a_wrong_arity_in_init_is_an_error() {
    let problem = POST_PROBLEM.replace("(:init (open b))", "(:init (open b) (in a))");
    insta::assert_snapshot!("wrong_arity_in_init", error_case(POST, &problem));
}

#[test]
fn an_object_named_like_a_domain_constant_is_declared_twice() {
    let domain = POST.replace("(:types letter box)", "(:types letter box)\n  (:constants b - box)");
    insta::assert_snapshot!("object_is_a_constant", error_case(&domain, POST_PROBLEM));
}

#[test]
fn a_problem_diagnostic_points_only_into_the_problem() {
    // A problem's diagnostic cannot point into the domain's text: its spans would be read as
    // places in the problem's.
    let problems = [
        POST_PROBLEM.replace("(:goal (in a b))", "(:goal (in b b))"),
        POST_PROBLEM.replace("(:init (open b))", "(:init (open b) (in a))"),
    ];
    let domain = POST.replace("(:types letter box)", "(:types letter box)\n  (:constants b - box)");
    let cases = problems.iter().map(|p| (POST, p.as_str())).chain([(domain.as_str(), POST_PROBLEM)]);
    for (domain, problem) in cases {
        let r = read(domain, problem);
        let ds: Vec<_> = r.diagnostics.iter().filter(|(f, _)| *f == File::Problem).collect();
        assert!(!ds.is_empty(), "{}", rendered(&r, domain, problem));
        for (_, d) in ds {
            assert!(d.secondary.is_empty(), "{}", rendered(&r, domain, problem));
        }
    }
}

#[test]
fn a_problem_without_a_goal_is_an_error() {
    let problem = POST_PROBLEM.replace("\n  (:goal (in a b))", "");
    insta::assert_snapshot!("no_goal", error_case(POST, &problem));
}

#[test]
fn a_non_numeric_cost_is_an_error() {
    let domain = POST
        .replace(":typing)", ":typing :action-costs)")
        .replace("(open ?b - box))", "(open ?b - box))\n  (:functions (total-cost) - number)")
        .replace(":effect (in ?l ?b)", ":effect (and (in ?l ?b) (increase (total-cost) x))");
    insta::assert_snapshot!("non_numeric_cost", error_case(&domain, POST_PROBLEM));
}

/// The case domain with its precondition nested `ands` deep in conjunctions.
fn nested_precondition(ands: usize) -> String {
    // The atom on a line of its own, so that the snapshot shows it alone.
    let precondition = format!("{}\n(open ?b)\n{}", "(and ".repeat(ands), ")".repeat(ands));
    POST.replace(":precondition (open ?b)", &format!(":precondition\n{precondition}"))
}

#[test]
fn nesting_deeper_than_the_limit_is_an_error() {
    // With `(define` and `(:action`, the atom `(open ?b)` is the list one past the limit.
    let domain = nested_precondition(pddl_planner::sexp::MAX_NESTING - 2);
    let text = error_case(&domain, POST_PROBLEM);
    assert!(text.contains("P0003"), "{text}");
    insta::assert_snapshot!("too_deep", text);
}

#[test]
fn nesting_up_to_the_limit_is_read() {
    let domain = nested_precondition(pddl_planner::sexp::MAX_NESTING - 3);
    let r = read(&domain, POST_PROBLEM);
    assert!(r.diagnostics.is_empty(), "{}", rendered(&r, &domain, POST_PROBLEM));
    assert_eq!(r.domain.unwrap().actions[0].precondition.len(), 1);
}

#[test]
fn an_unsupported_requirement_is_a_warning_and_the_domain_still_reads() {
    let domain = POST.replace(":typing)", ":typing :conditional-effects)");
    let text = warning_case(&domain, POST_PROBLEM);
    let r = read(&domain, POST_PROBLEM);
    assert_eq!(r.domain.unwrap().actions.len(), 1);
    insta::assert_snapshot!("unsupported_requirement", text);
}

#[test]
fn a_problem_of_another_domain_is_a_warning() {
    let problem = POST_PROBLEM.replace("(:domain post)", "(:domain mail)");
    insta::assert_snapshot!("another_domain", warning_case(POST, &problem));
}

fn assert_spans_within(r: &Read, domain: &str, problem: &str) {
    for (file, d) in &r.diagnostics {
        let len = match file {
            File::Domain => domain.len(),
            File::Problem => problem.len(),
        };
        let spans = std::iter::once(d.span).chain(d.secondary.iter().map(|l| l.span));
        for s in spans {
            assert!(s.start <= s.end && s.end <= len, "{file:?} span {s:?} outside {len} bytes: {}", d.message);
        }
    }
}

/// A benchmark pair, the domain and a small problem of it.
fn benchmark_pair() -> impl Strategy<Value = (String, String)> {
    prop::sample::select(DOMAINS.to_vec()).prop_map(|d| (benchmark(d, "domain.pddl"), benchmark(d, "task01.pddl")))
}

/// Applies one mutation to a text at byte positions picked from `a` and `b`.
fn mutate(text: &str, kind: u8, a: usize, b: usize) -> String {
    let bytes = text.as_bytes();
    let (i, j) = (a % (bytes.len() + 1), b % (bytes.len() + 1));
    let (lo, hi) = (i.min(j), i.max(j));
    let out: Vec<u8> = match kind % 4 {
        0 => [&bytes[..lo], &bytes[hi..]].concat(),
        1 => [&bytes[..hi], &bytes[lo..]].concat(),
        2 => [&bytes[..i], b"(", &bytes[i..]].concat(),
        _ => [&bytes[..i], b")", &bytes[i..]].concat(),
    };
    String::from_utf8_lossy(&out).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn reading_arbitrary_text_never_panics(domain in any::<String>(), problem in any::<String>()) {
        let r = read(&domain, &problem);
        assert_spans_within(&r, &domain, &problem);
    }

    #[test]
    fn reading_parenthesised_noise_never_panics(
        domain in "[() a-z?:=-]{0,200}",
        problem in "[() a-z?:=-]{0,200}",
    ) {
        let r = read(&domain, &problem);
        assert_spans_within(&r, &domain, &problem);
    }

    #[test]
    fn reading_a_mutated_benchmark_never_panics(
        (domain, problem) in benchmark_pair(),
        mutations in prop::collection::vec((any::<bool>(), any::<u8>(), any::<usize>(), any::<usize>()), 1..4),
    ) {
        let (mut domain, mut problem) = (domain, problem);
        for (in_domain, kind, a, b) in mutations {
            let text = if in_domain { &mut domain } else { &mut problem };
            *text = mutate(text, kind, a, b);
        }
        let r = read(&domain, &problem);
        assert_spans_within(&r, &domain, &problem);
        prop_assert_eq!(r.domain.is_some(), !has_error(&r));
    }
}
