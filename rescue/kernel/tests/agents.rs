//! The kernel over TCP with small clients of the protocol crate: entities are given and taken
//! back, messages reach their listeners, and bad peers are logged and ignored while the run
//! goes on.

use rescue_kernel::{KernelOptions, RunSummary, StepLine};
use rescue_rcrs::frame::write_frame;
use rescue_rcrs::{Act, AgentCommand, EntityUrn, Message};
use std::io::Write;
use std::net::SocketAddr;
use std::thread::JoinHandle;
use std::time::Duration;

mod support;

use support::{recv, send, Client};

/// A kernel on the test city (one fire brigade, one police force, one ambulance team) on a
/// free port, running in the background.
fn kernel(
    steps: u32,
    configure: impl FnOnce(&mut KernelOptions),
) -> (SocketAddr, JoinHandle<(RunSummary, Vec<StepLine>)>) {
    support::kernel(support::test_city(), steps, configure)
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
