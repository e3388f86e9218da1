//! `rescue train` under load, over loopback: 50 event streams open and bursts of 1,000 API
//! requests while the run steps. No answer is lost or wrong, no stream is dropped, every stream
//! receives every step's event in order, and the server's memory stays flat. 20 s; ten minutes
//! with `FRAMESCRIPT_LONG=1`, nothing else differs.
//!
//! Checked against the run itself: the run is paused between bursts, and a paused server must
//! answer every request of a burst with the step it is paused at (and the same view of each
//! instance); while it runs, the step a request sees is never before one an earlier answer
//! showed. Every few bursts the run is rewound to step 0, as a trainer does, which also keeps
//! what the run holds to rewind bounded, so that any growth of memory is the server's own.
//! The requests per second, the 99th percentile of latency and the memory are printed, never
//! asserted.

mod support;

use axum::body::Bytes;
use axum::http::{Request, StatusCode};
use http_body_util::{BodyExt, Full};
use hyper_util::client::legacy::{connect::HttpConnector, Client};
use hyper_util::rt::TokioExecutor;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::process::Stdio;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use support::{Trainer, ANSWER};

type Http = Client<HttpConnector, Full<Bytes>>;

const STREAMS: usize = 50;
const BURST: usize = 1_000;
/// Requests of a burst in flight at once.
const IN_FLIGHT: usize = 100;
/// Steps a second while the run goes.
const SPEED: f64 = 20.0;
/// The run is rewound to step 0 once it has passed this step.
const REWIND_AFTER: u32 = 40;

#[derive(Clone)]
struct Server {
    address: String,
    token: String,
    http: Http,
}

impl Server {
    fn request(&self, method: &str, path: &str, body: Option<&Value>) -> Request<Full<Bytes>> {
        Request::builder()
            .method(method)
            .uri(format!("http://{}{path}", self.address))
            .header("host", &self.address)
            .header("authorization", format!("Bearer {}", self.token))
            .header("content-type", "application/json")
            .body(Full::new(Bytes::from(body.map(Value::to_string).unwrap_or_default())))
            .unwrap()
    }

    /// One request: its status, its JSON and how long it took, or why there was no answer.
    async fn call(
        &self,
        method: &str,
        path: &str,
        body: Option<&Value>,
    ) -> Result<(StatusCode, Value, Duration), String> {
        let sent = Instant::now();
        let answer = async {
            let response = self.http.request(self.request(method, path, body)).await.map_err(|e| e.to_string())?;
            let status = response.status();
            let bytes = response.into_body().collect().await.map_err(|e| e.to_string())?.to_bytes();
            let json = serde_json::from_slice(&bytes).map_err(|e| format!("not JSON ({e}): {bytes:?}"))?;
            Ok::<_, String>((status, json))
        };
        let (status, json) = tokio::time::timeout(ANSWER, answer)
            .await
            .map_err(|_| format!("{method} {path}: no answer within {ANSWER:?}"))?
            .map_err(|e| format!("{method} {path}: {e}"))?;
        Ok((status, json, sent.elapsed()))
    }

    /// A request that must succeed; its JSON.
    async fn ok(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let (status, json, _) = self.call(method, path, body.as_ref()).await.unwrap();
        assert_eq!(status, StatusCode::OK, "{method} {path}: {json}");
        json
    }
}

/// What one event stream received: the time of each step event, in order.
type Received = Arc<Mutex<Vec<u32>>>;

