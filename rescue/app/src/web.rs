//! The trainer's interface over HTTP, its server side: the run under the trainer's
//! control ([`RewindableRun`]) behind a JSON API, with each step sent to the browser as it happens
//! (server-sent events). Every correction goes through the live knowledge base's knowledge
//! acquisition; a malformed request or a refused correction gets a 4xx answer with its reason
//! and changes nothing.
//!
//! | request | answer |
//! |---|---|
//! | `GET /api/status` | the step, whether it runs, its speed, why it stopped (a step that failed), the rules file, the corrections journaled since the last save, and those of a journal found orphaned at start |
//! | `POST /api/control` `{"action": "start" \| "pause" \| "step" \| "rewind", "to": T, "speed": S}` | the status after it |
//! | `GET /api/map` | the map's geometry ([`MapView`]) |
//! | `GET /api/known` | what the centre knows and its goals ([`KnownView`]) |
//! | `GET /api/instance/NAME` | an instance's slots and why its goal is what it is ([`InstanceView`]) |
//! | `GET /api/goals?state=S&kind=K&limit=N` | the goals table over the whole run: counts by state, and the first N goals in state S (`open` by default, `all`, or a state) of kind K |
//! | `GET /api/goal/ID` | a goal with its history, and the explanation of its target's goal |
//! | `POST /api/correct` `{"instance": NAME, "goal": VALUE}` | the proposal: cornerstone beside the case, the differences |
//! | `POST /api/apply` `{"proposal": ID, "picks": [I, ...], "case": NAME, "accept": BOOL}` | the new rule, live from the next step; 409 with the cases it would change unless accepted |
//! | `POST /api/order` `{"first": GOAL, "then": GOAL}` | a proposal, as from `correct`, that goals of `first`'s kind come before goals of `then`'s |
//! | `GET /api/rules` | the rules as saved text, each slot's rule tree, the goal order's pairs |
//! | `GET /rules.fs` | the same, as a file |
//! | `POST /api/save` | the rules written to the file given with `--kb` (atomically; corrections are journaled beside it as they are made); 409 without one |
//! | `POST /api/load` `{"text": RULES, "name": NAME}` | the rules used from the next step and saved to the rules file; 400 with the diagnostics if they do not check |
//! | `GET /` | the page |
//! | `GET /api/events` | a stream of events: `step` with each step's line, `stopped` with why a step failed, `lagged` with how many events a stream too slow for the run missed |
//!
//! Every refusal, axum's own included, is `{"error": REASON}`.
//!
//! # Who may drive it
//!
//! The server binds to loopback, and trusts no other origin ([`Access`]): a page on another
//! site must not step the run or overwrite the rules file, through the browser of the trainer
//! or through DNS rebinding.
//!
//! - A request whose `Host` is not the address and port the server is bound to (or
//!   `localhost` with that port) is refused with 403.
//! - A request that changes anything (any method but `GET` and `HEAD`) whose `Origin` is not
//!   the server's own, or, without `Origin`, whose `Sec-Fetch-Site` is neither `same-origin`
//!   nor `none`, is refused with 403.
//! - Each start makes a secret token, printed in the address to open (`/?token=TOKEN`). The
//!   page's first load with it sets it as a cookie named after the port (cookies are scoped
//!   by host, not port) and leads to `/`; scripts send `Authorization: Bearer TOKEN`. Every
//!   request but the page's first needs it, with 403 otherwise. `--no-token` turns this off,
//!   for scripted use on a trusted machine.
//! - A request body above [`MAX_BODY`] bytes gets 413; at most [`MAX_EVENT_STREAMS`] event
//!   streams are open at once (503 beyond).

use crate::rewind::{RewindError, RewindableRun};
use crate::run::StepLine;
use crate::view::{GoalsView, InstanceView, KnownView, MapView, Showing};
use axum::extract::{Path, Query, State};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use framescript::kb::Value;
use framescript_runtime::acquire::Proposal;
use rescue_centre::centre::{Centre, CentreError};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::broadcast;

