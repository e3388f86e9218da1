//! The messages between a kernel and its agents as typed values, and their encoding as
//! `MessageProto`: a URN and components keyed by component URNs, each holding one kind of
//! value. Decoding checks every component an agent or kernel needs and names what is wrong.

use crate::entity::{ChangeSet, Entity, EntityId};
use crate::urn::{CommandComponent, CommandUrn, ControlComponent, ControlUrn, EntityUrn};
use crate::wire::{self, message_component_proto::Component};
use crate::DecodeError;
use prost::Message as _;
use std::collections::BTreeMap;

/// The protocol version agents send in `AK_CONNECT`.
pub const VERSION: i32 = 2;

/// A message of the agent protocol.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// `AK_CONNECT`: an agent asks for an entity of one of these types.
    Connect { request_id: i32, version: i32, name: String, requested: Vec<EntityUrn> },
    /// `AK_ACKNOWLEDGE`: the agent took the entity; only acknowledged agents are sensed.
    Acknowledge { request_id: i32, agent: EntityId },
    /// `KA_CONNECT_OK`: the entity the agent now controls, its initial world and the config.
    ConnectOk { request_id: i32, agent: EntityId, entities: Vec<Entity>, config: BTreeMap<String, String> },
    /// `KA_CONNECT_ERROR`.
    ConnectError { request_id: i32, reason: String },
    /// `KA_SENSE`: what the agent perceives this step and what it heard.
    Sense { agent: EntityId, time: i32, updates: ChangeSet, hearing: Vec<AgentCommand> },
    /// `SHUTDOWN`: the run is over.
    Shutdown,
    /// A command of an agent.
    Command(AgentCommand),
}

/// A command of an agent, for the step `time`.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentCommand {
    pub agent: EntityId,
    pub time: i32,
    pub act: Act,
}

/// What a command asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Act {
    Rest,
    /// Along `path`, areas starting where the agent is; to a point of the last one, or its
    /// centre.
    Move {
        path: Vec<EntityId>,
        destination: Option<(i32, i32)>,
    },
    Extinguish {
        target: EntityId,
        water: i32,
    },
    Clear {
        target: EntityId,
    },
    ClearArea {
        x: i32,
        y: i32,
    },
    Rescue {
        target: EntityId,
    },
    Load {
        target: EntityId,
    },
    Unload,
    /// By voice: heard within the voice channel's range.
    Say {
        message: Vec<u8>,
    },
    /// On a channel.
    Speak {
        channel: i32,
        message: Vec<u8>,
    },
    /// The channels to hear from the next step on.
    Subscribe {
        channels: Vec<i32>,
    },
    Tell {
        message: Vec<u8>,
    },
}

impl Act {
    pub fn urn(&self) -> CommandUrn {
        match self {
            Act::Rest => CommandUrn::AK_REST,
            Act::Move { .. } => CommandUrn::AK_MOVE,
            Act::Extinguish { .. } => CommandUrn::AK_EXTINGUISH,
            Act::Clear { .. } => CommandUrn::AK_CLEAR,
            Act::ClearArea { .. } => CommandUrn::AK_CLEAR_AREA,
            Act::Rescue { .. } => CommandUrn::AK_RESCUE,
            Act::Load { .. } => CommandUrn::AK_LOAD,
            Act::Unload => CommandUrn::AK_UNLOAD,
            Act::Say { .. } => CommandUrn::AK_SAY,
            Act::Speak { .. } => CommandUrn::AK_SPEAK,
            Act::Subscribe { .. } => CommandUrn::AK_SUBSCRIBE,
            Act::Tell { .. } => CommandUrn::AK_TELL,
        }
    }

    /// The action of the step (one per agent counts), not a message or a subscription.
    pub fn is_action(&self) -> bool {
        !matches!(self, Act::Say { .. } | Act::Speak { .. } | Act::Subscribe { .. } | Act::Tell { .. })
    }
}

