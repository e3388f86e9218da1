//! One agent of the team, on its own thread with its own connection and its own state: its
//! map, rebuilt from its initial world; what it has seen itself; and the plan it carries out.
//!
//! Each step a platoon agent reports what it perceived to the centre on the first radio
//! channel, and dispatches its plan over what it knows itself (`Dispatcher`), so that the
//! centre's plans are carried out on fresh facts although they reach the agent a step late.
//! The agent that hosts the centre (the first centre building, or without one the platoon agent
//! with the smallest id, as every agent can tell from its initial world) merges the reports it
//! hears and its own perception into the centre's world, runs the centre's step with the rules,
//! and sends each agent a new plan when its goal or plan changed.

use crate::error::TeamError;
use crate::plans::{self, PlanFor, TeamMessage};
use framescript_runtime::Knowledge;
use rescue_centre::formulate::Mirror;
use rescue_centre::plan::{Dispatcher, PlanStep, Planner};
use rescue_centre::report::{Reporter, Turns};
use rescue_centre::{Centre, CentreWorld};
use rescue_rcrs::frame::write_error;
use rescue_rcrs::rebuild::{map_of, observation_of, settings_of};
use rescue_rcrs::{read_frame, write_frame, Act, AgentCommand, Entity, EntityId, EntityUrn, Message};
use rescue_world::map::AreaIdx;
use rescue_world::settings::ChannelKind;
use rescue_world::sim::radio::{self, Radio};
use rescue_world::sim::{route, Action, City, Params};
use rescue_world::Scenario;
use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// An agent the kernel gave the team.
#[derive(Debug)]
pub struct Joined {
    pub stream: TcpStream,
    /// The `AK_CONNECT` that got the entity, to acknowledge.
    pub request_id: i32,
    pub id: EntityId,
    pub urn: EntityUrn,
    pub entities: Vec<Entity>,
    pub config: BTreeMap<String, String>,
}

/// How one agent's run went.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AgentRun {
    pub id: EntityId,
    pub urn: String,
    pub hosted_centre: bool,
    /// Steps sensed, and commands sent.
    pub steps: u32,
    pub actions: u32,
    /// Per step, when its `KA_SENSE` was read and its last command written.
    #[serde(skip)]
    pub timeline: Vec<StepTimes>,
    /// For the agent that hosted the centre: whose observations the centre's world holds at
    /// the end, by entity id (its own agent's, and those of the agents whose reports it heard).
    pub centre_sources: Option<Vec<u32>>,
}

/// When an agent read a step's `KA_SENSE` and wrote its last command for it, in µs since the
/// team's clock started: every agent of a team shares one, so the team's own latency per step
/// can be told from them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepTimes {
    pub time: i32,
    pub sensed_us: u64,
    pub done_us: u64,
}

fn is_centre(urn: EntityUrn) -> bool {
    matches!(urn, EntityUrn::FIRE_STATION | EntityUrn::POLICE_OFFICE | EntityUrn::AMBULANCE_CENTRE)
}

fn is_platoon(urn: EntityUrn) -> bool {
    matches!(urn, EntityUrn::FIRE_BRIGADE | EntityUrn::POLICE_FORCE | EntityUrn::AMBULANCE_TEAM)
}

/// The entity that hosts the centre's reasoning, as every agent finds it in its initial world.
pub fn host_of(entities: &[Entity]) -> Option<EntityId> {
    let centre = entities.iter().filter(|e| is_centre(e.urn)).map(|e| e.id).min();
    centre.or_else(|| entities.iter().filter(|e| is_platoon(e.urn)).map(|e| e.id).min())
}

/// Steps after which a plan is sent again, for the case the radio lost it.
const RESEND_AFTER: u32 = 10;

/// The centre's reasoning, in the agent that hosts it.
struct Host {
    centre: Centre,
    known: CentreWorld,
    /// The plan each agent was last sent and when, by entity id.
    sent: BTreeMap<u32, Sent>,
}

/// A plan sent to an agent.
struct Sent {
    goal: u32,
    steps: Vec<PlanStep>,
    at: u32,
}

struct Agent {
    stream: TcpStream,
    id: EntityId,
    city: City,
    /// What it saw itself.
    own: CentreWorld,
    host: Option<Host>,
    /// None: the config has no radio channel.
    channels: Option<Channels>,
    /// What it has told the centre.
    reporter: Reporter,
    dispatcher: Option<(u32, Dispatcher)>,
}

/// How the team shares a radio channel's bandwidth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Bandwidth {
    /// All senders on a channel share its bandwidth, first come first served, as rcrs-server
    /// counts it: the reporters take turns.
    #[default]
    Shared,
    /// Each sender may put the whole bandwidth on a channel each step (`rescue kernel
    /// --bandwidth per-sender`): every agent reports every step.
    PerSender,
}