/// Steps a second when running, unless told otherwise.
pub const DEFAULT_SPEED: f64 = 2.0;
/// The largest request body taken, in bytes: a knowledge base loaded as text is the largest.
pub const MAX_BODY: usize = 4 << 20;
/// Event streams open at once, at most.
pub const MAX_EVENT_STREAMS: usize = 64;
/// Events kept for a stream that has not read them yet; a stream further behind gets a
/// `lagged` event with how many it missed.
pub const EVENTS_KEPT: usize = 64;

/// Who may drive the server: requests naming the address it is bound to, from its own origin,
/// with the token of this start (see the module docs).
#[derive(Debug, Clone)]
pub struct Access {
    /// `Host` values of this server: its address and port, and `localhost` with the port.
    hosts: Vec<String>,
    /// The origins of its own pages.
    origins: Vec<String>,
    port: u16,
    token: Option<String>,
}

/// The system gave no random bytes for a token.
#[derive(Debug, thiserror::Error)]
#[error("cannot make a token: {0}")]
pub struct NoToken(pub getrandom::Error);

impl Access {
    /// Access to a server bound to `address`, with a fresh secret token.
    pub fn new(address: std::net::SocketAddr) -> Result<Access, NoToken> {
        let mut bytes = [0u8; 24];
        getrandom::fill(&mut bytes).map_err(NoToken)?;
        let token = bytes.iter().map(|b| format!("{b:02x}")).collect();
        Ok(Access::with_token(address, Some(token)))
    }

    /// Access to a server bound to `address` with this token, or with none (`--no-token`).
    pub fn with_token(address: std::net::SocketAddr, token: Option<String>) -> Access {
        let port = address.port();
        let mut hosts = vec![address.to_string(), format!("localhost:{port}")];
        if port == 80 {
            // Browsers leave the default port out of Host and Origin.
            hosts.extend([address.ip().to_string(), "localhost".to_string()]);
        }
        let origins = hosts.iter().map(|h| format!("http://{h}")).collect();
        Access { hosts, origins, port, token }
    }

    /// The address to open in a browser: the page, with the token when there is one.
    pub fn url(&self) -> String {
        match &self.token {
            Some(token) => format!("http://{}/?token={token}", self.hosts[0]),
            None => format!("http://{}/", self.hosts[0]),
        }
    }

    pub fn token(&self) -> Option<&str> {
        self.token.as_deref()
    }

    /// The cookie holding the token: named after the port, as cookies are scoped by host.
    pub fn cookie_name(&self) -> String {
        format!("framescript_token_{}", self.port)
    }

    /// Why a request is refused, if it is.
    fn refusal(&self, request: &axum::extract::Request) -> Option<Response> {
        use axum::http::{header, Method};
        let headers = request.headers();
        let text = |name: header::HeaderName| headers.get(name).and_then(|v| v.to_str().ok());
        // A Host header that is not text is no host of ours; without one (HTTP/2), the
        // authority of the request's address.
        let host = match headers.get(header::HOST) {
            Some(v) => v.to_str().ok(),
            None => request.uri().authority().map(|a| a.as_str()),
        };
        if !host.is_some_and(|h| self.hosts.iter().any(|ours| ours.eq_ignore_ascii_case(h))) {
            let reason = format!(
                "the request is for host {}, not this server ({}): it is refused, as a page elsewhere could \
                 have sent it",
                host.map_or("(none)".to_string(), |h| format!("`{h}`")),
                self.hosts.join(" or ")
            );
            return Some(Rejection(StatusCode::FORBIDDEN, reason).into_response());
        }
        if !matches!(*request.method(), Method::GET | Method::HEAD) {
            let foreign = match (text(header::ORIGIN), text(header::HeaderName::from_static("sec-fetch-site"))) {
                (Some(origin), _) => (!self.origins.iter().any(|o| o.eq_ignore_ascii_case(origin))).then_some(origin),
                (None, Some(site)) => (site != "same-origin" && site != "none").then_some(site),
                (None, None) => None,
            };
            if let Some(from) = foreign {
                let reason =
                    format!("a request from `{from}` may not change anything here: only this server's own page may");
                return Some(Rejection(StatusCode::FORBIDDEN, reason).into_response());
            }
        }
        let token = self.token.as_deref()?;
        // The scheme is case-insensitive (RFC 7235).
        let bearer = text(header::AUTHORIZATION)
            .and_then(|v| v.split_once(' '))
            .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
            .map(|(_, token)| token.trim());
        // Any cookie of the name: another server on this host may set one of its own first.
        let name = self.cookie_name();
        let mut cookies = headers
            .get_all(header::COOKIE)
            .iter()
            .filter_map(|v| v.to_str().ok())
            .flat_map(|v| v.split(';'))
            .filter_map(|pair| pair.trim().split_once('='))
            .filter(|(n, _)| *n == name)
            .map(|(_, value)| value);
        if bearer.is_some_and(|given| same_secret(given, token)) || cookies.any(|given| same_secret(given, token)) {
            return None;
        }
        // The page's first load: the token in the address becomes a cookie.
        let in_query =
            request.uri().query().into_iter().flat_map(|q| q.split('&')).find_map(|p| p.strip_prefix("token="));
        if request.uri().path() == "/" && in_query.is_some_and(|given| same_secret(given, token)) {
            let cookie = format!("{}={token}; Path=/; HttpOnly; SameSite=Strict", self.cookie_name());
            return Some(
                (StatusCode::SEE_OTHER, [(header::LOCATION, "/".to_string()), (header::SET_COOKIE, cookie)])
                    .into_response(),
            );
        }
        let reason = "this server needs the token it printed when it started: open the address it printed \
                      (`/?token=...`), or send `Authorization: Bearer TOKEN`";
        Some(Rejection(StatusCode::FORBIDDEN, reason.into()).into_response())
    }
}

