//! The kernel over TCP with small clients of the protocol crate: entities are given and taken
//! back, messages reach their listeners, and bad peers are logged and ignored while the run
//! goes on.

use rescue_kernel::{Kernel, KernelOptions, RunSummary, StepLine};
use rescue_rcrs::frame::write_frame;
use rescue_rcrs::{read_frame, Act, AgentCommand, EntityId, EntityUrn, Message};
use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::thread::JoinHandle;
use std::time::Duration;

const TEST_CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

/// A kernel on the test city (one fire brigade, one police force, one ambulance team) on a
/// free port, running in the background.
fn kernel(
    steps: u32,
    configure: impl FnOnce(&mut KernelOptions),
) -> (SocketAddr, JoinHandle<(RunSummary, Vec<StepLine>)>) {
    let loaded = rescue_world::load(TEST_CITY).unwrap();
    let city = rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default());
    let config = [("kernel.agents.ignoreuntil".to_string(), "3".to_string())].into();
    let mut options = KernelOptions::new(steps, Duration::from_secs(30));
    options.port = 0;
    options.step_when_ready = true;
    options.start_after = Duration::from_secs(30);
    configure(&mut options);
    let k = Kernel::bind(city, config, 1, options).unwrap();
    let addr = k.local_addr();
    let run = std::thread::spawn(move || {
        let mut lines = Vec::new();
        let summary = k.run(|l| lines.push(l.clone()));
        (summary, lines)
    });
    (addr, run)
}

struct Client {
    stream: TcpStream,
    id: EntityId,
}

impl Client {
    fn open(addr: SocketAddr) -> TcpStream {
        let s = TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        s
    }

    /// Connects, asks for an entity of `urn` and acknowledges it.
    fn join(addr: SocketAddr, urn: EntityUrn) -> Client {
        let mut stream = Client::open(addr);
        send(&mut stream, &Message::Connect { request_id: 7, version: 2, name: "test".into(), requested: vec![urn] });
        let Message::ConnectOk { request_id: 7, agent, entities, config } = recv(&mut stream) else {
            panic!("no KA_CONNECT_OK")
        };
        assert!(entities.iter().any(|e| e.id == agent && e.urn == urn), "the initial world holds the agent itself");
        assert_eq!(config.get("kernel.agents.ignoreuntil").map(String::as_str), Some("3"));
        send(&mut stream, &Message::Acknowledge { request_id: 7, agent });
        Client { stream, id: agent }
    }

    /// Joins as `urn` once the kernel has freed an entity of it: the kernel hears of a
    /// disconnection on another thread than of the next connection, so it may refuse at first.
    /// Gives the client and the connections it took.
    fn join_once_free(addr: SocketAddr, urn: EntityUrn) -> (Client, u64) {
        for attempt in 1..=100 {
            let mut stream = Client::open(addr);
            send(
                &mut stream,
                &Message::Connect { request_id: 7, version: 2, name: "test".into(), requested: vec![urn] },
            );
            match recv(&mut stream) {
                Message::ConnectOk { request_id: 7, agent, .. } => {
                    send(&mut stream, &Message::Acknowledge { request_id: 7, agent });
                    return (Client { stream, id: agent }, attempt);
                }
                Message::ConnectError { .. } => std::thread::sleep(Duration::from_millis(50)),
                other => panic!("not an answer to AK_CONNECT: {other:?}"),
            }
        }
        panic!("the kernel never freed an entity of {urn:?}")
    }

    /// The next KA_SENSE: its time and what was heard.
    fn sense(&mut self) -> Option<(i32, Vec<AgentCommand>)> {
        match recv(&mut self.stream) {
            Message::Sense { agent, time, hearing, .. } => {
                assert_eq!(agent, self.id);
                Some((time, hearing))
            }
            Message::Shutdown => None,
            other => panic!("not a KA_SENSE: {other:?}"),
        }
    }

    fn act(&mut self, time: i32, act: Act) {
        send(&mut self.stream, &Message::Command(AgentCommand { agent: self.id, time, act }));
    }

    /// Rests every step until the shutdown.
    fn rest_to_the_end(mut self) {
        while let Some((t, _)) = self.sense() {
            self.act(t, Act::Rest);
        }
    }
}

fn send(s: &mut TcpStream, m: &Message) {
    write_frame(s, &m.encode()).unwrap();
}

