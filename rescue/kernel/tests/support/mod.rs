//! A kernel run in the background on a free port, and small agents of the protocol crate.

// Each test file uses part of this.
#![allow(dead_code)]

use rescue_kernel::{Kernel, KernelOptions, RunSummary, StepLine};
use rescue_rcrs::frame::write_frame;
use rescue_rcrs::{read_frame, Act, AgentCommand, EntityId, EntityUrn, FrameError, Message};
use std::net::{SocketAddr, TcpStream};
use std::thread::JoinHandle;
use std::time::Duration;

const TEST_CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

/// How long a client waits for any message.
pub const READ: Duration = Duration::from_secs(60);

/// The test city: one fire brigade, one police force, one ambulance team.
pub fn test_city() -> rescue_world::sim::City {
    let loaded = rescue_world::load(TEST_CITY).unwrap();
    rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default())
}

/// A kernel of `city` on a free port, running in the background; it tells agents that
/// `kernel.agents.ignoreuntil` is 3.
pub fn kernel(
    city: rescue_world::sim::City,
    steps: u32,
    configure: impl FnOnce(&mut KernelOptions),
) -> (SocketAddr, JoinHandle<(RunSummary, Vec<StepLine>)>) {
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

pub struct Client {
    pub stream: TcpStream,
    pub id: EntityId,
}

impl Client {
    pub fn open(addr: SocketAddr) -> TcpStream {
        Client::try_open(addr).unwrap()
    }

    pub fn try_open(addr: SocketAddr) -> std::io::Result<TcpStream> {
        let s = TcpStream::connect(addr)?;
        s.set_read_timeout(Some(READ))?;
        Ok(s)
    }

    /// Connects, asks for an entity of `urn` and acknowledges it.
    pub fn join(addr: SocketAddr, urn: EntityUrn) -> Client {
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

    /// Connects and asks for an entity of `urn`, acknowledging it; `None` when the kernel has
    /// none free ("No more agents").
    pub fn try_join(addr: SocketAddr, urn: EntityUrn) -> Result<Option<Client>, String> {
        let mut stream = Client::try_open(addr).map_err(|e| e.to_string())?;
        let connect = Message::Connect { request_id: 7, version: 2, name: "test".into(), requested: vec![urn] };
        try_send(&mut stream, &connect)?;
        match try_recv(&mut stream)? {
            Message::ConnectOk { request_id: 7, agent, .. } => {
                try_send(&mut stream, &Message::Acknowledge { request_id: 7, agent })?;
                Ok(Some(Client { stream, id: agent }))
            }
            Message::ConnectError { .. } => Ok(None),
            other => Err(format!("not an answer to AK_CONNECT: {other:?}")),
        }
    }

    /// Joins as `urn` once the kernel has freed an entity of it: the kernel hears of a
    /// disconnection on another thread than of the next connection, so it may refuse at first.
    /// Gives the client and the connections it took.
    pub fn join_once_free(addr: SocketAddr, urn: EntityUrn) -> (Client, u64) {
        for attempt in 1..=100 {
            match Client::try_join(addr, urn).unwrap() {
                Some(client) => return (client, attempt),
                None => std::thread::sleep(Duration::from_millis(50)),
            }
        }
        panic!("the kernel never freed an entity of {urn:?}")
    }

    /// The next KA_SENSE: its time and what was heard.
    pub fn sense(&mut self) -> Option<(i32, Vec<AgentCommand>)> {
        self.try_sense().unwrap()
    }

    /// The same, or why it did not come; `None` at the shutdown.
    pub fn try_sense(&mut self) -> Result<Option<(i32, Vec<AgentCommand>)>, String> {
        match try_recv(&mut self.stream)? {
            Message::Sense { agent, time, hearing, .. } => {
                assert_eq!(agent, self.id);
                Ok(Some((time, hearing)))
            }
            Message::Shutdown => Ok(None),
            other => Err(format!("not a KA_SENSE: {other:?}")),
        }
    }

    pub fn act(&mut self, time: i32, act: Act) {
        send(&mut self.stream, &Message::Command(AgentCommand { agent: self.id, time, act }));
    }

    /// Rests every step until the shutdown.
    pub fn rest_to_the_end(mut self) {
        while let Some((t, _)) = self.sense() {
            self.act(t, Act::Rest);
        }
    }
}

pub fn send(s: &mut TcpStream, m: &Message) {
    try_send(s, m).unwrap();
}

pub fn try_send(s: &mut TcpStream, m: &Message) -> Result<(), String> {
    write_frame(s, &m.encode()).map_err(|e| e.to_string())
}

pub fn recv(s: &mut TcpStream) -> Message {
    try_recv(s).unwrap()
}

pub fn try_recv(s: &mut TcpStream) -> Result<Message, String> {
    let frame = read_frame(s, 1 << 28).map_err(|e: FrameError| e.to_string())?;
    Message::decode(&frame).map_err(|e| e.to_string())
}