/// Reads an event stream until `stop`; fails if it ends before, or says a step stopped.
async fn stream(
    server: Server,
    received: Received,
    opened: Arc<AtomicU32>,
    mut stop: tokio::sync::watch::Receiver<bool>,
) -> Result<(), String> {
    let response = tokio::time::timeout(ANSWER, server.http.request(server.request("GET", "/api/events", None)))
        .await
        .map_err(|_| "the stream did not open".to_string())?
        .map_err(|e| e.to_string())?;
    if response.status() != StatusCode::OK {
        return Err(format!("the stream was refused: {}", response.status()));
    }
    opened.fetch_add(1, Ordering::SeqCst);
    let mut body = response.into_body();
    let mut text = String::new();
    loop {
        let frame = tokio::select! {
            frame = body.frame() => frame,
            _ = stop.changed() => return Ok(()),
        };
        let frame = match frame {
            Some(Ok(frame)) => frame,
            Some(Err(e)) => return Err(format!("the stream failed: {e}")),
            None => return Err("the server ended the stream".into()),
        };
        let Ok(data) = frame.into_data() else { continue };
        text.push_str(&String::from_utf8_lossy(&data));
        while let Some(end) = text.find("\n\n") {
            let event: String = text.drain(..end + 2).collect();
            let field = |name: &str| event.lines().find_map(|l| l.strip_prefix(name)).map(str::trim);
            match field("event:") {
                Some("step") => {
                    let line: Value = serde_json::from_str(field("data:").unwrap_or_default())
                        .map_err(|e| format!("a step event that is not JSON ({e}): {event:?}"))?;
                    let time =
                        line["time"].as_u64().ok_or_else(|| format!("a step event without its time: {event}"))?;
                    received.lock().unwrap().push(time as u32);
                }
                Some(other) => return Err(format!("an event `{other}`: {event}")),
                // Keep-alive comments.
                None => {}
            }
        }
    }
}

/// Samples the server's resident memory (kB) every half second until `stop`.
async fn sample_memory(pid: u32, samples: Arc<Mutex<Vec<(f64, u64)>>>, mut stop: tokio::sync::watch::Receiver<bool>) {
    let start = Instant::now();
    loop {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        let rss = status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok());
        if let Some(kb) = rss {
            samples.lock().unwrap().push((start.elapsed().as_secs_f64(), kb));
        }
        tokio::select! {
            _ = tokio::time::sleep(Duration::from_millis(500)) => {}
            _ = stop.changed() => return,
        }
    }
}

/// What a burst may check its answers against: the step the run is paused at, or (running)
/// the latest step any answer showed.
#[derive(Clone)]
struct Expect {
    paused_at: Option<u32>,
    seen: Arc<AtomicU32>,
    rules: Arc<String>,
    /// A paused run's view of each instance: every answer for it the same.
    views: Arc<Mutex<HashMap<String, Value>>>,
}

impl Expect {
    /// The step of a status or of what the centre knows: the one paused at, or not before one
    /// an answer showed before this request was sent.
    fn time(&self, answer: &Value, floor: u32) -> Result<(), String> {
        let time = answer["time"].as_u64().ok_or_else(|| format!("no time: {answer}"))? as u32;
        match self.paused_at {
            Some(t) if time != t => return Err(format!("paused at step {t}, the answer says {time}")),
            None if time < floor => return Err(format!("step {time} after an answer showed step {floor}")),
            _ => {}
        }
        self.seen.fetch_max(time, Ordering::SeqCst);
        Ok(())
    }
}

/// One request of a burst, checked; how long it took.
async fn one(server: &Server, expect: &Expect, pick: usize, name: &str) -> Result<Duration, String> {
    let floor = expect.seen.load(Ordering::SeqCst);
    let (method, path, body) = match pick {
        0 => ("GET", "/api/status".to_string(), None),
        1 => ("GET", "/api/known".to_string(), None),
        2 => ("GET", format!("/api/instance/{name}"), None),
        3 => ("GET", "/api/goals?limit=5".to_string(), None),
        4 => ("GET", "/api/rules".to_string(), None),
        _ => ("POST", "/api/correct".to_string(), Some(json!({ "instance": name, "goal": "none" }))),
    };
    let (status, answer, took) = server.call(method, &path, body.as_ref()).await?;
    let wrong = |why: String| format!("{method} {path}: {why}: {answer}");
    match (pick, status) {
        (0, StatusCode::OK) => {
            expect.time(&answer, floor).map_err(wrong)?;
            if answer["running"] != json!(expect.paused_at.is_none()) || !answer["stopped"].is_null() {
                return Err(wrong("the status does not say how the run is".into()));
            }
        }
        (1, StatusCode::OK) if answer["goals"].is_array() && answer["humans"].is_array() => {
            expect.time(&answer, floor).map_err(wrong)?
        }
        (2, StatusCode::OK) => {
            let goals = answer["goals"].as_array().cloned().unwrap_or_default();
            let value = &answer["goal"]["value"];
            if answer["instance"] != name || goals.is_empty() || !(value.is_null() || goals.contains(value)) {
                return Err(wrong("not a view of the instance".into()));
            }
            if expect.paused_at.is_some() {
                let mut views = expect.views.lock().unwrap();
                let first = views.entry(name.to_string()).or_insert_with(|| answer.clone());
                if *first != answer {
                    return Err(wrong(format!("paused, the instance was shown otherwise before: {first}")));
                }
            }
        }
        (3, StatusCode::OK) if answer.is_object() => {}
        (4, StatusCode::OK) if answer["text"].as_str() == Some(expect.rules.as_str()) => {}
        // A proposal, or its refusal with the reason (the rules say so already).
        (5, StatusCode::OK) if answer["proposal"].is_u64() && answer["differences"].is_array() => {}
        (5, StatusCode::BAD_REQUEST) if answer["error"].is_string() => {}
        _ => return Err(wrong(format!("answered {status}"))),
    }
    Ok(took)
}

