//! The trainer's interface over HTTP: control of the run, the views, corrections through
//! knowledge acquisition, and clear 4xx answers to malformed requests.

use axum::body::Body;
use axum::http::{Request, StatusCode};
use framescript_runtime::store::Store;
use http_body_util::BodyExt;
use rescue::rewind::RewindableRun;
use rescue::run::{RunOptions, System};
use rescue::web::{router, Access, Session, Shared};
use rescue_world::sim::{City, Params};
use serde_json::{json, Value};
use tower::ServiceExt;

fn session(rules: &str) -> Shared {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    let city = City::from_loaded(rescue_world::load_with(dir, &options).unwrap(), Params::default());
    let knowledge = framescript_runtime::Knowledge::parse("rules", rules).unwrap();
    Session::new(RewindableRun::new(System::new(city, knowledge, &RunOptions::default()).unwrap()))
}

/// The address the test server stands for, and its token.
const ADDRESS: &str = "127.0.0.1:7878";
const TOKEN: &str = "0123456789abcdef";

fn guarded(state: &Shared) -> axum::Router {
    router(state.clone(), Access::with_token(ADDRESS.parse().unwrap(), Some(TOKEN.into())))
}

/// A request as a script sends it: to this server, with its token.
fn request(method: &str, path: &str) -> axum::http::request::Builder {
    request_to(ADDRESS, method, path)
}

/// The same, naming `host` as the server it is for.
fn request_to(host: &str, method: &str, path: &str) -> axum::http::request::Builder {
    Request::builder()
        .method(method)
        .uri(path)
        .header("host", host)
        .header("authorization", format!("Bearer {TOKEN}"))
        .header("content-type", "application/json")
}

async fn send(state: &Shared, request: Request<Body>) -> (StatusCode, Value) {
    let response = guarded(state).oneshot(request).await.unwrap();
    let status = response.status();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    (status, serde_json::from_slice(&bytes).unwrap_or(Value::Null))
}

async fn call(state: &Shared, method: &str, path: &str, body: Option<Value>) -> (StatusCode, Value) {
    let request = request(method, path).body(body.map_or_else(Body::empty, |b| Body::from(b.to_string()))).unwrap();
    send(state, request).await
}

#[tokio::test]
async fn the_trainer_steps_rewinds_and_sees_what_the_centre_knows() {
    let s = session(rescue_centre::formulate::RULES);
    let (code, status) = call(&s, "GET", "/api/status", None).await;
    assert_eq!(
        (code, status),
        (
            StatusCode::OK,
            json!({ "time": 0, "running": false, "speed": 2.0, "stopped": null, "rules_file": null, "journaled": null, "orphaned": null })
        )
    );
    for _ in 0..5 {
        assert_eq!(call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await.0, StatusCode::OK);
    }
    let (_, known) = call(&s, "GET", "/api/known", None).await;
    assert_eq!(known["time"], 5);
    assert!(known["goals"].as_array().is_some_and(|g| !g.is_empty()));
    let (_, map) = call(&s, "GET", "/api/map", None).await;
    assert_eq!(map["areas"].as_array().map(Vec::len), Some(95));
    let (code, status) = call(&s, "POST", "/api/control", Some(json!({ "action": "rewind", "to": 2 }))).await;
    assert_eq!((code, status["time"].clone()), (StatusCode::OK, json!(2)));
    let (code, status) = call(&s, "POST", "/api/control", Some(json!({ "action": "start", "speed": 50.0 }))).await;
    assert_eq!((code, status["running"].clone(), status["speed"].clone()), (StatusCode::OK, json!(true), json!(50.0)));
}

#[tokio::test]
async fn a_correction_becomes_a_rule_live_on_the_next_step() {
    let s = session(rescue::paper::UNTRAINED);
    call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    // An unscouted building: the untrained rules say none; the trainer says scout.
    let (code, view) = call(&s, "GET", "/api/instance/building_247", None).await;
    assert_eq!(code, StatusCode::OK, "{view}");
    assert_eq!(view["goal"]["value"], "none");
    let (code, proposal) =
        call(&s, "POST", "/api/correct", Some(json!({ "instance": "building_247", "goal": "scout" }))).await;
    assert_eq!(code, StatusCode::OK, "{proposal}");
    let differences: Vec<String> =
        proposal["differences"].as_array().unwrap().iter().map(|d| d["text"].as_str().unwrap().to_string()).collect();
    let pick = differences.iter().position(|d| d == "this scouted == no").expect("the difference is offered");
    let id = proposal["proposal"].clone();
    let (code, kept) =
        call(&s, "POST", "/api/apply", Some(json!({ "proposal": id, "picks": [pick], "case": "building1" }))).await;
    assert_eq!(
        (code, kept["rule"].clone()),
        (StatusCode::OK, json!("if this scouted == no then scout because building1"))
    );
    let (_, rules) = call(&s, "GET", "/api/rules", None).await;
    assert!(rules["text"].as_str().unwrap().contains("if this scouted == no then scout because building1"));
    call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    let (_, known) = call(&s, "GET", "/api/known", None).await;
    let scouts = known["goals"].as_array().unwrap().iter().filter(|g| g["kind"] == "scout").count();
    assert!(scouts > 0, "the next step formulates scout goals: {known}");
    // The proposal was used: applying it again is refused.
    assert_eq!(
        call(&s, "POST", "/api/apply", Some(json!({ "proposal": id, "picks": [pick] }))).await.0,
        StatusCode::NOT_FOUND
    );
}

