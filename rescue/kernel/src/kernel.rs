//! The kernel's run: binding, waiting for agents, and the steps. Every connection is served
//! by its [`proxy`](crate::proxy); this loop alone owns the simulator, the radio and the
//! entities, so agents cannot reach each other but through it.

use crate::controlled::{Body, Controlled};
use crate::proxy::{self, Event, Writer};
use rescue_rcrs::translate::{self, Untranslatable};
use rescue_rcrs::{Act, AgentCommand, ChangeSet, EntityId, EntityUrn, Message};
use rescue_world::map::BuildingKind;
use rescue_world::settings::ChannelKind;
use rescue_world::sim::perception::Sight;
use rescue_world::sim::radio::{Budget, Message as RadioMessage};
use rescue_world::sim::world::World;
use rescue_world::sim::{City, Command, HumanKind, Radio, Simulation};
use std::collections::{BTreeMap, BTreeSet};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The port RCRS kernels listen on.
pub const DEFAULT_PORT: u16 = 27931;

/// How a kernel runs.
#[derive(Debug, Clone)]
pub struct KernelOptions {
    pub bind: IpAddr,
    /// 0: any free port.
    pub port: u16,
    pub steps: u32,
    /// How long agents have for their commands each step.
    pub think: Duration,
    /// The kernel starts after this even when some entities have no agent.
    pub start_after: Duration,
    /// End a step's think time as soon as every acknowledged agent has sent its action.
    pub step_when_ready: bool,
    /// The largest frame a peer may send.
    pub frame_limit: usize,
    /// An agent that does not acknowledge `KA_CONNECT_OK` within this loses its entity.
    pub acknowledge_within: Duration,
    /// Replaces the config's radio noise: this share of every message lost (0 to 1), none
    /// corrupted; for experiments.
    pub radio_drop: Option<f64>,
    /// Whose bytes a radio channel's bandwidth limits: all senders' together, first come first
    /// served, as rcrs-server counts it (the default), or each sender's, as `rescue run` does.
    pub radio_budget: Budget,
}

impl KernelOptions {
    pub fn new(steps: u32, think: Duration) -> KernelOptions {
        KernelOptions {
            bind: IpAddr::from([127, 0, 0, 1]),
            port: DEFAULT_PORT,
            steps,
            think,
            start_after: Duration::from_secs(60),
            step_when_ready: false,
            frame_limit: rescue_rcrs::frame::DEFAULT_LIMIT,
            acknowledge_within: Duration::from_secs(30),
            radio_drop: None,
            radio_budget: Budget::PerChannel,
        }
    }
}

/// Why the kernel could not start.
#[derive(Debug, thiserror::Error)]
pub enum KernelError {
    #[error("cannot listen on {addr}: {error}")]
    Bind { addr: SocketAddr, error: std::io::Error },
    #[error("cannot accept connections: {0}")]
    Accept(std::io::Error),
}

/// What one step did, as the kernel prints it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepLine {
    pub time: u32,
    /// Acknowledged agents.
    pub agents: usize,
    /// Commands received for this step, messages included.
    pub received: usize,
    /// Actions the simulator carried out, and how many of each command.
    pub applied: usize,
    pub applied_by_command: BTreeMap<&'static str, usize>,
    /// Actions the simulator refused, or that name no entity of the world.
    pub refused: usize,
    /// Commands for the step before, arrived after its think time.
    pub late: usize,
    /// Other commands ignored: another agent's entity, a wrong step, before acknowledging.
    pub ignored: usize,
    /// The entities sensed for this step, each in one of three lists: its action came in time,
    /// it did not and its agent is still connected, or its agent disconnected without acting.
    pub acted: Vec<EntityId>,
    pub missing: Vec<EntityId>,
    pub left: Vec<EntityId>,
    pub score: f64,
    pub civilians_alive: u32,
    /// Civilians alive in a refuge.
    pub civilians_saved: u32,
    /// The world's digest after the step ([`rescue_world::sim::World::digest`]), in hex.
    pub digest: String,
    /// The kernel's own work for the step, µs: perceiving, translating and sending the senses,
    /// applying the commands and stepping the simulator; waiting for agents left out.
    pub work_us: u64,
    /// The commands handed to the simulator, in its order: with the seed and the map, what a
    /// replay needs.
    #[serde(skip)]
    pub commands: Vec<Command>,
}

