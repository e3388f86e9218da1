//! A kernel that is not there, closes, sends nonsense or never starts makes the team say so and
//! stop with an error; nothing hangs, since every read has a timeout.

use rescue_rcrs::frame::{read_frame, write_frame};
use rescue_rcrs::{translate, Message};
use rescue_team::{Bandwidth, TeamError, TeamOptions};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::Duration;

const TEST_CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

fn options(kernel: SocketAddr) -> TeamOptions {
    TeamOptions {
        kernel,
        connect_timeout: Duration::from_secs(1),
        read_timeout: Duration::from_secs(2),
        bandwidth: Bandwidth::Shared,
        planner: rescue_centre::plan::Planner::default(),
    }
}

fn play(kernel: SocketAddr) -> TeamError {
    rescue_team::play(&options(kernel), &rescue_centre::formulate::builtin_knowledge()).unwrap_err()
}

/// A fake kernel on a free port: `serve` gets each connection with its number.
fn fake(serve: impl Fn(usize, TcpStream) + Send + 'static) -> SocketAddr {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        for (i, s) in listener.incoming().enumerate() {
            let Ok(s) = s else { return };
            serve(i, s);
        }
    });
    addr
}

fn request(s: &mut TcpStream) -> i32 {
    match Message::decode(&read_frame(s, 1 << 20).unwrap()).unwrap() {
        Message::Connect { request_id, .. } => request_id,
        other => panic!("{other:?}"),
    }
}

#[test]
fn no_kernel_is_said_after_the_connect_timeout() {
    // A port just freed, where nothing listens.
    let addr = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let e = play(addr);
    assert!(matches!(e, TeamError::NoKernel { .. }), "{e}");
    assert!(e.to_string().starts_with(&format!("no kernel at {addr} within 1 s")), "{e}");
}

#[test]
fn a_kernel_that_closes_is_said() {
    let addr = fake(|_, s| drop(s));
    let e = play(addr);
    assert!(e.to_string().contains("the connection is closed"), "{e}");
}

#[test]
fn a_kernel_that_sends_nonsense_is_said() {
    let addr = fake(|_, mut s| {
        request(&mut s);
        write_frame(&mut s, &[0xff, 0xfe, 0xfd]).unwrap();
        std::thread::sleep(Duration::from_millis(500));
    });
    let e = play(addr);
    assert!(e.to_string().contains("not a protobuf MessageProto"), "{e}");
}

#[test]
fn a_kernel_that_never_starts_is_said() {
    let loaded = rescue_world::load(TEST_CITY).unwrap();
    let city = rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default());
    let world = rescue_world::sim::World::new(&city, 1);
    let agent = world.humans.iter().find(|h| h.kind.is_agent()).unwrap().id as i32;
    let entities = translate::initial_world(&city, &world, agent);
    let addr = fake(move |i, mut s| {
        let request_id = request(&mut s);
        let answer = if i == 0 {
            Message::ConnectOk { request_id, agent, entities: entities.clone(), config: Default::default() }
        } else {
            Message::ConnectError { request_id, reason: "No more agents".into() }
        };
        write_frame(&mut s, &answer.encode()).unwrap();
        // Kept open, silent.
        std::thread::spawn(move || {
            let _ = read_frame(&mut s, 1 << 20);
            std::thread::sleep(Duration::from_secs(10));
        });
    });
    let e = play(addr);
    assert!(e.to_string().contains("no frame within the read timeout"), "{e}");
}