#[tokio::test]
async fn malformed_requests_get_4xx_and_change_nothing() {
    let s = session(rescue_centre::formulate::RULES);
    let before = call(&s, "GET", "/api/rules", None).await.1;
    let cases = [
        (
            "POST",
            "/api/control",
            Some(json!({ "action": "fly" })),
            StatusCode::BAD_REQUEST,
            "unknown action `fly` (known: start, pause, step, rewind)",
        ),
        (
            "POST",
            "/api/control",
            Some(json!({ "action": "rewind" })),
            StatusCode::BAD_REQUEST,
            "rewind needs `to`, the step to go back to",
        ),
        (
            "POST",
            "/api/control",
            Some(json!({ "action": "rewind", "to": 9 })),
            StatusCode::CONFLICT,
            "step 9 has not been run yet (the run is at step 0)",
        ),
        (
            "POST",
            "/api/control",
            Some(json!({ "action": "start", "speed": -1 })),
            StatusCode::BAD_REQUEST,
            "speed is steps a second, above 0 and at most 1000, not -1",
        ),
        ("GET", "/api/instance/tree_3", None, StatusCode::NOT_FOUND, ""),
        (
            "POST",
            "/api/correct",
            Some(json!({ "instance": "building_247", "goal": "dance" })),
            StatusCode::BAD_REQUEST,
            "",
        ),
        (
            "POST",
            "/api/apply",
            Some(json!({ "proposal": 99, "picks": [0] })),
            StatusCode::NOT_FOUND,
            "no proposal 99 (proposals end when a rule is added, the run is rewound or rules are loaded)",
        ),
    ];
    for (method, path, body, code, message) in cases {
        let (got, answer) = call(&s, method, path, body.clone()).await;
        assert_eq!(got, code, "{method} {path} {body:?}: {answer}");
        if !message.is_empty() {
            assert_eq!(answer["error"], message, "{method} {path}");
        } else {
            assert!(answer["error"].as_str().is_some_and(|e| !e.is_empty()), "{answer}");
        }
    }
    // Not JSON, JSON of the wrong shape, a path or route that does not parse: 4xx, with the
    // reason in the API's form.
    let (code, answer) = send(&s, request("POST", "/api/control").body(Body::from("{oops")).unwrap()).await;
    assert_eq!(code, StatusCode::BAD_REQUEST);
    assert!(answer["error"].as_str().unwrap().starts_with("Failed to parse the request body as JSON"), "{answer}");
    let (code, answer) = call(&s, "POST", "/api/control", Some(json!({ "action": "step", "extra": 1 }))).await;
    assert_eq!(code, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(answer["error"].as_str().unwrap().contains("unknown field `extra`"), "{answer}");
    let (code, answer) = call(&s, "GET", "/api/goal/seven", None).await;
    assert_eq!(code, StatusCode::BAD_REQUEST);
    assert!(answer["error"].as_str().unwrap().contains("Cannot parse"), "{answer}");
    assert_eq!(call(&s, "GET", "/api/nothing", None).await.1, json!({ "error": "Not Found" }));
    // A refused action changes nothing, not even the speed it came with.
    for body in [json!({ "action": "jump", "speed": 5 }), json!({ "action": "rewind", "speed": 5 })] {
        assert_eq!(call(&s, "POST", "/api/control", Some(body)).await.0, StatusCode::BAD_REQUEST);
    }
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["speed"], 2.0);
    assert_eq!(call(&s, "GET", "/api/rules", None).await.1, before);
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["time"], 0);
}

/// Steps to wait for goals of the kinds wanted.
const STEPS_FOR_GOALS: usize = 120;