/// The run's end.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSummary {
    pub steps: u32,
    pub score: f64,
    pub civilians_alive: u32,
    pub civilians_saved: u32,
    /// Connections over the run, and the most agents acknowledged at once.
    pub connections: u64,
    pub most_agents: usize,
    /// Peers' mistakes logged and ignored.
    pub bad_peer_events: u64,
    /// The kernel's own work per step ([`StepLine::work_us`]): median and p99, µs; and per
    /// agent sensed, the whole run's work over the agents of every step.
    pub work_us_p50: u64,
    pub work_us_p99: u64,
    pub work_us_per_agent: f64,
    /// The world's digest at the end, in hex.
    pub digest: String,
}

enum State {
    /// Connected, no entity asked for yet.
    New,
    Offered {
        request_id: i32,
        entity: EntityId,
        at: Instant,
    },
    Acknowledged {
        entity: EntityId,
    },
}

struct Connection {
    peer: SocketAddr,
    writer: Writer,
    name: String,
    state: State,
}

impl Connection {
    fn entity(&self) -> Option<EntityId> {
        match self.state {
            State::Acknowledged { entity } => Some(entity),
            _ => None,
        }
    }
}

/// Commands taken for the step being collected.
#[derive(Default)]
struct Collected {
    time: u32,
    /// In order of arrival: (entity, command).
    commands: Vec<(EntityId, Act)>,
    acted: BTreeSet<EntityId>,
    /// Entities sensed for this step, and those whose agent disconnected during it.
    sensed: BTreeSet<EntityId>,
    left: BTreeSet<EntityId>,
    received: usize,
    late: usize,
    ignored: usize,
}

/// A kernel bound to its port, with the world it serves.
pub struct Kernel {
    sim: Simulation,
    sight: Sight,
    radio: Radio,
    config: BTreeMap<String, String>,
    options: KernelOptions,
    addr: SocketAddr,
    events: Receiver<Event>,
    stopped: Arc<AtomicBool>,
    connections: BTreeMap<u64, Connection>,
    controlled: Controlled,
    /// What each listener heard in the last step, as the commands that said it.
    heard: BTreeMap<u32, Vec<AgentCommand>>,
    /// The blockades each agent was told of and not yet told are gone.
    told: BTreeMap<EntityId, BTreeSet<u32>>,
    collected: Option<Collected>,
    connection_count: u64,
    most_agents: usize,
    bad_peer_events: u64,
    /// Each step's own work, µs, and the agents it sensed.
    work: Vec<(u64, usize)>,
}

impl Kernel {
    /// Listens for agents on `options.bind`:`options.port`, serving a simulation of `city`
    /// seeded with `seed`; `config` is what agents are told of the run.
    pub fn bind(
        city: City,
        config: BTreeMap<String, String>,
        seed: u64,
        options: KernelOptions,
    ) -> Result<Kernel, KernelError> {
        let wanted = SocketAddr::new(options.bind, options.port);
        let listener = TcpListener::bind(wanted).map_err(|error| KernelError::Bind { addr: wanted, error })?;
        let addr = listener.local_addr().map_err(KernelError::Accept)?;
        let (send, events) = channel();
        let stopped = Arc::new(AtomicBool::new(false));
        accept_in_background(listener, options.frame_limit, send, stopped.clone()).map_err(KernelError::Accept)?;
        let sight = Sight::new(&city);
        let mut radio = Radio::new(&city.settings, seed);
        if let Some(drop) = options.radio_drop {
            radio.set_noise(rescue_world::sim::radio::Noise { drop, corrupt: 0.0 });
        }
        radio.set_budget(options.radio_budget);
        let sim = Simulation::new(city, seed);
        let controlled = Controlled::new(sim.city(), sim.world());
        let config = with_agent_counts(config, sim.city(), sim.world());
        Ok(Kernel {
            sim,
            sight,
            radio,
            config,
            options,
            addr,
            events,
            stopped,
            connections: BTreeMap::new(),
            controlled,
            heard: BTreeMap::new(),
            told: BTreeMap::new(),
            collected: None,
            connection_count: 0,
            most_agents: 0,
            work: Vec::new(),
            bad_peer_events: 0,
        })
    }

