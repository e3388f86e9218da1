//! The project's goal reasoner as a team of RCRS agents ([`agent`]): one connection and one
//! thread per entity the kernel gives, the command centre's knowledge only from what its own
//! agent senses and the reports it hears on the radio, its plans sent back the same way
//! ([`plans`]). [`play`] joins a kernel as real teams do, asking for each type of entity until
//! the kernel has no more of it, and plays until the kernel shuts the run down.

pub mod agent;
pub mod error;
pub mod plans;

pub use agent::Bandwidth;
use agent::{AgentRun, Joined};
pub use error::TeamError;
use framescript_runtime::Knowledge;
use rescue_rcrs::frame::write_error;
use rescue_rcrs::{read_frame, write_frame, EntityUrn, Message};
use std::collections::BTreeMap;
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

/// How the team joins.
#[derive(Debug, Clone)]
pub struct TeamOptions {
    pub kernel: SocketAddr,
    /// How long to wait for the kernel to listen (RCRS allows minutes for it to start).
    pub connect_timeout: Duration,
    /// How long an agent waits for the kernel's next message (the start included).
    pub read_timeout: Duration,
    /// How the kernel counts a radio channel's bandwidth.
    pub bandwidth: Bandwidth,
    /// How the hosted centre expands its goals.
    pub planner: rescue_centre::plan::Planner,
}

/// How the team's run went, agent by agent.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TeamRun {
    pub agents: Vec<AgentRun>,
}

impl TeamRun {
    /// Per agent and step, from its `KA_SENSE` read to its last command written, µs, sorted.
    pub fn agent_latencies_us(&self) -> Vec<u64> {
        let mut v: Vec<u64> =
            self.agents.iter().flat_map(|a| a.timeline.iter().map(|t| t.done_us - t.sensed_us)).collect();
        v.sort_unstable();
        v
    }

    /// Per step, the team's latency: from the last `KA_SENSE` any agent read to the last command
    /// any agent wrote, µs, sorted. This is what a kernel's think time has to cover.
    pub fn step_latencies_us(&self) -> Vec<u64> {
        let mut by_step: BTreeMap<i32, (u64, u64)> = BTreeMap::new();
        for t in self.agents.iter().flat_map(|a| &a.timeline) {
            let e = by_step.entry(t.time).or_insert((0, 0));
            *e = (e.0.max(t.sensed_us), e.1.max(t.done_us));
        }
        let mut v: Vec<u64> = by_step.values().map(|(sensed, done)| done.saturating_sub(*sensed)).collect();
        v.sort_unstable();
        v
    }
}

/// The entity types a team asks for, one connection each, in this order.
pub const REQUESTED: [EntityUrn; 6] = [
    EntityUrn::FIRE_BRIGADE,
    EntityUrn::POLICE_FORCE,
    EntityUrn::AMBULANCE_TEAM,
    EntityUrn::FIRE_STATION,
    EntityUrn::POLICE_OFFICE,
    EntityUrn::AMBULANCE_CENTRE,
];

/// Joins the kernel with as many agents as it gives and plays the run with `knowledge`. Each
/// agent's thread starts as soon as the kernel gives it its entity, so agents build their state
/// while the others join.
pub fn play(options: &TeamOptions, knowledge: &Knowledge) -> Result<TeamRun, TeamError> {
    let clock = Instant::now();
    let mut threads = Vec::new();
    let mut streams = Vec::new();
    let joining = join_all(options, |j| {
        streams.push(j.stream.try_clone().map_err(|e| TeamError::Io(e.to_string()))?);
        let (knowledge, timeout, bandwidth) = (knowledge.clone(), options.read_timeout, options.bandwidth);
        let planner = options.planner.clone();
        threads.push(std::thread::spawn(move || agent::play(j, &knowledge, timeout, bandwidth, &planner, clock)));
        Ok(())
    });
    if joining.is_err() {
        // The agents already playing stop with their connections.
        for s in &streams {
            let _ = s.shutdown(std::net::Shutdown::Both);
        }
    }
    let mut agents = Vec::new();
    let mut failed = joining.err();
    for t in threads {
        match t.join() {
            Ok(Ok(run)) => agents.push(run),
            Ok(Err(e)) => failed = failed.or(Some(e)),
            Err(_) => failed = failed.or(Some(TeamError::Kernel("an agent's thread panicked".into()))),
        }
    }
    match failed {
        Some(e) => Err(e),
        None if agents.is_empty() => Err(TeamError::NoEntities),
        None => Ok(TeamRun { agents }),
    }
}