impl Bandwidth {
    /// The radio's count of bandwidth that this is the team's side of.
    pub fn budget(self) -> radio::Budget {
        match self {
            Bandwidth::Shared => radio::Budget::PerChannel,
            Bandwidth::PerSender => radio::Budget::PerSender,
        }
    }
}

/// The team's use of the radio: the centre's plans on the first radio channel, which every
/// platoon agent listens to; the reports on the second, which only the centre's host listens
/// to, or on the first too when the config has one radio channel (then each kind of message
/// has half the bandwidth, when it is shared).
#[derive(Debug, Clone)]
struct Channels {
    plans: usize,
    reports: usize,
    /// Bytes a plans message may hold.
    plans_room: usize,
    /// Bytes a report may hold (in [`radio::report_frame_len`]'s count).
    report_room: usize,
    /// With the bandwidth shared: the reporters' turns and this agent's rank among them.
    turns: Option<(Turns, usize)>,
}

/// Plays `joined` to the end of the run, sharing the radio as `bandwidth` says; `clock` is the
/// team's, for the timeline.
pub fn play(
    joined: Joined,
    knowledge: &Knowledge,
    read_timeout: Duration,
    bandwidth: Bandwidth,
    planner: &Planner,
    clock: Instant,
) -> Result<AgentRun, TeamError> {
    let Joined { mut stream, request_id, id, urn, entities, config } = joined;
    let map = map_of(&entities).map_err(TeamError::Rebuild)?;
    let settings = settings_of(&config).map_err(TeamError::Rebuild)?;
    let city = City::new(map, Scenario::default(), settings, Params::default());
    let host = if host_of(&entities) == Some(id) {
        let mirror = Mirror::new(knowledge.clone(), &city).map_err(|e| TeamError::Rules(e.to_string()))?;
        Some(Host {
            centre: Centre::new(mirror, &city).with_planner(&city, planner.clone()),
            known: CentreWorld::new(&city),
            sent: BTreeMap::new(),
        })
    } else {
        None
    };
    let channels = channels_of(&city, &entities, id, bandwidth);
    stream.set_read_timeout(Some(read_timeout)).map_err(|e| TeamError::Io(e.to_string()))?;
    // Only now, its map and rules built, is the agent ready: as RCRS agents precompute before
    // they acknowledge, so that the kernel does not start stepping while they are busy.
    write_frame(&mut stream, &Message::Acknowledge { request_id, agent: id }.encode())
        .map_err(|e| TeamError::Kernel(format!("agent {id}: {}", write_error(e))))?;
    let own = CentreWorld::new(&city);
    let mut agent = Agent { stream, id, city, own, host, channels, reporter: Reporter::default(), dispatcher: None };
    let mut run = AgentRun {
        id,
        urn: urn.name().to_string(),
        hosted_centre: agent.host.is_some(),
        steps: 0,
        actions: 0,
        timeline: Vec::new(),
        centre_sources: None,
    };
    loop {
        let bytes = read_frame(&mut agent.stream, rescue_rcrs::frame::DEFAULT_LIMIT)
            .map_err(|e| TeamError::Kernel(format!("agent {id}: {e}")))?;
        let sensed_us = clock.elapsed().as_micros() as u64;
        let message = Message::decode(&bytes).map_err(|e| TeamError::Kernel(format!("agent {id}: {e}")))?;
        match message {
            Message::Sense { agent: to, time, updates, hearing } if to == id => {
                let acted = agent.step(time, &updates, &hearing)?;
                run.steps += 1;
                run.actions += u32::from(acted);
                run.timeline.push(StepTimes { time, sensed_us, done_us: clock.elapsed().as_micros() as u64 });
            }
            Message::Shutdown => {
                run.centre_sources = agent.host.as_ref().map(|h| sources(&h.known));
                return Ok(run);
            }
            other => return Err(TeamError::Kernel(format!("agent {id}: the kernel sent {} mid-run", other.name()))),
        }
    }
}

/// The observers of everything a centre's world holds.
fn sources(known: &CentreWorld) -> Vec<u32> {
    let mut by: Vec<u32> = known
        .buildings()
        .map(|(_, k)| k.by)
        .chain(known.roads().map(|(_, k)| k.by))
        .chain(known.humans().map(|(_, k)| k.by))
        .chain(known.agents().map(|(_, k)| k.by))
        .collect();
    by.sort_unstable();
    by.dedup();
    by
}