/// The first goal of each kind named, stepping until there is one of each.
async fn goals_of(s: &Shared, kinds: &[&str]) -> Vec<u64> {
    let mut seen = std::collections::BTreeSet::new();
    for _ in 0..STEPS_FOR_GOALS {
        let (_, known) = call(s, "GET", "/api/known", None).await;
        let goals = known["goals"].as_array().unwrap();
        seen.extend(goals.iter().map(|g| g["kind"].to_string()));
        let found: Vec<u64> = kinds
            .iter()
            .filter_map(|k| goals.iter().find(|g| g["kind"] == *k).and_then(|g| g["id"].as_u64()))
            .collect();
        if found.len() == kinds.len() {
            return found;
        }
        call(s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    }
    panic!("no goals of each of {kinds:?} in {STEPS_FOR_GOALS} steps, only {seen:?}");
}

/// The built-in rules with fires put out before buildings are searched, as the simulated expert
/// wants (docs/expert.md): the built-in ones search the test city's burning building first.
fn fires_first() -> String {
    let (scout, or_else) =
        ("                if this scouted == no then scout because building1\n", "                else\n");
    let last = "                if this fieryness == inferno then douse because case_building_3\n";
    let rules = rescue_centre::formulate::RULES.replacen(&format!("{scout}{or_else}"), "", 1);
    assert!(rules.len() < rescue_centre::formulate::RULES.len() && rules.contains(last));
    rules.replacen(last, &format!("{last}{or_else}{scout}"), 1)
}

#[tokio::test]
async fn two_goals_are_ordered_through_knowledge_acquisition_and_the_page_is_served() {
    let s = session(&fires_first());
    let ids = goals_of(&s, &["clear", "douse", "scout"]).await;
    let (clear, douse, scout) = (ids[0], ids[1], ids[2]);
    // A goal explained: its history, and the rule that decides it with its cornerstone case.
    let (code, explained) = call(&s, "GET", &format!("/api/goal/{douse}"), None).await;
    assert_eq!(code, StatusCode::OK, "{explained}");
    assert_eq!(
        explained["goal"]["history"][0],
        json!({ "agent": null, "from": null, "reason": "the rules decide douse for building_248", "time": 5, "to": "formulated" })
    );
    assert_eq!(
        (explained["explanation"]["fired"].clone(), explained["explanation"]["cornerstone"]["name"].clone()),
        (
            json!({ "number": 2, "rule": "if this fieryness == heating then douse because case_building_1" }),
            json!("case_building_1")
        )
    );
    assert_eq!(call(&s, "GET", "/api/goal/99999", None).await.0, StatusCode::NOT_FOUND);
    let refused = [
        (json!({ "first": clear, "then": scout }), StatusCode::CONFLICT, "refuge clear goals already come before scout goals"),
        (
            json!({ "first": scout, "then": clear }),
            StatusCode::CONFLICT,
            "refuge clear goals come before scout goals: the order cannot say both (change the rule that says so first)",
        ),
        (json!({ "first": 99999, "then": clear }), StatusCode::NOT_FOUND, "no goal 99999"),
    ];
    for (body, code, message) in refused {
        let (got, answer) = call(&s, "POST", "/api/order", Some(body.clone())).await;
        assert_eq!((got, answer["error"].as_str().unwrap()), (code, message), "{body}");
    }
    let (code, answer) = call(&s, "POST", "/api/order", Some(json!({ "first": douse, "then": douse }))).await;
    assert_eq!(code, StatusCode::BAD_REQUEST, "{answer}");
    let before = call(&s, "GET", "/api/rules", None).await.1;
    assert_eq!(
        before["before"],
        json!([
            ["rescue", "scout"],
            ["critical rescue", "scout"],
            ["clear", "scout"],
            ["refuge clear", "scout"],
            ["douse", "scout"]
        ])
    );

    // Douse goals before clear goals: the two goals' classes are the case (the clear goal's road
    // is on the way to a refuge), picked like any other.
    let (code, proposal) = call(&s, "POST", "/api/order", Some(json!({ "first": douse, "then": clear }))).await;
    assert_eq!(
        (code, proposal["order"].clone()),
        (StatusCode::OK, json!({ "first": "douse", "then": "refuge clear" }))
    );
    let differences: Vec<&str> =
        proposal["differences"].as_array().unwrap().iter().map(|d| d["text"].as_str().unwrap()).collect();
    let picks: Vec<usize> = ["GoalA == douseGoal", "GoalB == refugeClearGoal"]
        .iter()
        .map(|p| differences.iter().position(|d| d == p).unwrap_or_else(|| panic!("{p} in {differences:?}")))
        .collect();
    let (code, kept) =
        call(&s, "POST", "/api/apply", Some(json!({ "proposal": proposal["proposal"], "picks": picks }))).await;
    assert_eq!(code, StatusCode::OK, "{kept}");
    let rule = kept["rule"].as_str().unwrap().to_string();
    assert!(rule.starts_with("if GoalA == douseGoal and GoalB == refugeClearGoal then true because "), "{rule}");
    let (_, after) = call(&s, "GET", "/api/rules", None).await;
    assert_eq!(
        after["before"],
        json!([
            ["rescue", "scout"],
            ["critical rescue", "scout"],
            ["clear", "scout"],
            ["refuge clear", "scout"],
            ["douse", "refuge clear"],
            ["douse", "scout"]
        ])
    );
    let order = after["trees"].as_array().unwrap().iter().find(|t| t["slot"] == "before").unwrap();
    assert_eq!((order["frame"].clone(), order["params"].clone()), (json!("goal_order"), json!(["GoalA", "GoalB"])));
    let last = order["rules"][0]["except"].as_array().unwrap().last().unwrap();
    assert_eq!(last["text"], rule);

    let text = |path: &'static str| {
        let s = s.clone();
        async move {
            let response = guarded(&s).oneshot(request("GET", path).body(Body::empty()).unwrap()).await.unwrap();
            String::from_utf8(response.into_body().collect().await.unwrap().to_bytes().to_vec()).unwrap()
        }
    };
    assert!(text("/").await.contains(r#"<canvas id="map">"#));
    let rules = text("/rules.fs").await;
    assert!(rules.contains(&rule), "{rules}");
    assert!(framescript_runtime::Knowledge::parse("saved", &rules).is_ok(), "the saved rules load again");
}

#[tokio::test]
async fn the_goals_table_lists_the_whole_run_by_state_and_kind() {
    let s = session(rescue_centre::formulate::RULES);
    for _ in 0..15 {
        call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    }
    let (code, all) = call(&s, "GET", "/api/goals?state=all&limit=100000", None).await;
    assert_eq!(code, StatusCode::OK, "{all}");
    let goals = all["goals"].as_array().unwrap();
    let total: u64 = all["counts"].as_array().unwrap().iter().map(|c| c[1].as_u64().unwrap()).sum();
    assert_eq!((total as usize, all["matching"].as_u64().unwrap() as usize), (goals.len(), goals.len()));
    let count = |state: &str| goals.iter().filter(|g| g["state"] == state).count();
    assert!(count("achieved") > 0, "goals were achieved in 15 steps: {all}");
    // Achieved long ago: listed by the table, not among the goals of the moment.
    let (_, achieved) = call(&s, "GET", "/api/goals?state=achieved", None).await;
    assert_eq!(achieved["matching"].as_u64().unwrap() as usize, count("achieved"));
    assert!(achieved["goals"].as_array().unwrap().iter().all(|g| g["state"] == "achieved"));
    let (_, known) = call(&s, "GET", "/api/known", None).await;
    let now: Vec<&Value> = known["goals"].as_array().unwrap().iter().collect();
    let final_now = now.iter().filter(|g| ["achieved", "failed", "dropped"].contains(&g["state"].as_str().unwrap()));
    assert!(final_now.count() < count("achieved"), "ended goals stay in the table, not on the map's list");
    // Open by default; a kind and a limit.
    let (_, open) = call(&s, "GET", "/api/goals", None).await;
    let finals = count("achieved") + count("failed") + count("dropped");
    assert_eq!(open["matching"].as_u64().unwrap() as usize, goals.len() - finals);
    let (_, scouts) = call(&s, "GET", "/api/goals?state=all&kind=scout&limit=2", None).await;
    assert_eq!(scouts["goals"].as_array().unwrap().len(), 2);
    assert!(scouts["goals"].as_array().unwrap().iter().all(|g| g["kind"] == "scout"));
    assert_eq!(scouts["matching"].as_u64().unwrap() as usize, goals.iter().filter(|g| g["kind"] == "scout").count());
    for (query, message) in [
        ("state=asleep", "unknown state `asleep` (known: open, all, or a goal's state such as formulated or achieved)"),
        ("kind=nap", "unknown goal kind `nap` (known: rescue, douse, clear, scout)"),
    ] {
        let (code, answer) = call(&s, "GET", &format!("/api/goals?{query}"), None).await;
        assert_eq!((code, answer["error"].as_str()), (StatusCode::BAD_REQUEST, Some(message)));
    }
    assert_eq!(call(&s, "GET", "/api/goals?colour=red", None).await.0, StatusCode::BAD_REQUEST);
    assert_eq!(call(&s, "GET", "/api/goals?limit=-1", None).await.0, StatusCode::BAD_REQUEST);
}

#[tokio::test]
async fn a_step_that_fails_stops_the_run_and_says_why() {
    // Rules that cannot say a human is not buried.
    let rules = rescue_centre::formulate::RULES.replace("range [non_buried, buried]", "range [trapped, buried]");
    let s = session(&rules);
    let (code, answer) = call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    assert_eq!(code, StatusCode::INTERNAL_SERVER_ERROR);
    let why = answer["error"].as_str().unwrap().to_string();
    assert!(
        why.starts_with("step 0 failed: the rules cannot decide: refused: `non_buried` is outside the range"),
        "{why}"
    );
    let (_, status) = call(&s, "GET", "/api/status", None).await;
    assert_eq!((status["time"].clone(), status["stopped"].clone()), (json!(0), json!(why)));
    // Rules that can: the run goes on, and the reason is gone.
    let (code, _) = call(&s, "POST", "/api/load", Some(json!({ "text": rescue_centre::formulate::RULES }))).await;
    assert_eq!(code, StatusCode::OK);
    assert_eq!(call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await.0, StatusCode::OK);
    let (_, status) = call(&s, "GET", "/api/status", None).await;
    assert_eq!((status["time"].clone(), status["stopped"].clone()), (json!(1), Value::Null));
}

#[tokio::test]
async fn a_rule_added_ends_the_other_proposals() {
    let s = session(rescue::paper::UNTRAINED);
    call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    let propose = |instance: &'static str| {
        let s = s.clone();
        async move { call(&s, "POST", "/api/correct", Some(json!({ "instance": instance, "goal": "scout" }))).await.1 }
    };
    let (first, second) = (propose("building_247").await, propose("building_248").await);
    let pick = |p: &Value| p["differences"].as_array().unwrap().iter().position(|d| d["text"] == "this scouted == no");
    let body = json!({ "proposal": first["proposal"], "picks": [pick(&first).unwrap()] });
    assert_eq!(call(&s, "POST", "/api/apply", Some(body)).await.0, StatusCode::OK);
    // The second was made against the rules before: it would place its rule by old numbers.
    let body = json!({ "proposal": second["proposal"], "picks": [pick(&second).unwrap()] });
    assert_eq!(call(&s, "POST", "/api/apply", Some(body)).await.0, StatusCode::NOT_FOUND);
}

/// A rule tree as indented lines: exceptions one level in.
fn outline(rules: &Value, depth: usize, out: &mut String) {
    for r in rules.as_array().unwrap() {
        out.push_str(&format!("{}{}. {}\n", "  ".repeat(depth), r["number"], r["text"].as_str().unwrap()));
        outline(&r["except"], depth + 1, out);
    }
}

#[tokio::test]
async fn each_slot_has_its_rule_tree() {
    let s = session(rescue_centre::formulate::RULES);
    let (_, rules) = call(&s, "GET", "/api/rules", None).await;
    let mut out = String::new();
    for t in rules["trees"].as_array().unwrap() {
        out.push_str(&format!("{}.{} {}\n", t["frame"].as_str().unwrap(), t["slot"].as_str().unwrap(), t["params"]));
        outline(&t["rules"], 1, &mut out);
    }
    insta::assert_snapshot!(out);
}

#[tokio::test]
async fn rules_are_saved_to_their_file_and_loaded_from_the_interface() {
    let s = session(rescue::paper::UNTRAINED);
    let (code, answer) = call(&s, "POST", "/api/save", None).await;
    assert_eq!(code, StatusCode::CONFLICT, "{answer}");
    // Rules that do not check: refused with the diagnostics, nothing changes.
    let before = call(&s, "GET", "/api/rules", None).await.1;
    let (code, answer) = call(
        &s,
        "POST",
        "/api/load",
        Some(json!({ "text": "building ako object with\n    goal:\n        range [none, scout\n", "name": "bad.fs" })),
    )
    .await;
    assert_eq!(code, StatusCode::BAD_REQUEST);
    assert!(answer["error"].as_str().unwrap().contains("bad.fs:3:"), "{answer}");
    assert_eq!(call(&s, "GET", "/api/rules", None).await.1, before);
    // The built-in rules, loaded: the next step decides with them.
    let (code, _) = call(&s, "POST", "/api/load", Some(json!({ "text": rescue_centre::formulate::RULES }))).await;
    assert_eq!(code, StatusCode::OK);
    call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    let (_, known) = call(&s, "GET", "/api/known", None).await;
    assert!(known["goals"].as_array().unwrap().iter().any(|g| g["kind"] == "scout"), "{known}");

    // Kept in a file: each correction is journaled as it is made; saving folds the journal
    // into the file; rules loaded from the page are saved to it at once.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rules.fs");
    std::fs::write(&path, rescue::paper::UNTRAINED).unwrap();
    let training = {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
        let city = City::from_loaded(rescue_world::load(dir).unwrap(), Params::default());
        let (store, knowledge) = Store::open(&path).unwrap();
        let mut system = System::new(city, knowledge, &RunOptions::default()).unwrap();
        system.centre.mirror_mut().kb_mut().keep_in(store);
        RewindableRun::new(system)
    };
    let s = Session::new(training);
    let (_, status) = call(&s, "GET", "/api/status", None).await;
    assert_eq!(
        (status["rules_file"].clone(), status["journaled"].clone()),
        (json!(path.display().to_string()), json!(0))
    );
    call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
    let (_, proposal) =
        call(&s, "POST", "/api/correct", Some(json!({ "instance": "building_247", "goal": "scout" }))).await;
    let pick = proposal["differences"].as_array().unwrap().iter().position(|d| d["text"] == "this scouted == no");
    let body = json!({ "proposal": proposal["proposal"], "picks": [pick.unwrap()], "case": "building1" });
    assert_eq!(call(&s, "POST", "/api/apply", Some(body)).await.0, StatusCode::OK);
    let rule = "if this scouted == no then scout because building1";
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["journaled"], 1);
    // Not saved yet, and not lost: the file is as it was, and opening it replays the journal.
    assert_eq!(std::fs::read_to_string(&path).unwrap(), rescue::paper::UNTRAINED);
    let (_, reopened) = Store::open(&path).unwrap();
    assert!(reopened.save_text().contains(rule), "the journal holds the rule");
    let (code, answer) = call(&s, "POST", "/api/save", None).await;
    assert_eq!((code, answer["saved"].clone()), (StatusCode::OK, json!(path.display().to_string())));
    let saved = std::fs::read_to_string(&path).unwrap();
    assert!(saved.contains(rule), "{saved}");
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["journaled"], 0);
    assert_eq!(call(&s, "GET", "/api/rules", None).await.1["text"], saved);
    let (code, _) = call(&s, "POST", "/api/load", Some(json!({ "text": rescue_centre::formulate::RULES }))).await;
    assert_eq!(code, StatusCode::OK);
    let builtin = rescue_centre::formulate::builtin_knowledge().save_text();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), builtin);
    assert_eq!(Store::open(&path).unwrap().1.save_text(), builtin);

    // The file's folder gone: a correction or a load that cannot be kept is refused (5xx) and
    // the rules the run decides with stay as they were.
    std::fs::remove_dir_all(dir.path()).unwrap();
    let before = call(&s, "GET", "/api/rules", None).await.1;
    let (_, proposal) =
        call(&s, "POST", "/api/correct", Some(json!({ "instance": "building_247", "goal": "douse" }))).await;
    assert!(!proposal["differences"].as_array().unwrap().is_empty(), "{proposal}");
    let body = json!({ "proposal": proposal["proposal"], "picks": [0], "accept": true });
    let (code, answer) = call(&s, "POST", "/api/apply", Some(body)).await;
    assert_eq!(code, StatusCode::INTERNAL_SERVER_ERROR, "{answer}");
    assert!(answer["error"].as_str().unwrap().contains("journal"), "{answer}");
    assert_eq!(call(&s, "GET", "/api/rules", None).await.1, before);
    let (code, answer) = call(&s, "POST", "/api/load", Some(json!({ "text": rescue::paper::UNTRAINED }))).await;
    assert_eq!(code, StatusCode::INTERNAL_SERVER_ERROR, "{answer}");
    let message = answer["error"].as_str().unwrap();
    assert!(message.ends_with("nor the old ones written back: they are no longer kept in the file"), "{message}");
    assert_eq!(call(&s, "GET", "/api/rules", None).await.1, before);
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["rules_file"], Value::Null);
}