    /// The address agents connect to.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Waits for the agents, runs every step calling `each` after it, and shuts down.
    pub fn run(mut self, mut each: impl FnMut(&StepLine)) -> RunSummary {
        self.wait_for_agents();
        for _ in 0..self.options.steps {
            let line = self.step();
            each(&line);
        }
        self.shut_down()
    }

    /// Until every controllable entity has an acknowledged agent, or the start-up time is over.
    fn wait_for_agents(&mut self) {
        let start = Instant::now();
        let end = start + self.options.start_after;
        loop {
            let all = !self.controlled.entities.is_empty() && self.acknowledged() == self.controlled.entities.len();
            if all || Instant::now() >= end {
                break;
            }
            self.pump(end.min(Instant::now() + Duration::from_millis(100)));
        }
        let (agents, entities) = (self.acknowledged(), self.controlled.entities.len());
        eprintln!("kernel: starting with {agents} of {entities} entities controlled");
    }

    fn acknowledged(&self) -> usize {
        self.connections.values().filter(|c| c.entity().is_some()).count()
    }

    /// One step: sense, collect until the think time (or every agent acted), apply, score.
    fn step(&mut self) -> StepLine {
        let time = self.sim.world().time + 1;
        let sensing = Instant::now();
        self.collected = Some(Collected { time, ..Collected::default() });
        self.sense(time, None);
        let sensed = self.acknowledged();
        let mut work = sensing.elapsed();
        let end = Instant::now() + self.options.think;
        while Instant::now() < end && !self.all_acted() {
            self.pump(end);
        }
        let applying = Instant::now();
        let collected = self.collected.take().unwrap_or_default();
        let (commands, applied_by_command, refused) = self.apply(&collected);
        let score = self.sim.score();
        work += applying.elapsed();
        let work_us = work.as_micros() as u64;
        self.work.push((work_us, sensed));
        let agents = self.acknowledged();
        self.most_agents = self.most_agents.max(agents);
        let connected: BTreeSet<EntityId> = self.connections.values().filter_map(Connection::entity).collect();
        let acted: Vec<EntityId> = collected.sensed.intersection(&collected.acted).copied().collect();
        let (missing, left) = collected
            .sensed
            .iter()
            .filter(|e| !collected.acted.contains(e))
            .partition(|e| connected.contains(e) || !collected.left.contains(e));
        StepLine {
            time,
            agents,
            received: collected.received,
            applied: applied_by_command.values().sum(),
            applied_by_command,
            refused,
            late: collected.late,
            ignored: collected.ignored,
            acted,
            missing,
            left,
            score: score.total,
            civilians_alive: score.civilians_alive,
            civilians_saved: self.sim.stats().civilians_in_refuges,
            digest: format!("{:016x}", self.sim.world().digest()),
            work_us,
            commands,
        }
    }

    fn all_acted(&self) -> bool {
        let Some(c) = &self.collected else { return false };
        self.options.step_when_ready
            && self.connections.values().filter_map(Connection::entity).all(|e| c.acted.contains(&e))
    }

