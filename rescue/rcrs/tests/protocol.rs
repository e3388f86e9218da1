//! The protocol's values survive encoding, frames are read as the reference client writes
//! them, and bad bytes are named errors.

use rescue_rcrs::frame::{read_frame, write_frame, FrameError};
use rescue_rcrs::translate;
use rescue_rcrs::wire;
use rescue_rcrs::{
    Act, AgentCommand, ChangeSet, DecodeError, Edge, Entity, EntityUrn, Message, Property, PropertyUrn, Value,
};
use std::collections::BTreeMap;

fn every_act() -> Vec<Act> {
    vec![
        Act::Rest,
        Act::Move { path: vec![1, 2, 3], destination: None },
        Act::Move { path: vec![4], destination: Some((10, -20)) },
        Act::Extinguish { target: 7, water: 500 },
        Act::Clear { target: 8 },
        Act::ClearArea { x: 1, y: 2 },
        Act::Rescue { target: 9 },
        Act::Load { target: 10 },
        Act::Unload,
        Act::Say { message: b"HELP".to_vec() },
        Act::Speak { channel: 1, message: vec![0, 255] },
        Act::Subscribe { channels: vec![1, 2] },
        Act::Tell { message: b"x".to_vec() },
    ]
}

fn every_message() -> Vec<Message> {
    let entity = Entity {
        urn: EntityUrn::ROAD,
        id: 5,
        properties: vec![
            Property::new(PropertyUrn::X, Value::Int(3)),
            Property::new(
                PropertyUrn::EDGES,
                Value::Edges(vec![Edge { start_x: 0, start_y: 1, end_x: 2, end_y: 3, neighbour: 0 }]),
            ),
            Property::new(PropertyUrn::APEXES, Value::IntList(vec![0, 1, 2, 3])),
            Property::new(PropertyUrn::IGNITION, Value::Bool(true)),
            Property::new(PropertyUrn::TEMPERATURE, Value::Double(20.5)),
            Property::new(PropertyUrn::POSITION_HISTORY, Value::IntMatrix(vec![vec![1], vec![2, 3]])),
            Property::new(PropertyUrn::BUILDING_ATTRIBUTES, Value::Bytes(vec![9])),
            Property::new(PropertyUrn::DIRECTION, Value::Point(1.5, -2.0)),
            Property::undefined(PropertyUrn::BLOCKADES),
        ],
    };
    let mut messages = vec![
        Message::Connect { request_id: 3, version: 2, name: "fb".into(), requested: vec![EntityUrn::FIRE_BRIGADE] },
        Message::Acknowledge { request_id: 3, agent: 12 },
        Message::ConnectOk {
            request_id: 3,
            agent: 12,
            entities: vec![entity.clone()],
            config: BTreeMap::from([("clear.repair.distance".to_string(), "10000".to_string())]),
        },
        Message::ConnectError { request_id: 4, reason: "No more agents".into() },
        Message::Sense {
            agent: 12,
            time: 7,
            updates: ChangeSet { changes: vec![entity], deletes: vec![40] },
            hearing: vec![AgentCommand { agent: 13, time: 6, act: Act::Say { message: b"Help".to_vec() } }],
        },
        Message::Shutdown,
    ];
    messages.extend(every_act().into_iter().map(|act| Message::Command(AgentCommand { agent: 12, time: 7, act })));
    messages
}

#[test]
fn every_message_and_command_decodes_to_itself() {
    for m in every_message() {
        assert_eq!(Message::decode(&m.encode()), Ok(m.clone()), "{}", m.name());
    }
}

#[test]
fn a_message_encodes_to_the_same_bytes_every_time() {
    for m in every_message() {
        assert_eq!(m.encode(), m.clone().encode());
    }
}

#[test]
fn frames_carry_a_big_endian_length() {
    let m = Message::Shutdown.encode();
    let mut out = Vec::new();
    write_frame(&mut out, &m).unwrap();
    assert_eq!(&out[..4], &(m.len() as u32).to_be_bytes());
    assert_eq!(read_frame(&mut &out[..], 100).unwrap(), m);
}

#[test]
fn bad_frames_are_named() {
    assert!(matches!(read_frame(&mut &[][..], 100), Err(FrameError::Closed)));
    assert!(matches!(read_frame(&mut &[0, 0][..], 100), Err(FrameError::Truncated { expected: 4, got: 2 })));
    assert!(matches!(read_frame(&mut &[0, 0, 0, 9, 1][..], 100), Err(FrameError::Truncated { expected: 9, got: 1 })));
    assert!(matches!(read_frame(&mut &[0, 0, 1, 0][..], 100), Err(FrameError::TooLarge { size: 256, limit: 100 })));
}