/// Compares a given secret with the token in time that does not depend on where they differ.
fn same_secret(given: &str, token: &str) -> bool {
    let (a, b) = (given.as_bytes(), token.as_bytes());
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Refuses what [`Access`] refuses before any route sees it.
async fn guard(
    State(access): State<Arc<Access>>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    match access.refusal(&request) {
        Some(refusal) => refusal,
        None => next.run(request).await,
    }
}

/// The server's state: the run, and the proposals the trainer is choosing from.
pub struct Session {
    training: RewindableRun,
    running: bool,
    speed: f64,
    proposals: HashMap<u64, Proposal>,
    next_proposal: u64,
    events: broadcast::Sender<Event>,
    /// Event streams open now.
    streams: Arc<std::sync::atomic::AtomicUsize>,
    /// Why the run stopped by itself, until it steps again.
    stopped: Option<String>,
}

pub type Shared = Arc<Mutex<Session>>;

impl Session {
    /// A session over `training`. When its rules are kept in a file (a store given to the
    /// centre's knowledge base), every accepted correction is journaled to it as it is made,
    /// and `POST /api/save` writes the file.
    pub fn new(training: RewindableRun) -> Shared {
        let (events, _) = broadcast::channel(EVENTS_KEPT);
        Arc::new(Mutex::new(Session {
            training,
            running: false,
            speed: DEFAULT_SPEED,
            proposals: HashMap::new(),
            next_proposal: 1,
            events,
            streams: Arc::default(),
            stopped: None,
        }))
    }

    fn centre(&mut self) -> &mut Centre {
        &mut self.training.system.centre
    }

    /// One step, told to every listener; a step that fails stops the run (it stays at the
    /// step's start) and says why.
    fn step(&mut self) -> Result<StepLine, StepFailed> {
        match self.training.step() {
            Ok(line) => {
                self.stopped = None;
                let _ = self
                    .events
                    .send(Event::default().event("step").data(serde_json::to_string(&line).unwrap_or_default()));
                Ok(line)
            }
            Err(error) => {
                let failed = StepFailed { time: self.training.time(), error: Box::new(error) };
                let why = failed.to_string();
                self.running = false;
                self.stopped = Some(why.clone());
                let _ = self.events.send(Event::default().event("stopped").data(why));
                Err(failed)
            }
        }
    }

    /// Keeps a proposal for `POST /api/apply`, answering with it and its number.
    fn offer(&mut self, proposal: Proposal) -> serde_json::Value {
        let id = self.next_proposal;
        self.next_proposal += 1;
        let mut answer = serde_json::to_value(&proposal).unwrap_or_default();
        answer["proposal"] = id.into();
        self.proposals.insert(id, proposal);
        answer
    }

    fn status(&self) -> serde_json::Value {
        let store = self.training.system.centre.mirror().kb().kept_in();
        serde_json::json!({
            "time": self.training.time(),
            "running": self.running,
            "speed": self.speed,
            "stopped": self.stopped,
            "rules_file": store.map(|s| s.path().display().to_string()),
            "journaled": store.map(|s| s.pending()),
            // Corrections of a journal found orphaned by a hand edit at start, moved aside.
            "orphaned": store.and_then(|s| s.orphaned()).map(|o| serde_json::json!({
                "journal": o.path.display().to_string(),
                "corrections": o.edits.iter().map(|e| e.describe()).collect::<Vec<_>>(),
            })),
        })
    }
}

/// A step of the run that failed; the run stays at the step's start.
#[derive(Debug, thiserror::Error)]
#[error("step {time} failed: {error}")]
struct StepFailed {
    time: u32,
    error: Box<CentreError>,
}

/// A 4xx or 5xx answer with its reason.
struct Rejection(StatusCode, String);

impl IntoResponse for Rejection {
    fn into_response(self) -> Response {
        (self.0, Json(serde_json::json!({ "error": self.1 }))).into_response()
    }
}

fn bad(reason: impl Into<String>) -> Rejection {
    Rejection(StatusCode::BAD_REQUEST, reason.into())
}

type Answer = Result<Json<serde_json::Value>, Rejection>;

fn lock(state: &Shared) -> Result<std::sync::MutexGuard<'_, Session>, Rejection> {
    state.lock().map_err(|_| Rejection(StatusCode::INTERNAL_SERVER_ERROR, "the session failed earlier".into()))
}