    /// Sends every acknowledged agent, or only the one on connection `only`, what it perceives
    /// and heard.
    fn sense(&mut self, time: u32, only: Option<u64>) {
        let (city, world) = (self.sim.city(), self.sim.world());
        let scene = self.sight.scene(city, world);
        let mut failed = Vec::new();
        for (&id, c) in self.connections.iter_mut() {
            if only.is_some_and(|o| o != id) {
                continue;
            }
            let Some(entity) = c.entity() else { continue };
            let Some(e) = self.controlled.get(entity) else { continue };
            let mut hearing = self.heard.remove(&(entity as u32)).unwrap_or_default();
            let updates = match e.body {
                Body::Human(i) => {
                    let seen = scene.human(i);
                    let mut updates = translate::perceived(city, world, Some(i), &seen);
                    updates.deletes =
                        gone_blockades(city, world, &seen, self.told.entry(entity).or_default(), &updates);
                    // Civilians calling for help say so, as RCRS's civilian agents do.
                    hearing.extend(seen.calls.iter().map(|call| AgentCommand {
                        agent: call.civilian as EntityId,
                        time: time as i32 - 1,
                        act: Act::Say { message: b"Help".to_vec() },
                    }));
                    updates
                }
                // Centres sense nothing of the street; they hear.
                Body::Centre(_) => ChangeSet::default(),
            };
            let sense = Message::Sense { agent: entity, time: time as i32, updates, hearing };
            match c.writer.send(&sense) {
                Ok(()) => {
                    if let Some(collected) = self.collected.as_mut() {
                        collected.sensed.insert(entity);
                    }
                }
                Err(e) => failed.push((id, format!("cannot send KA_SENSE: {e}"))),
            }
        }
        for (id, why) in failed {
            self.drop_connection(id, &why);
        }
    }

    /// Carries out the collected commands: messages on the radio, actions in the simulator.
    /// Gives the simulator's commands, the actions carried out by command, and the count
    /// refused.
    fn apply(&mut self, collected: &Collected) -> (Vec<Command>, BTreeMap<&'static str, usize>, usize) {
        let city = self.sim.city();
        let world = self.sim.world();
        for e in &self.controlled.entities {
            let at = match e.body {
                Body::Human(i) => city.map.area(world.humans[i].area).centroid,
                Body::Centre(area) => city.map.area(area).centroid,
            };
            self.radio.place(e.id as u32, at);
        }
        let voice = self.radio.channels().iter().position(|c| matches!(c.kind, ChannelKind::Voice { .. }));
        let mut commands = Vec::new();
        let mut names = Vec::new();
        let mut refused = 0;
        // In the order of the entities, each agent's in the order sent: the radio's draws and
        // the simulator's order do not depend on which agent's commands came first.
        let mut ordered: Vec<&(EntityId, Act)> = collected.commands.iter().collect();
        ordered.sort_by_key(|(entity, _)| *entity);
        // Before kernel.agents.ignoreuntil the kernel drops every command, messages too; the
        // simulator refuses the actions itself.
        let quiet = world.time < city.settings.kernel.ignore_until;
        for (entity, act) in ordered {
            let from = *entity as u32;
            if quiet && !act.is_action() {
                continue;
            }
            let said = match act {
                Act::Say { message } | Act::Tell { message } => match voice {
                    Some(v) => self.radio.send(from, v, &RadioMessage::Raw(message.clone())).map(drop),
                    None => Ok(()),
                },
                Act::Speak { channel, message } => {
                    let channel = usize::try_from(*channel).unwrap_or(usize::MAX);
                    self.radio.send(from, channel, &RadioMessage::Raw(message.clone())).map(drop)
                }
                Act::Subscribe { channels } => {
                    for &ch in channels {
                        if let Err(e) = self.radio.subscribe(from, usize::try_from(ch).unwrap_or(usize::MAX)) {
                            eprintln!("kernel: agent {entity}: AK_SUBSCRIBE: {e}");
                        }
                    }
                    Ok(())
                }
                _ => {
                    let Some(Body::Human(i)) = self.controlled.get(*entity).map(|e| e.body) else {
                        // A centre's rest says it is done for the step; nothing else is its to do.
                        if *act == Act::Rest {
                            continue;
                        }
                        eprintln!("kernel: agent {entity}: a centre cannot {}", act.urn());
                        refused += 1;
                        continue;
                    };
                    match translate::action(city, world, i, act) {
                        Ok(action) => {
                            commands.push(Command { agent: from, action });
                            names.push(act.urn().name());
                        }
                        Err(e) => {
                            report_untranslatable(*entity, act, &e);
                            refused += 1;
                        }
                    }
                    continue;
                }
            };
            if let Err(e) = said {
                eprintln!("kernel: agent {entity}: {} not sent: {e}", act.urn());
            }
        }
        let refusals = self.sim.step(&commands);
        let mut applied = BTreeMap::new();
        let mut refused_left: Vec<&Command> = refusals.iter().map(|r| &r.command).collect();
        for (c, name) in commands.iter().zip(names) {
            match refused_left.iter().position(|r| *r == c) {
                Some(k) => {
                    refused_left.swap_remove(k);
                }
                None => *applied.entry(name).or_insert(0) += 1,
            }
        }
        for r in &refusals {
            eprintln!("kernel: agent {}: refused: {}", r.command.agent, r.reason);
        }
        let time = self.sim.world().time;
        for d in self.radio.deliver(time) {
            let RadioMessage::Raw(message) = d.message else { continue };
            let act = if Some(d.channel) == voice {
                Act::Say { message }
            } else {
                Act::Speak { channel: d.channel as i32, message }
            };
            self.heard.entry(d.to).or_default().push(AgentCommand {
                agent: d.from as EntityId,
                time: d.step as i32,
                act,
            });
        }
        let refused = refused + refusals.len();
        (commands, applied, refused)
    }