fn recv(s: &mut TcpStream) -> Message {
    Message::decode(&read_frame(s, 1 << 28).unwrap()).unwrap()
}

fn all_three(addr: SocketAddr) -> Vec<Client> {
    [EntityUrn::FIRE_BRIGADE, EntityUrn::POLICE_FORCE, EntityUrn::AMBULANCE_TEAM].map(|u| Client::join(addr, u)).into()
}

fn finish(clients: Vec<Client>, run: JoinHandle<(RunSummary, Vec<StepLine>)>) -> (RunSummary, Vec<StepLine>) {
    let rest: Vec<_> = clients.into_iter().map(|c| std::thread::spawn(move || c.rest_to_the_end())).collect();
    let out = run.join().unwrap();
    for r in rest {
        r.join().unwrap();
    }
    out
}

#[test]
fn an_agent_beyond_the_scenarios_count_gets_connect_error() {
    let (addr, run) = kernel(2, |_| {});
    let clients = all_three(addr);
    let mut extra = Client::open(addr);
    send(
        &mut extra,
        &Message::Connect { request_id: 9, version: 2, name: "extra".into(), requested: vec![EntityUrn::FIRE_BRIGADE] },
    );
    assert_eq!(recv(&mut extra), Message::ConnectError { request_id: 9, reason: "No more agents".into() });
    let (summary, lines) = finish(clients, run);
    assert_eq!(summary.steps, 2);
    assert!(lines.iter().all(|l| l.agents == 3), "{lines:?}");
}

#[test]
fn radio_reaches_subscribers_only_and_voice_is_not_sent_before_ignoreuntil() {
    let (addr, run) = kernel(12, |_| {});
    let mut c = all_three(addr);
    let (mut heard_by_police, mut heard_by_ambulance) = (Vec::new(), Vec::new());
    while let Some((t, _)) = c[0].sense() {
        let (_, police) = c[1].sense().unwrap();
        let (_, ambulance) = c[2].sense().unwrap();
        heard_by_police.extend(police.into_iter().map(|h| (t, h)));
        heard_by_ambulance.extend(ambulance.into_iter().map(|h| (t, h)));
        // The police force hears channel 1 from step 4 on; the ambulance team never subscribes.
        c[1].act(t, Act::Subscribe { channels: vec![1] });
        c[0].act(t, Act::Speak { channel: 1, message: format!("fire {t}").into_bytes() });
        for client in &mut c {
            client.act(t, Act::Rest);
        }
    }
    let fire = c[0].id;
    let radio: Vec<_> = heard_by_police.iter().filter(|(_, h)| matches!(h.act, Act::Speak { .. })).collect();
    assert!(!radio.is_empty(), "the subscribed police force heard the fire brigade on channel 1");
    for (t, h) in &radio {
        assert_eq!(h.agent, fire);
        // Heard the step after it was said, with the step it was said in.
        assert_eq!(h.time, t - 1);
        assert_eq!(h.act, Act::Speak { channel: 1, message: format!("fire {}", t - 1).into_bytes() });
        assert!(h.time >= 4, "nothing is sent before kernel.agents.ignoreuntil");
    }
    assert!(heard_by_ambulance.iter().all(|(_, h)| !matches!(h.act, Act::Speak { .. })), "{heard_by_ambulance:?}");
    for client in c {
        drop(client);
    }
    run.join().unwrap();
}

/// Runs three good agents and, beside them, a bad peer doing `bad`; the run must finish every
/// step with the good agents acting.
fn survives(bad: impl FnOnce(SocketAddr) + Send + 'static) -> RunSummary {
    let (addr, run) = kernel(5, |o| o.acknowledge_within = Duration::from_millis(300));
    let clients = all_three(addr);
    let peer = std::thread::spawn(move || bad(addr));
    let (summary, lines) = finish(clients, run);
    peer.join().unwrap();
    assert_eq!(lines.len(), 5);
    assert!(lines.iter().all(|l| l.agents == 3), "{lines:?}");
    assert!(lines[3..].iter().all(|l| l.applied == 3), "the good agents' rests are applied: {lines:?}");
    summary
}

#[test]
fn garbage_is_ignored() {
    let s = survives(|addr| {
        let mut s = Client::open(addr);
        write_frame(&mut s, &[0xff, 0x01, 0x02]).unwrap();
        std::thread::sleep(Duration::from_millis(200));
    });
    assert!(s.bad_peer_events >= 1);
}