/// The API's routes, behind [`Access`].
pub fn router(state: Shared, access: Access) -> Router {
    Router::new()
        .route("/api/status", get(status))
        .route("/api/control", post(control))
        .route("/api/map", get(map))
        .route("/api/known", get(known))
        .route("/api/instance/{name}", get(instance))
        .route("/api/goals", get(goals))
        .route("/api/goal/{id}", get(goal))
        .route("/api/correct", post(correct))
        .route("/api/apply", post(apply))
        .route("/api/order", post(order))
        .route("/api/rules", get(rules))
        .route("/api/save", post(save))
        .route("/api/load", post(load))
        .route("/api/events", get(events))
        .route("/", get(page))
        .route("/rules.fs", get(rules_file))
        .with_state(state)
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::map_response(json_errors))
        .layer(axum::middleware::from_fn_with_state(Arc::new(access), guard))
}

/// axum's own refusals (a body that is not JSON, a field unknown, a path or query that does not
/// parse) are plain text: they are given the API's form, `{"error": REASON}`, like the rest.
async fn json_errors(response: Response) -> Response {
    let status = response.status();
    let json = response
        .headers()
        .get(axum::http::header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(b"application/json"));
    if !status.is_client_error() || json {
        return response;
    }
    let bytes = axum::body::to_bytes(response.into_body(), 64 * 1024).await.unwrap_or_default();
    let text = String::from_utf8_lossy(&bytes);
    let reason = match text.trim() {
        "" => status.canonical_reason().unwrap_or("the request is malformed").to_string(),
        t => t.to_string(),
    };
    Rejection(status, reason).into_response()
}

/// The interface itself: one page, its script and style inline.
async fn page() -> axum::response::Html<&'static str> {
    axum::response::Html(include_str!("../web/index.html"))
}