/// A connection the peer reset after `before` bytes.
struct Reset {
    before: Vec<u8>,
}

impl std::io::Read for Reset {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.before.is_empty() {
            return Err(std::io::Error::from(std::io::ErrorKind::ConnectionReset));
        }
        let n = buf.len().min(self.before.len());
        buf[..n].copy_from_slice(&self.before[..n]);
        self.before.drain(..n);
        Ok(n)
    }
}

#[test]
fn a_reset_connection_is_a_closed_one() {
    assert!(matches!(read_frame(&mut Reset { before: Vec::new() }, 100), Err(FrameError::Closed)));
    let cut = read_frame(&mut Reset { before: vec![0, 0, 0, 9, 1, 2] }, 100);
    assert!(matches!(cut, Err(FrameError::Truncated { expected: 9, got: 2 })), "{cut:?}");
    let write = rescue_rcrs::frame::write_error(std::io::Error::from(std::io::ErrorKind::BrokenPipe));
    assert_eq!(write.to_string(), "the connection is closed");
}

#[test]
fn bad_messages_are_named() {
    use prost::Message as _;
    let unknown = wire::MessageProto { urn: 0x7777, components: BTreeMap::new() }.encode_to_vec();
    assert_eq!(Message::decode(&unknown), Err(DecodeError::UnknownMessage(0x7777)));
    let no_agent = wire::MessageProto { urn: 0x1301, components: BTreeMap::new() }.encode_to_vec();
    assert_eq!(Message::decode(&no_agent).unwrap_err().to_string(), "AK_REST lacks its AgentID (entity id)");
    let garbage = [0xff, 0xff, 0xff];
    assert!(matches!(Message::decode(&garbage), Err(DecodeError::Protobuf(_))));
    let mut connect = Message::Connect { request_id: 1, version: 2, name: "x".into(), requested: vec![] }.encode();
    // An unknown entity type among those requested.
    let mut proto = wire::MessageProto::decode(&connect[..]).unwrap();
    proto.components.get_mut(&0x0205).unwrap().component =
        Some(wire::message_component_proto::Component::IntList(wire::IntListProto { values: vec![0x9999] }));
    connect = proto.encode_to_vec();
    assert_eq!(Message::decode(&connect), Err(DecodeError::UnknownEntity(0x9999)));
}

#[test]
fn the_test_citys_areas_are_entities_with_their_outline_and_neighbours() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let loaded = rescue_world::load(dir).unwrap();
    let city = rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default());
    let world = rescue_world::sim::World::new(&city, 1);
    for a in city.map.area_indices() {
        let area = city.map.area(a);
        let e = translate::area(&city, a);
        assert_eq!(e.id, area.id as i32);
        assert_eq!(e.int(PropertyUrn::X), Some(area.centroid.x));
        let Some(Value::Edges(edges)) = e.get(PropertyUrn::EDGES) else { panic!("no edges") };
        assert_eq!(edges.len(), area.edges.len());
        // Each passable side names its neighbour's GML id, each wall 0.
        for (edge, side) in edges.iter().zip(&area.edges) {
            let expected = side.neighbour.map_or(0, |n| city.map.area(n).id as i32);
            assert_eq!(edge.neighbour, expected);
            assert_eq!((edge.start_x, edge.start_y), (side.start.x, side.start.y));
        }
        assert_eq!(e.ints(PropertyUrn::APEXES).map(<[i32]>::len), Some(2 * area.edges.len()));
        assert_eq!(e.urn, translate::area_urn(&city, a));
    }
    let agent = world.humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let id = world.humans[agent].id as i32;
    let initial = translate::initial_world(&city, &world, id);
    assert_eq!(initial.len(), city.map.areas().len() + world.humans.iter().filter(|h| h.kind.is_agent()).count());
    let me = initial.iter().find(|e| e.id == id).unwrap();
    assert_eq!(me.int(PropertyUrn::HP), Some(world.humans[agent].hp as i32));
    assert_eq!(me.int(PropertyUrn::POSITION), Some(city.map.area(world.humans[agent].area).id as i32));
    assert!(initial.iter().all(|e| e.urn != EntityUrn::CIVILIAN), "civilians are left to perception");
}

#[test]
fn commands_become_the_simulators_actions() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let loaded = rescue_world::load(dir).unwrap();
    let city = rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default());
    let world = rescue_world::sim::World::new(&city, 1);
    let agent = world.humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let road = city.map.roads().next().unwrap().0;
    let road_id = city.map.area(road).id as i32;
    let action = translate::action(&city, &world, agent, &Act::Move { path: vec![1, road_id], destination: None });
    assert_eq!(action, Ok(rescue_world::sim::Action::Move { to: road }));
    assert_eq!(
        translate::action(&city, &world, agent, &Act::Move { path: vec![], destination: None }),
        Err(translate::Untranslatable::EmptyPath)
    );
    assert_eq!(
        translate::action(&city, &world, agent, &Act::Rescue { target: -5 }),
        Err(translate::Untranslatable::NoHuman(-5))
    );
    if let Some(b) = world.blockades.first() {
        assert_eq!(
            translate::action(&city, &world, agent, &Act::Clear { target: b.id as i32 }),
            Ok(rescue_world::sim::Action::Clear { road: b.road })
        );
    }
}