    /// Handles the proxies' events until `until`.
    fn pump(&mut self, until: Instant) {
        loop {
            let now = Instant::now();
            if now >= until || self.all_acted() {
                return;
            }
            match self.events.recv_timeout(until - now) {
                Ok(event) => self.handle(event),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return,
            }
            self.expire_offers();
        }
    }

    fn handle(&mut self, event: Event) {
        match event {
            Event::Connected { connection, peer, writer } => {
                self.connection_count += 1;
                eprintln!("kernel: connection {connection} from {peer}");
                self.connections
                    .insert(connection, Connection { peer, writer, name: String::new(), state: State::New });
            }
            Event::Received { connection, message } => self.received(connection, message),
            Event::Garbage { connection, why } => self.bad_peer(connection, &format!("ignored a frame: {why}")),
            Event::Gone { connection, why } => self.drop_connection(connection, &why),
        }
    }

    fn received(&mut self, connection: u64, message: Message) {
        let Some(c) = self.connections.get_mut(&connection) else { return };
        match (message, &c.state) {
            (Message::Connect { request_id, name, requested, .. }, State::New) => {
                c.name = name;
                self.offer(connection, request_id, &requested);
            }
            (Message::Acknowledge { request_id, agent }, &State::Offered { request_id: r, entity, .. })
                if request_id == r && agent == entity =>
            {
                c.state = State::Acknowledged { entity };
                eprintln!("kernel: connection {connection} ({}) controls {entity}", c.name);
                // Everyone hears voice within range, as in RCRS.
                for (i, ch) in self.radio.channels().to_vec().iter().enumerate() {
                    if matches!(ch.kind, ChannelKind::Voice { .. }) {
                        let _ = self.radio.subscribe(entity as u32, i);
                    }
                }
                // An agent that joins during a step is sensed at once, so that it acts in this
                // step and a step that waits for every agent waits for it knowing it was told.
                if let Some(time) = self.collected.as_ref().map(|c| c.time) {
                    self.sense(time, Some(connection));
                }
            }
            (Message::Command(command), State::Acknowledged { entity }) => {
                let entity = *entity;
                self.command(connection, entity, command);
            }
            (message, _) => {
                let why = match message {
                    Message::Connect { .. } => "a second AK_CONNECT".to_string(),
                    Message::Acknowledge { .. } => "an AK_ACKNOWLEDGE of nothing offered".to_string(),
                    Message::Command(c) => format!("{} before its agent acknowledged", c.act.urn()),
                    other => format!("{}, which agents do not send", other.name()),
                };
                self.bad_peer(connection, &format!("ignored {why}"));
            }
        }
    }