/// A burst of requests, `IN_FLIGHT` at a time; the latency of each.
async fn burst(server: &Server, expect: &Expect, names: &[String], rng: &mut splitmix::SplitMix64) -> Vec<Duration> {
    let permits = Arc::new(tokio::sync::Semaphore::new(IN_FLIGHT));
    let mut tasks = tokio::task::JoinSet::new();
    for _ in 0..BURST {
        let pick = rng.weighted(&[30, 15, 35, 10, 5, 5]).unwrap();
        let name = names[rng.below(names.len() as u64) as usize].clone();
        let permit = permits.clone().acquire_owned().await.unwrap();
        let (server, expect) = (server.clone(), expect.clone());
        tasks.spawn(async move {
            let took = one(&server, &expect, pick, &name).await;
            drop(permit);
            took
        });
    }
    let mut took = Vec::with_capacity(BURST);
    while let Some(done) = tasks.join_next().await {
        took.push(done.unwrap().unwrap_or_else(|e| panic!("{e}")));
    }
    took
}

/// Resident memory's growth over `samples` by their least-squares line, kB.
fn trend(samples: &[(f64, u64)]) -> f64 {
    let n = samples.len() as f64;
    let (mx, my) = samples.iter().fold((0.0, 0.0), |(x, y), s| (x + s.0 / n, y + s.1 as f64 / n));
    let (sxy, sxx) =
        samples.iter().fold((0.0, 0.0), |(a, b), s| (a + (s.0 - mx) * (s.1 as f64 - my), b + (s.0 - mx).powi(2)));
    let span = samples.last().map_or(0.0, |l| l.0) - samples.first().map_or(0.0, |f| f.0);
    if sxx > 0.0 {
        sxy / sxx * span
    } else {
        0.0
    }
}