/// The channels and rooms of the agent `me`, one of the platoon agents of `entities` (all of
/// them report but the centre's host).
fn channels_of(city: &City, entities: &[Entity], me: EntityId, bandwidth: Bandwidth) -> Option<Channels> {
    let radio = Radio::new(&city.settings, 0);
    let radios: Vec<(usize, usize)> = radio
        .channels()
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c.kind {
            ChannelKind::Radio { bandwidth } => Some((i, bandwidth as usize)),
            ChannelKind::Voice { .. } => None,
        })
        .collect();
    let &(plans, plans_bytes) = radios.first()?;
    let &(reports, report_bytes) = radios.get(1).unwrap_or(&radios[0]);
    let shared = bandwidth == Bandwidth::Shared;
    let halve = |bytes: usize| if shared && reports == plans { bytes / 2 } else { bytes };
    // The kernel frames a message again (tag, length, checksum); and a tag of the team's own.
    let overhead = |bytes: usize| radio::frame_len(&radio::Message::Raw(vec![0; bytes])) - bytes + 1;
    let plans_room = halve(plans_bytes).saturating_sub(overhead(plans_bytes));
    let host = host_of(entities);
    let mut reporters: Vec<EntityId> =
        entities.iter().filter(|e| is_platoon(e.urn) && Some(e.id) != host).map(|e| e.id).collect();
    reporters.sort_unstable();
    let (report_room, turns) = if shared {
        let turns = Turns::new(reporters.len(), halve(report_bytes), overhead(report_bytes));
        let rank = reporters.iter().position(|&r| r == me).unwrap_or(0);
        (turns.room, Some((turns, rank)))
    } else {
        (report_bytes.saturating_sub(overhead(report_bytes)), None)
    };
    Some(Channels { plans, reports, plans_room, report_room, turns })
}

impl Agent {
    /// One step: what it perceived and heard, the centre's step if it hosts it, its report or
    /// plans, its action. Gives whether it sent an action.
    fn step(
        &mut self,
        time: i32,
        updates: &rescue_rcrs::ChangeSet,
        hearing: &[AgentCommand],
    ) -> Result<bool, TeamError> {
        // The world's time of what KA_SENSE at `time` shows: the step before it.
        let seen_at = (time - 1).max(0) as u32;
        // A platoon agent senses itself; a centre senses nothing of the street.
        let seen = if updates.changes.iter().any(|e| e.id == self.id) {
            Some(observation_of(&self.city.map, seen_at, self.id, updates, hearing).map_err(TeamError::Rebuild)?)
        } else {
            None
        };
        if let Some(obs) = &seen {
            self.own.merge(self.id as u32, obs);
        }
        let me = self.id as u32;
        for h in hearing {
            let (Act::Speak { message, .. } | Act::Say { message }) = &h.act else { continue };
            match plans::decode(message) {
                Ok(TeamMessage::Report(obs)) => {
                    if let Some(host) = &mut self.host {
                        host.known.merge(h.agent as u32, &obs);
                    }
                }
                Ok(TeamMessage::Plans(list)) => {
                    for p in list.into_iter().filter(|p| p.agent == me) {
                        self.take_plan(p.goal, &p.steps);
                    }
                }
                // Civilians' calls and other teams' messages.
                Err(_) => {}
            }
        }
        let mut out = Vec::new();
        if let Some(c) = &self.channels {
            // Channels are heard from the step after the subscription, and none is taken
            // before kernel.agents.ignoreuntil: asked for every step. The host hears the
            // reports; the others, the plans.
            let listen = if self.host.is_some() { c.reports } else { c.plans };
            out.push(Act::Subscribe { channels: vec![listen as i32] });
        }
        if self.host.is_some() {
            out.extend(self.run_centre(seen.as_ref(), seen_at)?);
        } else if let (Some(obs), Some(c)) = (&seen, &self.channels) {
            let report = match c.turns {
                Some((turns, rank)) => {
                    turns.reports_at(rank, time.max(0) as u32).then(|| self.reporter.report(obs, c.report_room).0)
                }
                None => Some(radio::fit(obs, c.report_room).0),
            };
            if let Some(report) = report {
                out.push(Act::Speak { channel: c.reports as i32, message: plans::report(&report) });
            }
        }
        let action = match (&seen, &mut self.dispatcher) {
            (Some(_), Some((_, d))) => match d.next(&self.city, &self.own) {
                Ok(Some(action)) => Some(action),
                Ok(None) | Err(_) => {
                    self.dispatcher = None;
                    None
                }
            },
            _ => None,
        };
        // Its action last: a kernel that steps when every agent acted has its messages by then.
        // A centre rests.
        let acted = seen.is_some();
        out.push(match &seen {
            Some(obs) => self.act_of(obs.from, action.unwrap_or(Action::Rest)),
            None => Act::Rest,
        });
        for act in out {
            let m = Message::Command(AgentCommand { agent: self.id, time, act });
            write_frame(&mut self.stream, &m.encode())
                .map_err(|e| TeamError::Kernel(format!("agent {}: {}", self.id, write_error(e))))?;
        }
        Ok(acted)
    }