#[test]
fn a_truncated_frame_closes_only_its_connection() {
    survives(|addr| {
        let mut s = Client::open(addr);
        s.write_all(&[0, 0, 0, 50, 1, 2, 3]).unwrap();
    });
}

#[test]
fn a_frame_over_the_limit_closes_only_its_connection() {
    survives(|addr| {
        let mut s = Client::open(addr);
        s.write_all(&u32::MAX.to_be_bytes()).unwrap();
        std::thread::sleep(Duration::from_millis(200));
    });
}

#[test]
fn an_unknown_urn_is_ignored() {
    let s = survives(|addr| {
        use prost::Message as _;
        let mut s = Client::open(addr);
        let m = rescue_rcrs::wire::MessageProto { urn: 0x4242, components: Default::default() };
        write_frame(&mut s, &m.encode_to_vec()).unwrap();
        std::thread::sleep(Duration::from_millis(200));
    });
    assert!(s.bad_peer_events >= 1);
}

#[test]
fn an_agent_that_never_acknowledges_loses_its_offer() {
    let (addr, run) = kernel(3, |o| {
        o.acknowledge_within = Duration::from_millis(300);
        o.start_after = Duration::from_secs(3);
    });
    let mut silent = Client::open(addr);
    send(
        &mut silent,
        &Message::Connect {
            request_id: 1,
            version: 2,
            name: "silent".into(),
            requested: vec![EntityUrn::FIRE_BRIGADE],
        },
    );
    assert!(matches!(recv(&mut silent), Message::ConnectOk { .. }));
    std::thread::sleep(Duration::from_millis(1500));
    // Its entity went back: another agent takes it.
    let clients = all_three(addr);
    let (_, lines) = finish(clients, run);
    assert!(lines.iter().all(|l| l.agents == 3), "{lines:?}");
}

#[test]
fn commands_for_another_entity_or_another_step_are_ignored() {
    let (addr, run) = kernel(5, |_| {});
    let mut c = all_three(addr);
    let police = c[1].id;
    while let Some((t, _)) = c[0].sense() {
        c[1].sense().unwrap();
        c[2].sense().unwrap();
        let fire = c[0].id;
        // Sent on the fire brigade's connection: the police force's entity, then a later step.
        send(&mut c[0].stream, &Message::Command(AgentCommand { agent: police, time: t, act: Act::Rest }));
        send(&mut c[0].stream, &Message::Command(AgentCommand { agent: fire, time: t + 5, act: Act::Rest }));
        for client in &mut c {
            client.act(t, Act::Rest);
        }
    }
    let (summary, lines) = run.join().unwrap();
    assert!(
        lines
            .iter()
            .all(|l| l.applied_by_command.get("AK_REST").copied().unwrap_or(0) == if l.time > 3 { 3 } else { 0 }),
        "{lines:?}"
    );
    // Both bad commands of every step but the last, whose may come after its end.
    assert!(lines[..4].iter().all(|l| l.ignored == 2), "{lines:?}");
    assert!(summary.bad_peer_events >= 8);
}

#[test]
fn an_agent_that_disconnects_frees_its_entity_for_a_later_one() {
    let (addr, run) = kernel(6, |_| {});
    let mut c = all_three(addr);
    let ambulance = c[2].id;
    let mut replaced = false;
    let mut attempts = 0;
    while let Some((t, _)) = c[0].sense() {
        c[1].sense().unwrap();
        if t == 2 {
            // The ambulance team's agent goes; a new one takes its entity over.
            let old = c.pop().unwrap();
            drop(old);
            let (mut new, connections) = Client::join_once_free(addr, EntityUrn::AMBULANCE_TEAM);
            attempts = connections;
            assert_eq!(new.id, ambulance);
            // Joined while step 2 waits for the others, it is sensed for step 2 at once.
            assert_eq!(new.sense().map(|(time, _)| time), Some(2));
            c.push(new);
            replaced = true;
        } else {
            c[2].sense().unwrap();
        }
        for client in &mut c {
            client.act(t, Act::Rest);
        }
    }
    assert!(replaced);
    let (summary, lines) = run.join().unwrap();
    assert_eq!(lines.len(), 6);
    assert_eq!(lines[5].agents, 3, "{lines:?}");
    assert_eq!(summary.connections, 3 + attempts);
}