#[test]
fn rescue_train_serves_event_streams_and_bursts_of_requests_while_the_run_steps() {
    let duration = if framescript_testkit::crash::long() { Duration::from_secs(600) } else { Duration::from_secs(20) };
    let dir = tempfile::tempdir().unwrap();
    let trainer = Trainer::serve_telling(&dir.path().join("rules.fs"), Stdio::null());
    let pid = trainer.process.pid();
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().unwrap();
    runtime.block_on(async move {
        let http = Client::builder(TokioExecutor::new()).pool_max_idle_per_host(IN_FLIGHT).build(HttpConnector::new());
        let server = Server { address: trainer.address.clone(), token: trainer.token.clone(), http };
        let map = server.ok("GET", "/api/map", None).await;
        let names: Vec<String> = map["areas"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| format!("{}_{}", if a["kind"] == "road" { "road" } else { "building" }, a["id"]))
            .collect();
        let rules = server.ok("GET", "/api/rules", None).await["text"].as_str().unwrap().to_string();

        let (stop, stopping) = tokio::sync::watch::channel(false);
        let memory = Arc::new(Mutex::new(Vec::new()));
        let sampler = tokio::spawn(sample_memory(pid, memory.clone(), stopping.clone()));
        let received: Vec<Received> = (0..STREAMS).map(|_| Received::default()).collect();
        let opened = Arc::new(AtomicU32::new(0));
        let streams: Vec<_> = received
            .iter()
            .map(|r| tokio::spawn(stream(server.clone(), r.clone(), opened.clone(), stopping.clone())))
            .collect();
        // Every stream open before the first step.
        let opening = Instant::now();
        while opened.load(Ordering::SeqCst) < STREAMS as u32 {
            assert!(opening.elapsed() < ANSWER, "the event streams did not open");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }

        let mut rng = splitmix::SplitMix64::new(0x10ad);
        let seen = Arc::new(AtomicU32::new(0));
        let (mut segments, mut took, mut bursting, mut bursts) = (Vec::new(), Vec::new(), Duration::ZERO, 0);
        let started = Instant::now();
        // Bounded in count as well as in time.
        while started.elapsed() < duration && bursts < 10_000 {
            for paused in [false, true] {
                let paused_at = match paused {
                    false => {
                        server.ok("POST", "/api/control", Some(json!({ "action": "start", "speed": SPEED }))).await;
                        None
                    }
                    true => {
                        let status = server.ok("POST", "/api/control", Some(json!({ "action": "pause" }))).await;
                        Some(status["time"].as_u64().unwrap() as u32)
                    }
                };
                let expect =
                    Expect { paused_at, seen: seen.clone(), rules: Arc::new(rules.clone()), views: Arc::default() };
                let at = Instant::now();
                took.extend(burst(&server, &expect, &names, &mut rng).await);
                bursting += at.elapsed();
                bursts += 1;
            }
            let time = server.ok("GET", "/api/status", None).await["time"].as_u64().unwrap() as u32;
            if time > REWIND_AFTER {
                server.ok("POST", "/api/control", Some(json!({ "action": "rewind", "to": 0 }))).await;
                segments.push(time);
                seen.store(0, Ordering::SeqCst);
            }
        }
        let end = server.ok("GET", "/api/status", None).await["time"].as_u64().unwrap() as u32;
        segments.push(end);
        let events: Vec<u32> = segments.iter().flat_map(|&t| 0..t).collect();
        // Every stream has every step's event, in order.
        let waiting = Instant::now();
        while received.iter().any(|r| r.lock().unwrap().len() < events.len()) && waiting.elapsed() < ANSWER {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        stop.send(true).unwrap();
        for (i, s) in streams.into_iter().enumerate() {
            s.await.unwrap().unwrap_or_else(|e| panic!("event stream {i}: {e}"));
        }
        sampler.await.unwrap();
        for (i, r) in received.iter().enumerate() {
            let got = r.lock().unwrap();
            let first_wrong = got.iter().zip(&events).position(|(a, b)| a != b).unwrap_or(got.len().min(events.len()));
            assert!(
                *got == events,
                "event stream {i}: {} events for {} steps; the first that differs is #{first_wrong}: {:?} for {:?}",
                got.len(),
                events.len(),
                got.get(first_wrong),
                events.get(first_wrong)
            );
        }

        took.sort_unstable();
        let p99 = took[took.len() * 99 / 100];
        let samples = memory.lock().unwrap().clone();
        // After warm-up: the first quarter of the run.
        let warm: Vec<(f64, u64)> = samples.iter().copied().filter(|s| s.0 >= samples.last().unwrap().0 / 4.0).collect();
        let (first, last) = (warm.first().unwrap().1, warm.last().unwrap().1);
        let most = warm.iter().map(|s| s.1).max().unwrap();
        let growth = trend(&warm);
        eprintln!(
            "rescue train under load: {} s, {bursts} bursts, {} requests at {:.0} a second, p50 {:.2} ms, p99 {:.2} ms; \
             {STREAMS} streams each with all {} step events; {} rewinds; RSS {} kB at start, {first} kB after warm-up, \
             {last} kB at the end, at most {most} kB, trend {growth:+.0} kB after warm-up",
            started.elapsed().as_secs(),
            took.len(),
            took.len() as f64 / bursting.as_secs_f64(),
            took[took.len() / 2].as_secs_f64() * 1e3,
            p99.as_secs_f64() * 1e3,
            events.len(),
            segments.len() - 1,
            samples.first().unwrap().1,
        );
        // Flat: no trend beyond a quarter of the memory after warm-up, and 16 MB.
        assert!(
            growth < first as f64 / 4.0 + 16_384.0,
            "the server's memory grows: {growth:+.0} kB over the run after warm-up, from {first} kB"
        );
    });
}