/// What a page elsewhere, or a program without the token, may try: each is refused with 403 and
/// changes nothing.
#[tokio::test]
async fn requests_from_elsewhere_are_refused() {
    let s = session(rescue_centre::formulate::RULES);
    let step = || Body::from(json!({ "action": "step" }).to_string());
    let forbidden = |(code, answer): (StatusCode, Value)| {
        assert_eq!(code, StatusCode::FORBIDDEN, "{answer}");
        answer["error"].as_str().unwrap_or_default().to_string()
    };
    // DNS rebinding: a name that resolves to loopback, with this port.
    let why =
        forbidden(send(&s, request_to("evil.example:7878", "GET", "/api/rules").body(Body::empty()).unwrap()).await);
    assert!(why.contains("`evil.example:7878`") && why.contains("127.0.0.1:7878 or localhost:7878"), "{why}");
    // Another port of this host is another origin.
    forbidden(send(&s, request_to("127.0.0.1:7879", "GET", "/api/status").body(Body::empty()).unwrap()).await);
    let no_host = Request::builder().uri("/api/status").header("authorization", format!("Bearer {TOKEN}"));
    forbidden(send(&s, no_host.body(Body::empty()).unwrap()).await);
    // A state-changing request from another origin, or marked cross-site by the browser.
    let why = forbidden(
        send(&s, request("POST", "/api/control").header("origin", "http://evil.example").body(step()).unwrap()).await,
    );
    assert!(why.contains("http://evil.example"), "{why}");
    forbidden(
        send(&s, request("POST", "/api/control").header("origin", "http://localhost:7879").body(step()).unwrap()).await,
    );
    forbidden(
        send(&s, request("POST", "/api/load").header("sec-fetch-site", "cross-site").body(Body::from("{}")).unwrap())
            .await,
    );
    forbidden(
        send(&s, request("POST", "/api/save").header("sec-fetch-site", "same-site").body(Body::empty()).unwrap()).await,
    );
    // Without the token, or with a wrong one: the API, the rules file and the page.
    for path in ["/api/status", "/api/rules", "/rules.fs", "/api/events", "/", "/?token=wrong"] {
        let bare = Request::builder().uri(path).header("host", ADDRESS);
        let why = forbidden(send(&s, bare.body(Body::empty()).unwrap()).await);
        assert!(why.contains("token"), "{path}: {why}");
        let wrong =
            Request::builder().uri(path).header("host", ADDRESS).header("authorization", "Bearer 0123456789abcdeX");
        forbidden(send(&s, wrong.body(Body::empty()).unwrap()).await);
    }
    let cookie = Request::builder()
        .uri("/api/status")
        .header("host", ADDRESS)
        .header("cookie", "framescript_token_7879=0123456789abcdef");
    forbidden(send(&s, cookie.body(Body::empty()).unwrap()).await);
    let bare = Request::builder()
        .method("POST")
        .uri("/api/control")
        .header("host", ADDRESS)
        .header("content-type", "application/json");
    forbidden(send(&s, bare.body(step()).unwrap()).await);
    // Nothing changed.
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["time"], 0);

    // What is let in: its own origin, `localhost` with its port, the cookie the page's first load sets.
    let own = request("POST", "/api/control")
        .header("origin", "http://127.0.0.1:7878")
        .header("sec-fetch-site", "same-origin");
    assert_eq!(send(&s, own.body(step()).unwrap()).await.0, StatusCode::OK);
    let local = request_to("localhost:7878", "POST", "/api/control").header("origin", "http://localhost:7878");
    assert_eq!(send(&s, local.body(step()).unwrap()).await.0, StatusCode::OK);
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["time"], 2);
    let first = Request::builder().uri(format!("/?token={TOKEN}")).header("host", ADDRESS);
    let response = guarded(&s).oneshot(first.body(Body::empty()).unwrap()).await.unwrap();
    assert_eq!(response.status(), StatusCode::SEE_OTHER);
    assert_eq!(response.headers()["location"], "/");
    let set = response.headers()["set-cookie"].to_str().unwrap().to_string();
    assert_eq!(set, format!("framescript_token_7878={TOKEN}; Path=/; HttpOnly; SameSite=Strict"));
    let cookie = format!("other=1; {}", set.split(';').next().unwrap());
    // A cookie of the name set first by another server on this host does not shut it out.
    let cookie = format!("framescript_token_7878=other; {cookie}");
    let lower = Request::builder()
        .uri("/api/status")
        .header("host", ADDRESS)
        .header("authorization", format!("bearer {TOKEN}"));
    assert_eq!(guarded(&s).oneshot(lower.body(Body::empty()).unwrap()).await.unwrap().status(), StatusCode::OK);
    for path in ["/", "/api/status", "/rules.fs"] {
        let with = Request::builder().uri(path).header("host", ADDRESS).header("cookie", &cookie);
        let response = guarded(&s).oneshot(with.body(Body::empty()).unwrap()).await.unwrap();
        assert_eq!(response.status(), StatusCode::OK, "{path}");
    }
}