/// A map and the map rebuilt from the initial world a kernel sends of it.
fn assert_rebuilds(city: &rescue_world::sim::City) {
    let world = rescue_world::sim::World::new(city, 1);
    let agent = world.humans.iter().find(|h| h.kind.is_agent()).unwrap().id as i32;
    let entities = translate::initial_world(city, &world, agent);
    let map = rescue_rcrs::rebuild::map_of(&entities).unwrap();
    assert_eq!(map.areas().len(), city.map.areas().len());
    for (a, b) in city.map.areas().iter().zip(map.areas()) {
        assert_eq!((a.id, &a.kind, a.centroid), (b.id, &b.kind, b.centroid));
        // RCRS sends a building's ground area, not a road's, which is computed again.
        if a.is_building() {
            assert_eq!(a.ground_area, b.ground_area);
        } else {
            assert!(a.ground_area.abs_diff(b.ground_area) <= 1, "{a:?} {b:?}");
        }
        assert_eq!(a.edges.len(), b.edges.len());
        for (x, y) in a.edges.iter().zip(&b.edges) {
            assert_eq!((x.start, x.end), (y.start, y.end));
            let id = |m: &rescue_world::Map, n: Option<rescue_world::map::AreaIdx>| n.map(|n| m.area(n).id);
            assert_eq!(id(&city.map, x.neighbour), id(&map, y.neighbour));
        }
    }
    for i in city.map.area_indices() {
        assert_eq!(city.map.neighbours(i), map.neighbours(i));
    }
}

#[test]
fn the_map_rebuilt_from_an_initial_world_is_the_kernels_map() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let loaded = rescue_world::load(dir).unwrap();
    assert_rebuilds(&rescue_world::sim::City::from_loaded(loaded, rescue_world::sim::Params::default()));
    let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    assert_rebuilds(&rescue_world::sim::City::new(
        g.map,
        g.scenario,
        spec.settings(),
        rescue_world::sim::Params::default(),
    ));
}

#[test]
fn the_settings_read_back_from_the_config_a_kernel_sends() {
    let spec = rescue_world::generate::Spec::preset("montreal").unwrap();
    let settings = spec.settings();
    let config = rescue_world::map::write::config_of(&settings).unwrap();
    let sent: BTreeMap<String, String> =
        config.keys().map(|k| (k.to_string(), config.get(k).unwrap().to_string())).collect();
    assert_eq!(rescue_rcrs::rebuild::settings_of(&sent).unwrap(), settings);
}

/// What every agent perceives, sent as a KA_SENSE and read back, is what it perceived.
#[test]
fn a_sense_reads_back_as_the_observation_it_was_made_of() {
    let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let city = rescue_world::sim::City::new(g.map, g.scenario, spec.settings(), rescue_world::sim::Params::default());
    let mut sim = rescue_world::sim::Simulation::new(city, 2);
    let sight = rescue_world::sim::perception::Sight::new(sim.city());
    let (mut humans, mut blockades, mut calls) = (0, 0, 0);
    for t in 0..40 {
        if t % 8 == 0 {
            let (city, world) = (sim.city(), sim.world());
            let scene = sight.scene(city, world);
            for (i, h) in world.humans.iter().enumerate().filter(|(_, h)| h.kind.is_agent()) {
                let seen = scene.human(i);
                let updates = translate::perceived(city, world, Some(i), &seen);
                let hearing: Vec<AgentCommand> = seen
                    .calls
                    .iter()
                    .map(|c| AgentCommand {
                        agent: c.civilian as i32,
                        time: t,
                        act: Act::Say { message: b"Help".to_vec() },
                    })
                    .collect();
                let back = rescue_rcrs::rebuild::observation_of(&city.map, seen.time, h.id as i32, &updates, &hearing)
                    .unwrap();
                assert_eq!(back, seen, "agent {} at {t}", h.id);
                humans += seen.humans.len();
                blockades += seen.roads.iter().map(|r| r.blockades.len()).sum::<usize>();
                calls += seen.calls.len();
            }
        }
        let commands = rescue_world::sim::Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
    assert!(humans > 0 && blockades > 0 && calls > 0, "{humans} humans, {blockades} blockades, {calls} calls seen");
}