impl Message {
    /// The message's name, as the server calls it.
    pub fn name(&self) -> &'static str {
        match self {
            Message::Connect { .. } => ControlUrn::AK_CONNECT.name(),
            Message::Acknowledge { .. } => ControlUrn::AK_ACKNOWLEDGE.name(),
            Message::ConnectOk { .. } => ControlUrn::KA_CONNECT_OK.name(),
            Message::ConnectError { .. } => ControlUrn::KA_CONNECT_ERROR.name(),
            Message::Sense { .. } => ControlUrn::KA_SENSE.name(),
            Message::Shutdown => ControlUrn::SHUTDOWN.name(),
            Message::Command(c) => c.act.urn().name(),
        }
    }

    /// The bytes of one frame.
    pub fn encode(&self) -> Vec<u8> {
        self.to_wire().encode_to_vec()
    }

    /// The message of one frame's bytes.
    pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
        let proto = wire::MessageProto::decode(bytes).map_err(|e| DecodeError::Protobuf(e.to_string()))?;
        Message::from_wire(proto)
    }

    pub(crate) fn to_wire(&self) -> wire::MessageProto {
        let mut m = Components::default();
        let urn = match self {
            Message::Connect { request_id, version, name, requested } => {
                m.control(ControlComponent::RequestID, Component::IntValue(*request_id));
                m.control(ControlComponent::Version, Component::IntValue(*version));
                m.control(ControlComponent::Name, Component::StringValue(name.clone()));
                let types = requested.iter().map(|u| u.code()).collect();
                m.control(ControlComponent::RequestedEntityTypes, Component::IntList(ints(types)));
                ControlUrn::AK_CONNECT.code()
            }
            Message::Acknowledge { request_id, agent } => {
                m.control(ControlComponent::RequestID, Component::IntValue(*request_id));
                m.control(ControlComponent::AgentID, Component::EntityId(*agent));
                ControlUrn::AK_ACKNOWLEDGE.code()
            }
            Message::ConnectOk { request_id, agent, entities, config } => {
                m.control(ControlComponent::RequestID, Component::IntValue(*request_id));
                m.control(ControlComponent::AgentID, Component::EntityId(*agent));
                let entities = wire::EntityListProto { entities: entities.iter().map(Entity::to_wire).collect() };
                m.control(ControlComponent::Entities, Component::EntityList(entities));
                m.control(ControlComponent::AgentConfig, Component::Config(wire::ConfigProto { data: config.clone() }));
                ControlUrn::KA_CONNECT_OK.code()
            }
            Message::ConnectError { request_id, reason } => {
                m.control(ControlComponent::RequestID, Component::IntValue(*request_id));
                m.control(ControlComponent::Reason, Component::StringValue(reason.clone()));
                ControlUrn::KA_CONNECT_ERROR.code()
            }
            Message::Sense { agent, time, updates, hearing } => {
                m.control(ControlComponent::AgentID, Component::EntityId(*agent));
                m.control(ControlComponent::Time, Component::IntValue(*time));
                m.control(ControlComponent::Updates, Component::ChangeSet(updates.to_wire()));
                let heard = wire::MessageListProto { commands: hearing.iter().map(AgentCommand::to_wire).collect() };
                m.control(ControlComponent::Hearing, Component::CommandList(heard));
                ControlUrn::KA_SENSE.code()
            }
            Message::Shutdown => ControlUrn::SHUTDOWN.code(),
            Message::Command(c) => return c.to_wire(),
        };
        wire::MessageProto { urn, components: m.0 }
    }

    pub(crate) fn from_wire(proto: wire::MessageProto) -> Result<Message, DecodeError> {
        if let Some(command) = CommandUrn::from_code(proto.urn) {
            return AgentCommand::from_wire(command, proto.components).map(Message::Command);
        }
        let urn = ControlUrn::from_code(proto.urn).ok_or(DecodeError::UnknownMessage(proto.urn))?;
        let mut c = Parts { message: urn.name(), components: proto.components };
        use ControlComponent as C;
        Ok(match urn {
            ControlUrn::AK_CONNECT => Message::Connect {
                request_id: c.int(C::RequestID)?,
                version: c.int(C::Version)?,
                name: c.string(C::Name)?,
                requested: c
                    .ints(C::RequestedEntityTypes)?
                    .into_iter()
                    .map(|u| EntityUrn::from_code(u).ok_or(DecodeError::UnknownEntity(u)))
                    .collect::<Result<_, _>>()?,
            },
            ControlUrn::AK_ACKNOWLEDGE => {
                Message::Acknowledge { request_id: c.int(C::RequestID)?, agent: c.entity_id(C::AgentID)? }
            }
            ControlUrn::KA_CONNECT_OK => Message::ConnectOk {
                request_id: c.int(C::RequestID)?,
                agent: c.entity_id(C::AgentID)?,
                entities: match c.take(C::Entities, "entity list")? {
                    Component::EntityList(l) => {
                        l.entities.into_iter().map(Entity::from_wire).collect::<Result<_, _>>()?
                    }
                    _ => return Err(c.wrong(C::Entities, "entity list")),
                },
                config: match c.take(C::AgentConfig, "config")? {
                    Component::Config(config) => config.data,
                    _ => return Err(c.wrong(C::AgentConfig, "config")),
                },
            },
            ControlUrn::KA_CONNECT_ERROR => {
                Message::ConnectError { request_id: c.int(C::RequestID)?, reason: c.string(C::Reason)? }
            }
            ControlUrn::KA_SENSE => Message::Sense {
                agent: c.entity_id(C::AgentID)?,
                time: c.int(C::Time)?,
                updates: match c.take(C::Updates, "change set")? {
                    Component::ChangeSet(s) => ChangeSet::from_wire(s)?,
                    _ => return Err(c.wrong(C::Updates, "change set")),
                },
                hearing: match c.take(C::Hearing, "command list")? {
                    Component::CommandList(l) => l
                        .commands
                        .into_iter()
                        .map(|m| {
                            let urn = CommandUrn::from_code(m.urn).ok_or(DecodeError::UnknownMessage(m.urn))?;
                            AgentCommand::from_wire(urn, m.components)
                        })
                        .collect::<Result<_, _>>()?,
                    _ => return Err(c.wrong(C::Hearing, "command list")),
                },
            },
            ControlUrn::SHUTDOWN => Message::Shutdown,
            other => return Err(DecodeError::NotForAgents(other)),
        })
    }
}