#[tokio::test]
async fn without_a_token_only_the_host_and_origin_are_checked() {
    let s = session(rescue_centre::formulate::RULES);
    let open = router(s.clone(), Access::with_token(ADDRESS.parse().unwrap(), None));
    let bare = Request::builder().uri("/api/status").header("host", ADDRESS);
    assert_eq!(open.clone().oneshot(bare.body(Body::empty()).unwrap()).await.unwrap().status(), StatusCode::OK);
    let elsewhere = Request::builder().uri("/api/status").header("host", "evil.example:7878");
    assert_eq!(
        open.clone().oneshot(elsewhere.body(Body::empty()).unwrap()).await.unwrap().status(),
        StatusCode::FORBIDDEN
    );
    let foreign = Request::builder()
        .method("POST")
        .uri("/api/control")
        .header("host", ADDRESS)
        .header("origin", "http://evil.example")
        .header("content-type", "application/json")
        .body(Body::from(json!({ "action": "step" }).to_string()))
        .unwrap();
    assert_eq!(open.oneshot(foreign).await.unwrap().status(), StatusCode::FORBIDDEN);
    assert_eq!(call(&s, "GET", "/api/status", None).await.1["time"], 0);
}

#[tokio::test]
async fn a_body_too_large_is_413_and_event_streams_are_limited() {
    let s = session(rescue_centre::formulate::RULES);
    let text = "% padding\n".repeat(rescue::web::MAX_BODY / 10 + 1);
    let body = json!({ "text": text }).to_string();
    let (code, answer) = send(&s, request("POST", "/api/load").body(Body::from(body)).unwrap()).await;
    assert_eq!(code, StatusCode::PAYLOAD_TOO_LARGE, "{answer}");
    assert!(answer["error"].as_str().is_some_and(|e| !e.is_empty()), "{answer}");
    assert_eq!(
        call(&s, "GET", "/api/rules", None).await.1["text"],
        rescue_centre::formulate::builtin_knowledge().save_text()
    );
    // Streams held open up to the limit; one more is refused; one closed frees its place.
    let mut open = Vec::new();
    for _ in 0..rescue::web::MAX_EVENT_STREAMS {
        let response = guarded(&s).oneshot(request("GET", "/api/events").body(Body::empty()).unwrap()).await.unwrap();
        assert_eq!(response.status(), StatusCode::OK);
        open.push(response);
    }
    let response = guarded(&s).oneshot(request("GET", "/api/events").body(Body::empty()).unwrap()).await.unwrap();
    assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
    let answer: Value = serde_json::from_slice(&response.into_body().collect().await.unwrap().to_bytes()).unwrap();
    assert!(answer["error"].as_str().unwrap().contains("64 event streams are open"), "{answer}");
    open.pop();
    let response = guarded(&s).oneshot(request("GET", "/api/events").body(Body::empty()).unwrap()).await.unwrap();
    assert_eq!(response.status(), StatusCode::OK);
}