/// Asks for each type in turn until the kernel has no more of it, handing each entity given to
/// `start`.
fn join_all(options: &TeamOptions, mut start: impl FnMut(Joined) -> Result<(), TeamError>) -> Result<(), TeamError> {
    let mut request_id = 0;
    let mut first = true;
    for urn in REQUESTED {
        loop {
            request_id += 1;
            let mut stream = if first { wait_for_kernel(options)? } else { connect(options)? };
            first = false;
            match join(&mut stream, request_id, urn)? {
                Some((id, entities, config)) => start(Joined { stream, request_id, id, urn, entities, config })?,
                None => break,
            }
        }
    }
    Ok(())
}

fn connect(options: &TeamOptions) -> Result<TcpStream, TeamError> {
    let s = TcpStream::connect_timeout(&options.kernel, Duration::from_secs(10)).map_err(|e| TeamError::NoKernel {
        addr: options.kernel,
        seconds: 10.0,
        error: e.to_string(),
    })?;
    s.set_nodelay(true).map_err(|e| TeamError::Io(e.to_string()))?;
    s.set_read_timeout(Some(options.read_timeout)).map_err(|e| TeamError::Io(e.to_string()))?;
    Ok(s)
}

/// The first connection, tried again until the kernel listens or the connect timeout passes.
fn wait_for_kernel(options: &TeamOptions) -> Result<TcpStream, TeamError> {
    let start = Instant::now();
    loop {
        match connect(options) {
            Ok(s) => return Ok(s),
            Err(e) if start.elapsed() >= options.connect_timeout => {
                let error = match e {
                    TeamError::NoKernel { error, .. } => error,
                    other => other.to_string(),
                };
                return Err(TeamError::NoKernel {
                    addr: options.kernel,
                    seconds: options.connect_timeout.as_secs_f64(),
                    error,
                });
            }
            Err(_) => std::thread::sleep(Duration::from_millis(200)),
        }
    }
}

type Offer = (rescue_rcrs::EntityId, Vec<rescue_rcrs::Entity>, std::collections::BTreeMap<String, String>);

/// Asks for an entity of `urn`: `None` when the kernel has no more.
fn join(stream: &mut TcpStream, request_id: i32, urn: EntityUrn) -> Result<Option<Offer>, TeamError> {
    let kernel = |e: String| TeamError::Kernel(format!("joining as {urn}: {e}"));
    let connect = Message::Connect {
        request_id,
        version: rescue_rcrs::message::VERSION,
        name: "rescue-team".into(),
        requested: vec![urn],
    };
    write_frame(stream, &connect.encode()).map_err(|e| kernel(write_error(e).to_string()))?;
    let bytes = read_frame(stream, rescue_rcrs::frame::DEFAULT_LIMIT).map_err(|e| kernel(e.to_string()))?;
    match Message::decode(&bytes).map_err(|e| kernel(e.to_string()))? {
        // The agent acknowledges once it has built its state from what it was given.
        Message::ConnectOk { request_id: r, agent, entities, config } if r == request_id => {
            Ok(Some((agent, entities, config)))
        }
        Message::ConnectError { request_id: r, .. } if r == request_id => Ok(None),
        other => Err(kernel(format!("the kernel answered {}", other.name()))),
    }
}