impl AgentCommand {
    pub(crate) fn to_wire(&self) -> wire::MessageProto {
        let mut m = Components::default();
        m.control(ControlComponent::AgentID, Component::EntityId(self.agent));
        m.control(ControlComponent::Time, Component::IntValue(self.time));
        use CommandComponent as K;
        match &self.act {
            Act::Rest | Act::Unload => {}
            Act::Move { path, destination } => {
                m.command(K::Path, Component::EntityIdList(ints(path.clone())));
                let (x, y) = destination.unwrap_or((-1, -1));
                m.command(K::DestinationX, Component::IntValue(x));
                m.command(K::DestinationY, Component::IntValue(y));
            }
            Act::Extinguish { target, water } => {
                m.command(K::Target, Component::EntityId(*target));
                m.command(K::Water, Component::IntValue(*water));
            }
            Act::Clear { target } | Act::Rescue { target } | Act::Load { target } => {
                m.command(K::Target, Component::EntityId(*target))
            }
            Act::ClearArea { x, y } => {
                m.command(K::DestinationX, Component::IntValue(*x));
                m.command(K::DestinationY, Component::IntValue(*y));
            }
            Act::Say { message } | Act::Tell { message } => m.command(K::Message, Component::RawData(message.clone())),
            Act::Speak { channel, message } => {
                m.command(K::Channel, Component::IntValue(*channel));
                m.command(K::Message, Component::RawData(message.clone()));
            }
            Act::Subscribe { channels } => m.command(K::Channels, Component::IntList(ints(channels.clone()))),
        }
        wire::MessageProto { urn: self.act.urn().code(), components: m.0 }
    }

    fn from_wire(
        urn: CommandUrn,
        components: BTreeMap<i32, wire::MessageComponentProto>,
    ) -> Result<AgentCommand, DecodeError> {
        let mut c = Parts { message: urn.name(), components };
        let agent = c.entity_id(ControlComponent::AgentID)?;
        let time = c.int(ControlComponent::Time)?;
        use CommandComponent as K;
        let act = match urn {
            CommandUrn::AK_REST => Act::Rest,
            CommandUrn::AK_MOVE => {
                let path = c.entity_ids(K::Path)?;
                let x = c.int_or(K::DestinationX, -1)?;
                let y = c.int_or(K::DestinationY, -1)?;
                Act::Move { path, destination: (x != -1 || y != -1).then_some((x, y)) }
            }
            CommandUrn::AK_EXTINGUISH => Act::Extinguish { target: c.entity_id(K::Target)?, water: c.int(K::Water)? },
            CommandUrn::AK_CLEAR => Act::Clear { target: c.entity_id(K::Target)? },
            CommandUrn::AK_CLEAR_AREA => Act::ClearArea { x: c.int(K::DestinationX)?, y: c.int(K::DestinationY)? },
            CommandUrn::AK_RESCUE => Act::Rescue { target: c.entity_id(K::Target)? },
            CommandUrn::AK_LOAD => Act::Load { target: c.entity_id(K::Target)? },
            CommandUrn::AK_UNLOAD => Act::Unload,
            CommandUrn::AK_SAY => Act::Say { message: c.bytes(K::Message)? },
            CommandUrn::AK_TELL => Act::Tell { message: c.bytes(K::Message)? },
            CommandUrn::AK_SPEAK => Act::Speak { channel: c.int(K::Channel)?, message: c.bytes(K::Message)? },
            CommandUrn::AK_SUBSCRIBE => Act::Subscribe { channels: c.ints(K::Channels)? },
        };
        Ok(AgentCommand { agent, time, act })
    }
}