/// The events of a stream read so far: (event, data), until `until` accepts one.
async fn read_events(body: &mut Body, until: impl Fn(&str, &str) -> bool) -> Vec<(String, String)> {
    let (mut text, mut events) = (String::new(), Vec::new());
    loop {
        let frame = tokio::time::timeout(std::time::Duration::from_secs(30), body.frame()).await;
        let frame = frame.expect("an event within 30 s").expect("the stream goes on").unwrap();
        text.push_str(&String::from_utf8_lossy(&frame.into_data().unwrap_or_default()));
        while let Some(end) = text.find("\n\n") {
            let event: String = text.drain(..end + 2).collect();
            let field = |name: &str| event.lines().find_map(|l| l.strip_prefix(name)).unwrap_or("").trim().to_string();
            events.push((field("event:"), field("data:")));
            let (name, data) = events.last().unwrap();
            if until(name, data) {
                return events;
            }
        }
    }
}

#[tokio::test]
async fn a_stream_too_slow_for_the_run_is_told_how_many_events_it_missed() {
    let s = session(rescue_centre::formulate::RULES);
    let response = guarded(&s).oneshot(request("GET", "/api/events").body(Body::empty()).unwrap()).await.unwrap();
    let mut body = response.into_body();
    // Not read while the run steps past what is kept for it.
    let steps = rescue::web::EVENTS_KEPT + 6;
    for _ in 0..steps {
        assert_eq!(call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await.0, StatusCode::OK);
    }
    let last = json!(steps - 1);
    let events = read_events(&mut body, |name, data| {
        name == "step" && serde_json::from_str::<Value>(data).unwrap()["time"] == last
    })
    .await;
    assert_eq!(events[0], ("lagged".to_string(), "6".to_string()), "{events:?}");
    let times: Vec<String> = events[1..]
        .iter()
        .map(|(name, data)| format!("{name} {}", serde_json::from_str::<Value>(data).unwrap()["time"]))
        .collect();
    let expected: Vec<String> = (6..steps).map(|t| format!("step {t}")).collect();
    assert_eq!(times, expected);
}