    fn offer(&mut self, connection: u64, request_id: i32, requested: &[EntityUrn]) {
        let taken = self.controlled.take(requested, connection).cloned();
        let Some(c) = self.connections.get_mut(&connection) else { return };
        let message = match &taken {
            Some(e) => {
                let (city, world) = (self.sim.city(), self.sim.world());
                Message::ConnectOk {
                    request_id,
                    agent: e.id,
                    entities: translate::initial_world(city, world, e.id),
                    config: self.config.clone(),
                }
            }
            None => Message::ConnectError { request_id, reason: "No more agents".into() },
        };
        let sent = c.writer.send(&message);
        match (&taken, sent) {
            (Some(e), Ok(())) => {
                c.state = State::Offered { request_id, entity: e.id, at: Instant::now() };
                eprintln!("kernel: connection {connection} ({}) offered {} {}", c.name, e.urn, e.id);
            }
            (None, Ok(())) => {
                eprintln!("kernel: connection {connection} ({}): no more agents of {requested:?}", c.name)
            }
            (_, Err(e)) => self.drop_connection(connection, &format!("cannot send {}: {e}", message.name())),
        }
    }

    fn command(&mut self, connection: u64, entity: EntityId, command: AgentCommand) {
        let Some(collected) = self.collected.as_mut() else {
            let why = format!("ignored {} before the first step", command.act.urn());
            return self.bad_peer(connection, &why);
        };
        let why = if command.agent != entity {
            format!("ignored {} for entity {}: this connection controls {entity}", command.act.urn(), command.agent)
        } else if command.time == collected.time as i32 {
            collected.received += 1;
            if command.act.is_action() {
                collected.acted.insert(entity);
            }
            collected.commands.push((entity, command.act));
            return;
        } else if command.time == collected.time as i32 - 1 {
            collected.late += 1;
            eprintln!(
                "kernel: agent {entity}: {} for step {} came after its think time",
                command.act.urn(),
                command.time
            );
            return;
        } else {
            format!("ignored {} for step {} during step {}", command.act.urn(), command.time, collected.time)
        };
        if let Some(c) = self.collected.as_mut() {
            c.ignored += 1;
        }
        self.bad_peer(connection, &why);
    }

    /// Withdraws the entities of agents that did not acknowledge in time.
    fn expire_offers(&mut self) {
        let late: Vec<u64> = self
            .connections
            .iter()
            .filter(
                |(_, c)| matches!(c.state, State::Offered { at, .. } if at.elapsed() > self.options.acknowledge_within),
            )
            .map(|(&id, _)| id)
            .collect();
        for id in late {
            self.drop_connection(id, "never acknowledged KA_CONNECT_OK; its entity is free again");
        }
    }

    fn bad_peer(&mut self, connection: u64, why: &str) {
        self.bad_peer_events += 1;
        let peer = self.connections.get(&connection).map_or_else(|| "gone".to_string(), |c| c.peer.to_string());
        eprintln!("kernel: connection {connection} ({peer}): {why}");
    }

    fn drop_connection(&mut self, connection: u64, why: &str) {
        let Some(c) = self.connections.remove(&connection) else { return };
        c.writer.close();
        let freed = self.controlled.free(connection);
        if let Some(entity) = freed {
            self.told.remove(&entity);
            if let Some(collected) = self.collected.as_mut() {
                collected.left.insert(entity);
            }
        }
        let freed = freed.map_or(String::new(), |e| format!("; entity {e} is free"));
        eprintln!("kernel: connection {connection} ({}) closed: {why}{freed}", c.peer);
    }