fn ints(values: Vec<i32>) -> wire::IntListProto {
    wire::IntListProto { values }
}

/// Components being written.
#[derive(Default)]
struct Components(BTreeMap<i32, wire::MessageComponentProto>);

impl Components {
    fn control(&mut self, key: ControlComponent, value: Component) {
        self.0.insert(key.code(), wire::MessageComponentProto { component: Some(value) });
    }

    fn command(&mut self, key: CommandComponent, value: Component) {
        self.0.insert(key.code(), wire::MessageComponentProto { component: Some(value) });
    }
}

/// A component key of either kind, for reading.
trait Key: Copy {
    fn code(self) -> i32;
    fn name(self) -> &'static str;
}

impl Key for ControlComponent {
    fn code(self) -> i32 {
        ControlComponent::code(self)
    }
    fn name(self) -> &'static str {
        ControlComponent::name(self)
    }
}

impl Key for CommandComponent {
    fn code(self) -> i32 {
        CommandComponent::code(self)
    }
    fn name(self) -> &'static str {
        CommandComponent::name(self)
    }
}

/// Components being read, of the message named `message`.
struct Parts {
    message: &'static str,
    components: BTreeMap<i32, wire::MessageComponentProto>,
}

impl Parts {
    fn take(&mut self, key: impl Key, kind: &'static str) -> Result<Component, DecodeError> {
        self.components.remove(&key.code()).and_then(|c| c.component).ok_or(DecodeError::Missing {
            message: self.message,
            component: key.name(),
            kind,
        })
    }

    fn wrong(&self, key: impl Key, kind: &'static str) -> DecodeError {
        DecodeError::WrongKind { message: self.message, component: key.name(), kind }
    }

    fn int(&mut self, key: impl Key) -> Result<i32, DecodeError> {
        match self.take(key, "int")? {
            Component::IntValue(v) => Ok(v),
            _ => Err(self.wrong(key, "int")),
        }
    }

    fn int_or(&mut self, key: impl Key, default: i32) -> Result<i32, DecodeError> {
        if self.components.contains_key(&key.code()) {
            self.int(key)
        } else {
            Ok(default)
        }
    }

    fn entity_id(&mut self, key: impl Key) -> Result<EntityId, DecodeError> {
        match self.take(key, "entity id")? {
            Component::EntityId(v) => Ok(v),
            _ => Err(self.wrong(key, "entity id")),
        }
    }

    fn entity_ids(&mut self, key: impl Key) -> Result<Vec<EntityId>, DecodeError> {
        match self.take(key, "entity id list")? {
            Component::EntityIdList(l) => Ok(l.values),
            _ => Err(self.wrong(key, "entity id list")),
        }
    }

    fn ints(&mut self, key: impl Key) -> Result<Vec<i32>, DecodeError> {
        match self.take(key, "int list")? {
            Component::IntList(l) => Ok(l.values),
            _ => Err(self.wrong(key, "int list")),
        }
    }

    fn string(&mut self, key: impl Key) -> Result<String, DecodeError> {
        match self.take(key, "string")? {
            Component::StringValue(s) => Ok(s),
            _ => Err(self.wrong(key, "string")),
        }
    }

    fn bytes(&mut self, key: impl Key) -> Result<Vec<u8>, DecodeError> {
        match self.take(key, "raw data")? {
            Component::RawData(b) => Ok(b),
            _ => Err(self.wrong(key, "raw data")),
        }
    }
}