#[tokio::test]
async fn a_goal_shows_the_expansions_kept_to_fall_back_on() {
    let s = session(rescue_centre::formulate::RULES);
    for _ in 0..40 {
        call(&s, "POST", "/api/control", Some(json!({ "action": "step" }))).await;
        let (_, known) = call(&s, "GET", "/api/known", None).await;
        for g in known["goals"].as_array().unwrap() {
            let (_, detail) = call(&s, "GET", &format!("/api/goal/{}", g["id"]), None).await;
            let goal = &detail["goal"];
            let Some(first) = goal["alternatives"].as_array().and_then(|a| a.first()) else { continue };
            let what = first["what"].as_str().unwrap();
            assert!(what.starts_with("another "), "{first}");
            assert!(first["cost"].as_u64().unwrap() > 0 && first["duration"].is_u64(), "{first}");
            assert!(!first["plan"].as_array().unwrap().is_empty(), "{first}");
            assert_ne!(first["plan"], goal["plan"], "an alternative is another plan");
            // COMMIT said what it chose and what it kept.
            let commit = goal["history"].as_array().unwrap().iter().rev().find(|t| t["to"] == "committed").unwrap();
            let reason = commit["reason"].as_str().unwrap();
            assert!(
                reason.starts_with("commits to ") && reason.contains(&format!("kept to fall back on: {what} (")),
                "{reason}"
            );
            return;
        }
    }
    panic!("no goal with an expansion kept in 40 steps");
}