    fn shut_down(mut self) -> RunSummary {
        let ids: Vec<u64> = self.connections.keys().copied().collect();
        for id in ids {
            if let Some(c) = self.connections.get_mut(&id) {
                let _ = c.writer.send(&Message::Shutdown);
                c.writer.close();
            }
        }
        self.connections.clear();
        self.stopped.store(true, Ordering::Relaxed);
        // Wakes the accepting thread, which then sees that the kernel stopped.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_millis(200));
        let score = self.sim.score();
        let mut work: Vec<u64> = self.work.iter().map(|w| w.0).collect();
        work.sort_unstable();
        let at = |q: f64| rescue_world::stats::quantile(&work, q).unwrap_or(0);
        let agent_steps: usize = self.work.iter().map(|w| w.1).sum();
        RunSummary {
            steps: self.sim.world().time,
            score: score.total,
            civilians_alive: score.civilians_alive,
            civilians_saved: self.sim.stats().civilians_in_refuges,
            connections: self.connection_count,
            most_agents: self.most_agents,
            bad_peer_events: self.bad_peer_events,
            work_us_p50: at(0.5),
            work_us_p99: at(0.99),
            work_us_per_agent: work.iter().sum::<u64>() as f64 / agent_steps.max(1) as f64,
            digest: format!("{:016x}", self.sim.world().digest()),
        }
    }
}

fn report_untranslatable(entity: EntityId, act: &Act, e: &Untranslatable) {
    eprintln!("kernel: agent {entity}: refused {}: {e}", act.urn());
}

/// The blockades `told` of on the roads seen that are now cleared: deleted for the agent. The
/// blockades in `updates` are added to what it was told.
fn gone_blockades(
    city: &City,
    world: &rescue_world::sim::World,
    seen: &rescue_world::sim::Observation,
    told: &mut BTreeSet<u32>,
    updates: &ChangeSet,
) -> Vec<EntityId> {
    let mut gone = Vec::new();
    for r in &seen.roads {
        for b in &world.blockades[world.blockades_on(r.area)] {
            if told.contains(&b.id) && !r.blockades.iter().any(|s| s.id == b.id) {
                told.remove(&b.id);
                gone.push(b.id as EntityId);
            }
        }
    }
    let _ = city;
    told.extend(updates.changes.iter().filter(|e| e.urn == EntityUrn::BLOCKADE).map(|e| e.id as u32));
    gone
}

/// Accepts connections on a thread of its own, starting a proxy for each.
fn accept_in_background(
    listener: TcpListener,
    frame_limit: usize,
    events: Sender<Event>,
    stopped: Arc<AtomicBool>,
) -> std::io::Result<()> {
    std::thread::Builder::new().name("rcrs-accept".into()).spawn(move || {
        let mut next = 1u64;
        for stream in listener.incoming() {
            if stopped.load(Ordering::Relaxed) {
                return;
            }
            let Ok(stream) = stream else { continue };
            let connection = next;
            next += 1;
            if let Err(e) = proxy::start(stream, connection, frame_limit, events.clone(), stopped.clone()) {
                eprintln!("kernel: connection {connection}: cannot serve it: {e}");
            }
        }
    })?;
    Ok(())
}

/// `config` with the scenario's agents of each type, as rcrs-server adds them to the config it
/// sends agents (`scenario.agents.fb` and the like), so that a team knows its size.
fn with_agent_counts(mut config: BTreeMap<String, String>, city: &City, world: &World) -> BTreeMap<String, String> {
    let humans = |kind: HumanKind| world.humans.iter().filter(|h| h.kind == kind).count();
    let buildings = |kind: BuildingKind| city.map.buildings().filter(|(_, _, b)| b.kind == kind).count();
    for (key, n) in [
        ("scenario.agents.fb", humans(HumanKind::FireBrigade)),
        ("scenario.agents.pf", humans(HumanKind::PoliceForce)),
        ("scenario.agents.at", humans(HumanKind::AmbulanceTeam)),
        ("scenario.agents.fs", buildings(BuildingKind::FireStation)),
        ("scenario.agents.po", buildings(BuildingKind::PoliceOffice)),
        ("scenario.agents.ac", buildings(BuildingKind::AmbulanceCentre)),
    ] {
        config.insert(key.to_string(), n.to_string());
    }
    config
}