    fn take_plan(&mut self, goal: u32, steps: &[PlanStep]) {
        if self.dispatcher.as_ref().is_some_and(|(g, d)| *g == goal && d.plan() == steps) {
            return;
        }
        self.dispatcher = match steps {
            [] => None,
            _ => Dispatcher::new(&self.city, self.id as u32, steps).ok().map(|d| (goal, d)),
        };
    }

    /// The centre's step on what it knows; gives the plans message for the other agents.
    fn run_centre(&mut self, seen: Option<&rescue_world::sim::Observation>, time: u32) -> Result<Vec<Act>, TeamError> {
        let Some(host) = &mut self.host else { return Ok(Vec::new()) };
        if let Some(obs) = seen {
            host.known.merge(self.id as u32, obs);
        }
        host.centre.step(&self.city, &host.known, time).map_err(|e| TeamError::Centre(e.to_string()))?;
        let me = self.id as u32;
        // New plans and stops first; then, oldest first, plans sent a while ago again, as the
        // radio may have lost them.
        let mut changed = Vec::new();
        let mut again = Vec::new();
        let mut own = None;
        let mut tasked = Vec::new();
        for (agent, goal, plan) in host.centre.plans() {
            tasked.push(agent);
            let Some(plan) = plan else { continue };
            if agent == me {
                own = Some((goal.0, plan.to_vec()));
                continue;
            }
            let p = PlanFor { agent, goal: goal.0, steps: plans::compact(plan) };
            match host.sent.get(&agent) {
                Some(s) if s.goal == goal.0 && s.steps == p.steps => {
                    if s.at + RESEND_AFTER <= time {
                        again.push((s.at, p));
                    }
                }
                _ => changed.push(p),
            }
        }
        for (&agent, s) in &host.sent {
            if !tasked.contains(&agent) {
                changed.push(PlanFor { agent, goal: s.goal, steps: Vec::new() });
            }
        }
        again.sort_by_key(|(at, p)| (*at, p.agent));
        changed.extend(again.into_iter().map(|(_, p)| p));
        if let Some((goal, plan)) = own {
            self.take_plan(goal, &plan);
        } else if !tasked.contains(&me) {
            self.dispatcher = None;
        }
        let Some(host) = &mut self.host else { return Ok(Vec::new()) };
        let Some(Channels { plans: channel, plans_room: room, .. }) = self.channels else { return Ok(Vec::new()) };
        // As many changed plans as one message holds; the rest go in the next steps.
        let mut fitting = Vec::new();
        let mut bytes = plans::plans(&[]).unwrap_or_default();
        for p in changed {
            fitting.push(p);
            match plans::plans(&fitting) {
                Some(b) if b.len() <= room => bytes = b,
                _ => {
                    fitting.pop();
                }
            }
        }
        if fitting.is_empty() {
            return Ok(Vec::new());
        }
        for p in &fitting {
            if p.steps.is_empty() {
                host.sent.remove(&p.agent);
            } else {
                host.sent.insert(p.agent, Sent { goal: p.goal, steps: p.steps.clone(), at: time });
            }
        }
        Ok(vec![Act::Speak { channel: channel as i32, message: bytes }])
    }

    /// The command of a simulator action, from where the agent stands.
    fn act_of(&self, at: AreaIdx, action: Action) -> Act {
        let city = &self.city;
        let id = |a: AreaIdx| city.map.area(a).id as EntityId;
        match action {
            Action::Move { to } => {
                let mut blocked = vec![false; city.map.areas().len()];
                for r in self.own.blocked_roads(city) {
                    blocked[r.index()] = true;
                }
                let path = route::path(city, &blocked, at, to).unwrap_or_else(|| vec![to]);
                Act::Move { path: std::iter::once(at).chain(path).map(id).collect(), destination: None }
            }
            Action::Clear { road } => match self.own.road(road).and_then(|k| k.value.blockades.first()) {
                Some(b) => Act::Clear { target: b.id as EntityId },
                None => {
                    let c = city.map.area(road).centroid;
                    Act::ClearArea { x: c.x, y: c.y }
                }
            },
            Action::Extinguish { building, water } => Act::Extinguish { target: id(building), water: water as i32 },
            Action::Rescue { human } => Act::Rescue { target: human as EntityId },
            Action::Load { human } => Act::Load { target: human as EntityId },
            Action::Unload => Act::Unload,
            Action::Rest => Act::Rest,
        }
    }
}