async fn status(State(state): State<Shared>) -> Answer {
    Ok(Json(lock(&state)?.status()))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Control {
    action: String,
    to: Option<u32>,
    speed: Option<f64>,
}

async fn control(State(state): State<Shared>, Json(c): Json<Control>) -> Answer {
    // Checked whole before anything changes.
    if let Some(speed) = c.speed {
        if !(speed > 0.0 && speed <= 1000.0) {
            return Err(bad(format!("speed is steps a second, above 0 and at most 1000, not {speed}")));
        }
    }
    match c.action.as_str() {
        "start" | "pause" | "step" => {}
        "rewind" if c.to.is_none() => return Err(bad("rewind needs `to`, the step to go back to")),
        "rewind" => {}
        other => return Err(bad(format!("unknown action `{other}` (known: start, pause, step, rewind)"))),
    }
    blocking(state, move |s| {
        match c.action.as_str() {
            "start" => s.running = true,
            "pause" => s.running = false,
            "step" => {
                s.step().map_err(|e| Rejection(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
                s.running = false;
            }
            _ => {
                let to = c.to.unwrap_or_default();
                s.training.rewind(to).map_err(|e| match e {
                    RewindError::Future(..) | RewindError::Past(..) => Rejection(StatusCode::CONFLICT, e.to_string()),
                    _ => Rejection(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()),
                })?;
                s.running = false;
                s.stopped = None;
                s.proposals.clear();
            }
        }
        if let Some(speed) = c.speed {
            s.speed = speed;
        }
        Ok(Json(s.status()))
    })
    .await
}

/// Runs `work` on the session off the async threads: a step can take as long as the centre's
/// deadline, and other requests are served meanwhile.
async fn blocking<F>(state: Shared, work: F) -> Answer
where
    F: FnOnce(&mut Session) -> Answer + Send + 'static,
{
    tokio::task::spawn_blocking(move || work(&mut *lock(&state)?))
        .await
        .map_err(|e| Rejection(StatusCode::INTERNAL_SERVER_ERROR, format!("the request failed: {e}")))?
}

async fn map(State(state): State<Shared>) -> Answer {
    let s = lock(&state)?;
    Ok(Json(serde_json::to_value(MapView::of(s.training.system.sim.city())).unwrap_or_default()))
}

async fn known(State(state): State<Shared>) -> Answer {
    let s = lock(&state)?;
    let sys = &s.training.system;
    let view = KnownView::of(sys.sim.city(), &sys.uplink.centre, &sys.centre, s.training.time());
    Ok(Json(serde_json::to_value(view).unwrap_or_default()))
}

async fn instance(State(state): State<Shared>, Path(name): Path<String>) -> Answer {
    let mut s = lock(&state)?;
    let view = InstanceView::of(s.centre(), &name).map_err(|e| Rejection(StatusCode::NOT_FOUND, e.to_string()))?;
    Ok(Json(serde_json::to_value(view).unwrap_or_default()))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalQuery {
    state: Option<String>,
    kind: Option<String>,
    limit: Option<usize>,
}

/// Goals listed per page: the goals table.
const GOALS_LISTED: usize = 300;

async fn goals(State(state): State<Shared>, Query(q): Query<GoalQuery>) -> Answer {
    use rescue_centre::goal::GoalKind;
    let showing = q.state.as_deref().unwrap_or("open");
    let showing = Showing::parse(showing).ok_or_else(|| {
        bad(format!("unknown state `{showing}` (known: open, all, or a goal's state such as formulated or achieved)"))
    })?;
    if let Some(k) = q.kind.as_deref().filter(|k| GoalKind::parse(k).is_none()) {
        return Err(bad(format!("unknown goal kind `{k}` (known: rescue, douse, clear, scout)")));
    }
    let s = lock(&state)?;
    let view =
        GoalsView::of(s.training.system.centre.goals(), showing, q.kind.as_deref(), q.limit.unwrap_or(GOALS_LISTED));
    Ok(Json(serde_json::to_value(view).unwrap_or_default()))
}

/// A goal with its history, and why the rules decide it: the explanation of its target's goal.
async fn goal(State(state): State<Shared>, Path(id): Path<u32>) -> Answer {
    let mut s = lock(&state)?;
    let goal = s
        .centre()
        .goals()
        .get(framescript_runtime::goals::GoalId(id))
        .cloned()
        .ok_or_else(|| Rejection(StatusCode::NOT_FOUND, format!("no goal {id}")))?;
    let target =
        InstanceView::of(s.centre(), &goal.target).map_err(|e| Rejection(StatusCode::NOT_FOUND, e.to_string()))?;
    Ok(Json(serde_json::json!({ "goal": goal, "explanation": target.goal })))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Correct {
    instance: String,
    goal: String,
}

async fn correct(State(state): State<Shared>, Json(c): Json<Correct>) -> Answer {
    let mut s = lock(&state)?;
    let kb = s.centre().mirror_mut().kb_mut();
    let proposal = kb.correct(&c.instance, "goal", &[], Value::Atom(c.goal.clone())).map_err(|e| bad(e.to_string()))?;
    Ok(Json(s.offer(proposal)))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Apply {
    proposal: u64,
    picks: Vec<usize>,
    case: Option<String>,
    #[serde(default)]
    accept: bool,
}

async fn apply(State(state): State<Shared>, Json(a): Json<Apply>) -> Answer {
    let mut s = lock(&state)?;
    let proposal = s.proposals.get(&a.proposal).cloned().ok_or_else(|| {
        Rejection(
            StatusCode::NOT_FOUND,
            format!(
                "no proposal {} (proposals end when a rule is added, the run is rewound or rules are loaded)",
                a.proposal
            ),
        )
    })?;
    let kb = s.centre().mirror_mut().kb_mut();
    let update = kb.apply(&proposal, &a.picks, a.case.as_deref()).map_err(|e| bad(e.to_string()))?;
    if !update.changes.is_empty() && !a.accept {
        let changes = serde_json::to_value(&update.changes).unwrap_or_default();
        return Err(Rejection(
            StatusCode::CONFLICT,
            format!("the rule changes the answer for stored cases (send `accept` to keep it): {changes}"),
        ));
    }
    let rule = update.rule_text.clone();
    kb.commit(update).map_err(|e| Rejection(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    s.centre().rules_changed();
    // Every other proposal placed its rule by the numbers of the rules before this one.
    s.proposals.clear();
    Ok(Json(serde_json::json!({ "rule": rule })))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct OrderRequest {
    first: u32,
    then: u32,
}

/// Two goals, and which comes first: a correction of the goal order `before(A, B)` with the
/// two goals' classes as the case (`docs/language.md`, knowledge acquisition), applied like any other.
async fn order(State(state): State<Shared>, Json(o): Json<OrderRequest>) -> Answer {
    use framescript_runtime::goals::GoalId;
    let mut s = lock(&state)?;
    let class = |s: &mut Session, id: u32| {
        let system = &s.training.system;
        system
            .centre
            .class_of(GoalId(id), &system.uplink.centre)
            .ok_or_else(|| Rejection(StatusCode::NOT_FOUND, format!("no goal {id}")))
    };
    let (first, then) = (class(&mut s, o.first)?, class(&mut s, o.then)?);
    if first == then {
        return Err(bad(format!(
            "goals {} and {} are both {} goals: the order is between classes of goals",
            o.first,
            o.then,
            first.name()
        )));
    }
    let order = s.centre().order();
    if order.before(first, then) {
        return Err(Rejection(
            StatusCode::CONFLICT,
            format!("{} goals already come before {} goals", first.name(), then.name()),
        ));
    }
    if order.before(then, first) {
        return Err(Rejection(
            StatusCode::CONFLICT,
            format!(
                "{} goals come before {} goals: the order cannot say both (change the rule that says so first)",
                then.name(),
                first.name()
            ),
        ));
    }
    let kb = s.centre().mirror_mut().kb_mut();
    let args = [first.frame(), then.frame()];
    let proposal = kb
        .correct(rescue_centre::centre::ORDER, "before", &args, Value::Atom("true".into()))
        .map_err(|e| bad(e.to_string()))?;
    let mut answer = s.offer(proposal);
    answer["order"] = serde_json::json!({ "first": first.name(), "then": then.name() });
    Ok(Json(answer))
}

async fn rules(State(state): State<Shared>) -> Answer {
    let s = lock(&state)?;
    let centre = &s.training.system.centre;
    let knowledge = centre.mirror().kb().knowledge();
    let trees = framescript_runtime::tree::rule_trees(knowledge.kb());
    let order: Vec<(&str, &str)> = centre.order().pairs().into_iter().map(|(a, b)| (a.name(), b.name())).collect();
    Ok(Json(serde_json::json!({ "text": knowledge.save_text(), "trees": trees, "before": order })))
}

/// Writes the rules to the file they are kept in, atomically (a crash midway leaves the old
/// file whole), and starts its journal afresh.
async fn save(State(state): State<Shared>) -> Answer {
    let mut s = lock(&state)?;
    let kb = s.centre().mirror_mut().kb_mut();
    let path = kb.kept_in().map(|s| s.path().display().to_string()).ok_or_else(|| {
        Rejection(
            StatusCode::CONFLICT,
            "the run uses the built-in rules: there is no file to save to (download /rules.fs)".into(),
        )
    })?;
    kb.save().map_err(|e| Rejection(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    let bytes = kb.knowledge().save_text().len();
    Ok(Json(serde_json::json!({ "saved": path, "bytes": bytes })))
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Load {
    text: String,
    #[serde(default)]
    name: Option<String>,
}

/// Decides with other rules from the next step on; rules that do not check are refused with
/// their diagnostics, and nothing changes.
async fn load(State(state): State<Shared>, Json(l): Json<Load>) -> Answer {
    let name = l.name.unwrap_or_else(|| "the loaded rules".into());
    let knowledge = framescript_runtime::Knowledge::parse(&name, &l.text).map_err(|e| bad(e.to_string()))?;
    let mut s = lock(&state)?;
    let s = &mut *s;
    let sys = &mut s.training.system;
    sys.centre.use_rules(knowledge, sys.sim.city(), &sys.uplink.centre).map_err(|e| match e {
        // The rules are fine; the file they are kept in could not be written.
        CentreError::Store(_) | CentreError::StoreLost(_) => {
            Rejection(StatusCode::INTERNAL_SERVER_ERROR, e.to_string())
        }
        CentreError::Rules(_) => bad(e.to_string()),
    })?;
    s.proposals.clear();
    Ok(Json(serde_json::json!({ "loaded": name })))
}

/// The rules as a file to download, in the formatter's canonical layout.
async fn rules_file(State(state): State<Shared>) -> Result<Response, Rejection> {
    let mut s = lock(&state)?;
    let text = s.centre().mirror().kb().knowledge().save_text();
    Ok(([(axum::http::header::CONTENT_TYPE, "text/plain; charset=utf-8")], text).into_response())
}

/// An open event stream, counted while it lives.
struct StreamSlot(Arc<std::sync::atomic::AtomicUsize>);

impl Drop for StreamSlot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

async fn events(
    State(state): State<Shared>,
) -> Result<Sse<impl tokio_stream::Stream<Item = Result<Event, std::convert::Infallible>>>, Rejection> {
    use std::sync::atomic::Ordering;
    use tokio_stream::wrappers::errors::BroadcastStreamRecvError;
    use tokio_stream::StreamExt;
    let s = lock(&state)?;
    let taken =
        s.streams.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| (n < MAX_EVENT_STREAMS).then_some(n + 1));
    if taken.is_err() {
        return Err(Rejection(
            StatusCode::SERVICE_UNAVAILABLE,
            format!("{MAX_EVENT_STREAMS} event streams are open already: close one first"),
        ));
    }
    let slot = StreamSlot(s.streams.clone());
    let receiver = s.events.subscribe();
    let stream = tokio_stream::wrappers::BroadcastStream::new(receiver).map(move |event| {
        // The slot goes with the stream, when the client goes.
        let _ = &slot;
        // A client that reads slower than the run steps misses events: it is told how many,
        // so that it asks again for what they said, instead of being left with a gap.
        Ok(event.unwrap_or_else(|BroadcastStreamRecvError::Lagged(missed)| {
            Event::default().event("lagged").data(missed.to_string())
        }))
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

/// Steps the run while it is started, at its speed.
pub async fn drive(state: Shared) {
    loop {
        let shared = state.clone();
        let wait = tokio::task::spawn_blocking(move || {
            let mut s = shared.lock().ok()?;
            if s.running {
                // A failure stops the run and is told to the page (`Session::step`).
                let _ = s.step();
            }
            Some(Duration::from_secs_f64(1.0 / s.speed))
        })
        .await;
        let Ok(Some(wait)) = wait else { return };
        tokio::time::sleep(wait).await;
    }
}
