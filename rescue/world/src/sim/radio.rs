//! Radio: messages between agents and centres over channels with limited bandwidth, losses and
//! corruption, after RCRS's `ChannelCommunicationModel` and the `comms.channels.*` config.
//!
//! A [`Message`] is encoded to bytes with a compact binary encoding (LEB128 varints; see
//! [`encode`]) and framed with a CRC-32 of those bytes (IEEE 802.3, the polynomial of zip and
//! Ethernet; see [`crc32`]). A frame is what bandwidth counts and what noise damages. On
//! delivery a frame whose checksum fails, or whose bytes do not decode, is discarded and
//! counted: a corrupted message is never believed. A corruption that keeps the checksum valid
//! and the bytes decodable would be believed: for the random bit flips done here that has
//! probability about 2⁻³² per corrupted frame (CRC-32 catches every error of 1 to 3 bits in
//! frames below 11 kB and every burst up to 32 bits; other patterns slip through with that
//! probability), so in a run of a million corrupted frames it is unlikely to happen even once.
//! The statistics count such frames ([`RadioStats::undetected`]) from the truth the radio
//! knows, for experiments; receivers cannot tell them apart. Decoding never panics on any
//! bytes: every length is checked against what is left before anything is allocated.
//!
//! Channels are the config's (`Settings::comms`), in its order, or without any
//! [`default_channels`]: channel 0 voice and channel 1 radio exactly as `comms-05-medium.cfg`
//! sets them (voice: 30 m, one message of 256 bytes per step, 10% input dropout; radio: 1024
//! bytes per step, 10% input failure, 5% output dropout).
//!
//! Noise follows RCRS's meaning of the config keys, read from its sources: *failure*
//! (`FailureNoise`) loses a message, *dropout* (`DropoutNoise`) wipes its content (the receiver
//! gets an empty message, which it can only discard). Here a failure drops the frame and a
//! dropout corrupts it (1 to 8 distinct random bits flipped), which the checksum detects. Input
//! noise strikes a message once, for every listener; output noise strikes each copy. Noise is
//! drawn from the radio's own [`SplitMix64`], seeded apart from the world's, so talking does not
//! change the simulation's randomness; each frame draws one number from it and derives the rest,
//! so raising a probability drops a superset of the frames at a lower one (same seed and sends).
//! [`Radio::set_noise`] replaces every channel's noise, for experiments from 0 to 50% loss.
//!
//! Simplifications against RCRS:
//!
//! - Bandwidth is counted per sender by default (each sender may put a channel's bandwidth on it
//!   per step); RCRS counts a radio channel's bandwidth for all senders together, first come
//!   first served, which [`Budget::PerChannel`] gives. A message that does not fit is refused
//!   whole and counted ([`RadioStats::over_bandwidth`]); so are voice messages over
//!   `messages.size` or beyond `messages.max` per step.
//! - Sender, channel and step travel beside the frame (RCRS's `AKSpeak` header) and are never
//!   damaged; senders do not hear their own messages.
//! - Subscriptions are not limited to `comms.channels.max.platoon` / `.centre`.
//! - Messages sent during a step are delivered by [`Radio::deliver`] at its end; the
//!   receiver acts on them in the next step, RCRS's one-step delay.

use super::perception::{HelpCall, Observation, OwnState, SeenBlockade, SeenBuilding, SeenHuman, SeenRoad};
use super::world::{fieryness, HumanKind};
use crate::map::{AreaIdx, Point};
use crate::settings::{self, ChannelKind, Settings};
use splitmix::SplitMix64;
use std::collections::BTreeMap;

/// What goes over the radio.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Message {
    /// An observer's observation, for the centre.
    Report(Observation),
    /// Bytes of the sender's own meaning.
    Raw(Vec<u8>),
}

/// The losses and corruptions of one stage of a channel, as probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Noise {
    /// A message is lost.
    pub drop: f64,
    /// A message that is not lost arrives with bits flipped.
    pub corrupt: f64,
}

impl Noise {
    pub const NONE: Noise = Noise { drop: 0.0, corrupt: 0.0 };
}

/// A channel as the radio runs it.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    pub kind: ChannelKind,
    /// Strikes each message once, for all its listeners.
    pub input: Noise,
    /// Strikes each copy a listener gets.
    pub output: Noise,
}

impl ChannelSpec {
    /// A channel of the config: failure loses, dropout corrupts (see the module docs).
    pub fn from_settings(c: &settings::Channel) -> ChannelSpec {
        let p = |x: Option<f64>| x.unwrap_or(0.0);
        ChannelSpec {
            kind: c.kind.clone(),
            input: Noise { drop: p(c.input_failure), corrupt: p(c.input_dropout) },
            output: Noise { drop: p(c.output_failure), corrupt: p(c.output_dropout) },
        }
    }
}

/// The channels used when the config has none: channels 0 and 1 of `comms-05-medium.cfg`.
pub fn default_channels() -> Vec<ChannelSpec> {
    vec![
        ChannelSpec {
            kind: ChannelKind::Voice { range: 30_000, message_size: 256, messages_max: 1 },
            input: Noise { drop: 0.0, corrupt: 0.1 },
            output: Noise::NONE,
        },
        ChannelSpec {
            kind: ChannelKind::Radio { bandwidth: 1024 },
            input: Noise { drop: 0.1, corrupt: 0.0 },
            output: Noise { drop: 0.0, corrupt: 0.05 },
        },
    ]
}

/// Whose bytes a radio channel's bandwidth limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Budget {
    /// Each sender may send up to the bandwidth per step.
    #[default]
    PerSender,
    /// All senders together, first come first served (RCRS's `RadioChannel`).
    PerChannel,
}

/// Why a message was not sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SendError {
    #[error("there is no channel {0}")]
    NoChannel(usize),
    #[error("{size} bytes do not fit in the {left} bytes left on the channel this step")]
    OverBandwidth { size: usize, left: usize },
    #[error("a voice message holds at most {max} bytes, not {size}")]
    Oversize { size: usize, max: usize },
    #[error("a sender may say at most {max} voice message(s) per step")]
    TooMany { max: u32 },
    #[error("a voice sender needs a position (Radio::place)")]
    Unplaced,
}

/// A message as a listener received it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Delivered {
    /// The step it was sent in.
    pub step: u32,
    pub channel: usize,
    pub from: u32,
    pub to: u32,
    pub message: Message,
}

/// Counts of what the radio did. `copies` = `dropped` + `corrupted` + `delivered`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct RadioStats {
    /// Messages put on a channel.
    pub sent: u64,
    /// Their frames' bytes.
    pub bytes_sent: u64,
    /// Messages refused for bandwidth, voice size or voice count.
    pub over_bandwidth: u64,
    /// Copies of sent messages, one per listener.
    pub copies: u64,
    /// Copies lost.
    pub dropped: u64,
    /// Copies that arrived corrupted, were detected and were discarded.
    pub corrupted: u64,
    /// Copies that arrived and were decoded.
    pub delivered: u64,
    pub bytes_delivered: u64,
    /// Of the delivered copies, those corrupted all the same (a valid checksum by chance);
    /// known only to the radio.
    pub undetected: u64,
}

impl RadioStats {
    fn add(&mut self, o: &RadioStats) {
        self.sent += o.sent;
        self.bytes_sent += o.bytes_sent;
        self.over_bandwidth += o.over_bandwidth;
        self.copies += o.copies;
        self.dropped += o.dropped;
        self.corrupted += o.corrupted;
        self.delivered += o.delivered;
        self.bytes_delivered += o.bytes_delivered;
        self.undetected += o.undetected;
    }
}

/// A frame waiting for the end of the step.
#[derive(Debug, Clone)]
struct Frame {
    channel: usize,
    from: u32,
    bytes: Vec<u8>,
}

/// The channels, their listeners and the messages of the step.
#[derive(Debug, Clone)]
pub struct Radio {
    channels: Vec<ChannelSpec>,
    /// Per channel, the listeners' entity ids, sorted.
    listeners: Vec<Vec<u32>>,
    /// Where each entity is, for voice.
    positions: BTreeMap<u32, Point>,
    budget: Budget,
    /// Bytes and messages used this step, per (channel, sender); the sender is `u32::MAX` for a
    /// channel's shared budget.
    used: BTreeMap<(usize, u32), (usize, u32)>,
    queue: Vec<Frame>,
    rng: SplitMix64,
    step: RadioStats,
    total: RadioStats,
    history: Vec<(u32, RadioStats)>,
}

/// A radio as it was, to go back to ([`Radio::rewind`]): all of it but its history of steps,
/// of which only the length is kept, since that history is the start of any later one. A run
/// that can be rewound keeps one before every step; whole copies would make what it keeps grow
/// with the square of the steps run.
#[derive(Debug, Clone)]
pub struct RadioCheckpoint {
    radio: Radio,
    history: usize,
}

impl Radio {
    /// The config's channels, or [`default_channels`] when it has none; noise seeded by `seed`.
    pub fn new(settings: &Settings, seed: u64) -> Radio {
        let channels = if settings.comms.channels.is_empty() {
            default_channels()
        } else {
            settings.comms.channels.iter().map(ChannelSpec::from_settings).collect()
        };
        Radio::with_channels(channels, seed)
    }

    pub fn with_channels(channels: Vec<ChannelSpec>, seed: u64) -> Radio {
        Radio {
            listeners: vec![Vec::new(); channels.len()],
            channels,
            positions: BTreeMap::new(),
            budget: Budget::default(),
            used: BTreeMap::new(),
            queue: Vec::new(),
            // Apart from any world seeded with the same number.
            rng: SplitMix64::new(seed ^ 0x5241_4449_4f00_0000),
            step: RadioStats::default(),
            total: RadioStats::default(),
            history: Vec::new(),
        }
    }

    pub fn channels(&self) -> &[ChannelSpec] {
        &self.channels
    }

    /// The first radio (not voice) channel.
    pub fn first_radio_channel(&self) -> Option<usize> {
        self.channels.iter().position(|c| matches!(c.kind, ChannelKind::Radio { .. }))
    }

    /// The same noise on every channel's input, none on its output: `drop` of the messages are
    /// lost and `corrupt` of the rest corrupted.
    pub fn set_noise(&mut self, noise: Noise) {
        for c in &mut self.channels {
            c.input = noise;
            c.output = Noise::NONE;
        }
    }

    pub fn budget(&self) -> Budget {
        self.budget
    }

    pub fn set_budget(&mut self, budget: Budget) {
        self.budget = budget;
    }

    /// `who` hears `channel` from now on.
    pub fn subscribe(&mut self, who: u32, channel: usize) -> Result<(), SendError> {
        let list = self.listeners.get_mut(channel).ok_or(SendError::NoChannel(channel))?;
        if let Err(at) = list.binary_search(&who) {
            list.insert(at, who);
        }
        Ok(())
    }

    /// Where `who` stands, for voice channels.
    pub fn place(&mut self, who: u32, at: Point) {
        self.positions.insert(who, at);
    }

    /// Bytes `from` may still send on `channel` this step (for voice, the size of a message if
    /// one more may be said, else 0).
    pub fn room(&self, from: u32, channel: usize) -> usize {
        let Some(c) = self.channels.get(channel) else { return 0 };
        match c.kind {
            ChannelKind::Radio { bandwidth } => {
                let key = self.budget_key(channel, from);
                (bandwidth as usize).saturating_sub(self.used.get(&key).map_or(0, |u| u.0))
            }
            ChannelKind::Voice { message_size, messages_max, .. } => {
                if self.used.get(&(channel, from)).map_or(0, |u| u.1) < messages_max {
                    message_size as usize
                } else {
                    0
                }
            }
        }
    }

    fn budget_key(&self, channel: usize, from: u32) -> (usize, u32) {
        match self.budget {
            Budget::PerSender => (channel, from),
            Budget::PerChannel => (channel, u32::MAX),
        }
    }

    /// Puts a message on a channel for this step; gives the frame's size in bytes.
    pub fn send(&mut self, from: u32, channel: usize, message: &Message) -> Result<usize, SendError> {
        let c = self.channels.get(channel).ok_or(SendError::NoChannel(channel))?;
        let bytes = frame(message);
        let size = bytes.len();
        let key = match c.kind {
            ChannelKind::Radio { .. } => {
                let left = self.room(from, channel);
                if size > left {
                    self.step.over_bandwidth += 1;
                    return Err(SendError::OverBandwidth { size, left });
                }
                self.budget_key(channel, from)
            }
            ChannelKind::Voice { message_size, messages_max, .. } => {
                if !self.positions.contains_key(&from) {
                    return Err(SendError::Unplaced);
                }
                if size > message_size as usize {
                    self.step.over_bandwidth += 1;
                    return Err(SendError::Oversize { size, max: message_size as usize });
                }
                if self.used.get(&(channel, from)).map_or(0, |u| u.1) >= messages_max {
                    self.step.over_bandwidth += 1;
                    return Err(SendError::TooMany { max: messages_max });
                }
                (channel, from)
            }
        };
        let u = self.used.entry(key).or_default();
        u.0 += size;
        u.1 += 1;
        self.step.sent += 1;
        self.step.bytes_sent += size as u64;
        self.queue.push(Frame { channel, from, bytes });
        Ok(size)
    }

    /// Ends step `step`: every message sent since the last delivery reaches its listeners or
    /// not, in the order sent and, per message, of the listeners' ids. Resets the bandwidth.
    pub fn deliver(&mut self, step: u32) -> Vec<Delivered> {
        let mut out = Vec::new();
        for f in std::mem::take(&mut self.queue) {
            let c = &self.channels[f.channel];
            let listeners: Vec<u32> = match c.kind {
                ChannelKind::Radio { .. } => {
                    self.listeners[f.channel].iter().copied().filter(|&l| l != f.from).collect()
                }
                ChannelKind::Voice { range, .. } => {
                    let at = self.positions.get(&f.from).copied().unwrap_or_default();
                    self.listeners[f.channel]
                        .iter()
                        .copied()
                        .filter(|&l| l != f.from)
                        .filter(|l| {
                            self.positions.get(l).is_some_and(|&p| super::city::distance(at, p) <= f64::from(range))
                        })
                        .collect()
                }
            };
            let n = listeners.len() as u64;
            self.step.copies += n;
            // One draw from the radio's stream per frame; the frame's own draws come from it,
            // a fixed number per stage, so one frame's outcome never shifts another's.
            let mut draws = SplitMix64::new(self.rng.next_u64());
            let (lost, damaged, flips) =
                (draws.unit() < c.input.drop, draws.unit() < c.input.corrupt, draws.next_u64());
            if lost {
                self.step.dropped += n;
                continue;
            }
            let mut sent = std::borrow::Cow::Borrowed(&f.bytes);
            if damaged {
                flip_bits(sent.to_mut(), flips);
            }
            for to in listeners {
                let (lost, damaged, flips) =
                    (draws.unit() < c.output.drop, draws.unit() < c.output.corrupt, draws.next_u64());
                if lost {
                    self.step.dropped += 1;
                    continue;
                }
                let mut got = std::borrow::Cow::Borrowed(&*sent);
                if damaged {
                    flip_bits(got.to_mut(), flips);
                }
                match unframe(&got) {
                    Ok(message) => {
                        self.step.delivered += 1;
                        self.step.bytes_delivered += got.len() as u64;
                        if **got != f.bytes {
                            self.step.undetected += 1;
                        }
                        out.push(Delivered { step, channel: f.channel, from: f.from, to, message });
                    }
                    Err(_) => self.step.corrupted += 1,
                }
            }
        }
        self.used.clear();
        let done = std::mem::take(&mut self.step);
        self.total.add(&done);
        self.history.push((step, done));
        out
    }

    /// Everything so far.
    pub fn total(&self) -> &RadioStats {
        &self.total
    }

    /// The last delivered step's figures (zero before the first).
    pub fn last_step(&self) -> RadioStats {
        self.history.last().map(|h| h.1).unwrap_or_default()
    }

    /// Each delivered step's figures, in order.
    pub fn history(&self) -> &[(u32, RadioStats)] {
        &self.history
    }

    /// This radio as it is now, to go back to.
    pub fn checkpoint(&self) -> RadioCheckpoint {
        let radio = Radio {
            channels: self.channels.clone(),
            listeners: self.listeners.clone(),
            positions: self.positions.clone(),
            budget: self.budget,
            used: self.used.clone(),
            queue: self.queue.clone(),
            rng: self.rng.clone(),
            step: self.step,
            total: self.total,
            history: Vec::new(),
        };
        RadioCheckpoint { radio, history: self.history.len() }
    }

    /// Goes back to a checkpoint of this radio: everything as it was then, the history cut back
    /// to then.
    pub fn rewind(&mut self, to: RadioCheckpoint) {
        let mut history = std::mem::take(&mut self.history);
        history.truncate(to.history);
        *self = to.radio;
        self.history = history;
    }
}

/// Flips 1 to 8 distinct bits of a non-empty frame, chosen by `seed`.
fn flip_bits(bytes: &mut [u8], seed: u64) {
    let bits = bytes.len() as u64 * 8;
    if bits == 0 {
        return;
    }
    let mut r = SplitMix64::new(seed);
    let count = (1 + r.below(8)).min(bits);
    let mut chosen: Vec<u64> = Vec::with_capacity(count as usize);
    while (chosen.len() as u64) < count {
        let b = r.below(bits);
        if !chosen.contains(&b) {
            chosen.push(b);
        }
    }
    for b in chosen {
        bytes[(b / 8) as usize] ^= 1 << (b % 8);
    }
}

// ---------------------------------------------------------------------------------------------
// CRC-32

/// CRC-32 (IEEE 802.3, as zlib's `crc32`): `crc32(b"123456789") == 0xCBF43926`, from the
/// `crc32fast` crate, which the journal of the runtime uses too.
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// A message's frame: its encoding, then the CRC-32 of the encoding, little-endian.
pub fn frame(message: &Message) -> Vec<u8> {
    let mut bytes = encode(message);
    let crc = crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

/// The message of a frame, if its checksum holds and its bytes decode.
pub fn unframe(bytes: &[u8]) -> Result<Message, DecodeError> {
    if bytes.len() < 4 {
        return Err(DecodeError::Short);
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    if crc32(body).to_le_bytes() != tail {
        return Err(DecodeError::Checksum);
    }
    decode(body)
}

// ---------------------------------------------------------------------------------------------
// The encoding
//
// Unsigned integers are LEB128 varints (7 bits a byte, low first, high bit = more), signed ones
// zigzag-mapped first; optional values and human kinds share a flag byte; lists are a count and
// their elements. A message starts with a tag: 0 report, 1 raw bytes.
//
//   report   = time from own? buildings roads humans calls
//   own?     = 0 | flags(kind, carrying?) id area hp damage buriedness stamina water [carrying]
//   building = area fieryness(byte) temperature brokenness(byte)
//   road     = area count blockade*        blockade = id repair_cost zigzag(x) zigzag(y)
//   human    = id flags(kind, carried_by?) area [carried_by] hp damage buriedness
//   call     = civilian

/// Why bytes are not a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("the frame is shorter than its checksum")]
    Short,
    #[error("the checksum does not match")]
    Checksum,
    #[error("the bytes end inside a value")]
    Truncated,
    #[error("a number is longer than 32 bits")]
    Overflow,
    #[error("a value is out of its range")]
    Invalid,
    #[error("bytes are left after the message")]
    Trailing,
}

/// A message's encoding (without checksum).
pub fn encode(message: &Message) -> Vec<u8> {
    let mut w = Vec::with_capacity(64);
    match message {
        Message::Report(o) => {
            w.push(0);
            put_observation(&mut w, o);
        }
        Message::Raw(bytes) => {
            w.push(1);
            put_len(&mut w, bytes.len());
            w.extend_from_slice(bytes);
        }
    }
    w
}

/// The size of a message's frame, bytes.
pub fn frame_len(message: &Message) -> usize {
    encode(message).len() + 4
}

/// An observation cut down to fit a frame of `room` bytes, and how many entries were left out.
/// The observer's own state always stays (if even it does not fit, the result is refused when
/// sent); then, as room allows, in this order: help calls, civilians (buried first), other
/// humans, burning buildings, roads with debris, other buildings, clear roads.
pub fn fit(obs: &Observation, room: usize) -> (Observation, usize) {
    if report_frame_len(obs) <= room {
        return (obs.clone(), 0);
    }
    let mut out = Observation { own: obs.own, ..Observation::empty(obs.time, obs.from) };
    // Each list's count may grow from one byte to three (below 2²¹ entries).
    let mut size = report_frame_len(&out) + 4 * 2;
    let mut left_out = 0;
    let mut scratch = Vec::new();
    let mut take = |scratch: &mut Vec<u8>, size: &mut usize| {
        if *size + scratch.len() <= room {
            *size += scratch.len();
            scratch.clear();
            true
        } else {
            left_out += 1;
            scratch.clear();
            false
        }
    };
    for c in &obs.calls {
        put_call(&mut scratch, c);
        if take(&mut scratch, &mut size) {
            out.calls.push(*c);
        }
    }
    let mut humans: Vec<&SeenHuman> = obs.humans.iter().collect();
    humans.sort_by_key(|h| (h.kind != HumanKind::Civilian, h.buriedness == 0, h.id));
    for h in humans {
        put_human(&mut scratch, h);
        if take(&mut scratch, &mut size) {
            out.humans.push(*h);
        }
    }
    let burning = |b: &&SeenBuilding| fieryness::on_fire(b.fieryness);
    for b in obs.buildings.iter().filter(burning) {
        put_building(&mut scratch, b);
        if take(&mut scratch, &mut size) {
            out.buildings.push(*b);
        }
    }
    for r in obs.roads.iter().filter(|r| !r.blockades.is_empty()) {
        put_road(&mut scratch, r);
        if take(&mut scratch, &mut size) {
            out.roads.push(r.clone());
        }
    }
    for b in obs.buildings.iter().filter(|b| !burning(b)) {
        put_building(&mut scratch, b);
        if take(&mut scratch, &mut size) {
            out.buildings.push(*b);
        }
    }
    for r in obs.roads.iter().filter(|r| r.blockades.is_empty()) {
        put_road(&mut scratch, r);
        if take(&mut scratch, &mut size) {
            out.roads.push(r.clone());
        }
    }
    out.humans.sort_unstable_by_key(|h| h.id);
    out.buildings.sort_unstable_by_key(|b| b.area);
    out.roads.sort_unstable_by_key(|r| r.area);
    (out, left_out)
}

/// The size of the frame of a report of `obs`, bytes (without copying it into a message).
pub fn report_frame_len(obs: &Observation) -> usize {
    let mut w = Vec::with_capacity(64);
    put_observation(&mut w, obs);
    1 + w.len() + 4
}

/// The message of an encoding (without checksum). Never panics; fails on any bytes that are not
/// exactly one message.
pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
    let mut r = Reader { bytes, at: 0 };
    let message = match r.byte()? {
        0 => Message::Report(r.observation()?),
        1 => {
            let n = r.len(1)?;
            Message::Raw(r.take(n)?.to_vec())
        }
        _ => return Err(DecodeError::Invalid),
    };
    if r.at != bytes.len() {
        return Err(DecodeError::Trailing);
    }
    Ok(message)
}

fn put_u32(w: &mut Vec<u8>, mut v: u32) {
    while v >= 0x80 {
        w.push((v as u8) | 0x80);
        v >>= 7;
    }
    w.push(v as u8);
}

fn put_len(w: &mut Vec<u8>, n: usize) {
    put_u32(w, u32::try_from(n).unwrap_or(u32::MAX));
}

fn put_i32(w: &mut Vec<u8>, v: i32) {
    put_u32(w, ((v << 1) ^ (v >> 31)) as u32);
}

fn kind_code(k: HumanKind) -> u8 {
    match k {
        HumanKind::Civilian => 0,
        HumanKind::FireBrigade => 1,
        HumanKind::PoliceForce => 2,
        HumanKind::AmbulanceTeam => 3,
    }
}

const KINDS: [HumanKind; 4] =
    [HumanKind::Civilian, HumanKind::FireBrigade, HumanKind::PoliceForce, HumanKind::AmbulanceTeam];

/// A human kind in bits 0–1, `flag` in bit 2.
fn flags(kind: HumanKind, flag: bool) -> u8 {
    kind_code(kind) | (u8::from(flag) << 2)
}

fn put_observation(w: &mut Vec<u8>, o: &Observation) {
    put_u32(w, o.time);
    put_u32(w, o.from.0);
    match &o.own {
        None => w.push(0),
        Some(s) => put_own(w, s),
    }
    put_len(w, o.buildings.len());
    for b in &o.buildings {
        put_building(w, b);
    }
    put_len(w, o.roads.len());
    for r in &o.roads {
        put_road(w, r);
    }
    put_len(w, o.humans.len());
    for h in &o.humans {
        put_human(w, h);
    }
    put_len(w, o.calls.len());
    for c in &o.calls {
        put_u32(w, c.civilian);
    }
}

/// The own state; its first byte is never 0 (bit 3 marks presence), which stands for none.
fn put_own(w: &mut Vec<u8>, s: &OwnState) {
    w.push(flags(s.kind, s.carrying.is_some()) | 8);
    for v in [s.id, s.area.0, s.hp, s.damage, s.buriedness, s.stamina, s.water] {
        put_u32(w, v);
    }
    if let Some(c) = s.carrying {
        put_u32(w, c);
    }
}

pub(crate) fn put_building(w: &mut Vec<u8>, b: &SeenBuilding) {
    put_u32(w, b.area.0);
    w.push(b.fieryness);
    put_u32(w, b.temperature);
    w.push(b.brokenness);
}

pub(crate) fn put_road(w: &mut Vec<u8>, r: &SeenRoad) {
    put_u32(w, r.area.0);
    put_len(w, r.blockades.len());
    for b in &r.blockades {
        put_u32(w, b.id);
        put_u32(w, b.repair_cost);
        put_i32(w, b.x);
        put_i32(w, b.y);
    }
}

pub(crate) fn put_human(w: &mut Vec<u8>, h: &SeenHuman) {
    put_u32(w, h.id);
    w.push(flags(h.kind, h.carried_by.is_some()));
    put_u32(w, h.area.0);
    if let Some(c) = h.carried_by {
        put_u32(w, c);
    }
    put_u32(w, h.hp);
    put_u32(w, h.damage);
    put_u32(w, h.buriedness);
}

pub(crate) fn put_call(w: &mut Vec<u8>, c: &HelpCall) {
    put_u32(w, c.civilian);
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn byte(&mut self) -> Result<u8, DecodeError> {
        let b = *self.bytes.get(self.at).ok_or(DecodeError::Truncated)?;
        self.at += 1;
        Ok(b)
    }

    fn take(&mut self, n: usize) -> Result<&[u8], DecodeError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or(DecodeError::Truncated)?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, DecodeError> {
        let mut v = 0u32;
        for i in 0..5 {
            let b = self.byte()?;
            if i == 4 && b > 0x0F {
                return Err(DecodeError::Overflow);
            }
            v |= u32::from(b & 0x7F) << (7 * i);
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(DecodeError::Overflow)
    }

    fn i32(&mut self) -> Result<i32, DecodeError> {
        let z = self.u32()?;
        Ok(((z >> 1) as i32) ^ -((z & 1) as i32))
    }

    /// A count of elements at least `min_size` bytes each: more than the bytes left can hold is
    /// an error, so no allocation exceeds the input.
    fn len(&mut self, min_size: usize) -> Result<usize, DecodeError> {
        let n = self.u32()? as usize;
        if n.saturating_mul(min_size) > self.bytes.len() - self.at {
            return Err(DecodeError::Truncated);
        }
        Ok(n)
    }

    fn flags(&mut self, extra: u8) -> Result<(HumanKind, bool), DecodeError> {
        let f = self.byte()?;
        if f & !(7 | extra) != 0 {
            return Err(DecodeError::Invalid);
        }
        Ok((KINDS[usize::from(f & 3)], f & 4 != 0))
    }

    fn observation(&mut self) -> Result<Observation, DecodeError> {
        let time = self.u32()?;
        let from = AreaIdx(self.u32()?);
        let own = match self.bytes.get(self.at) {
            Some(0) => {
                self.at += 1;
                None
            }
            _ => Some(self.own()?),
        };
        let n = self.len(4)?;
        let mut buildings = Vec::with_capacity(n);
        for _ in 0..n {
            let area = AreaIdx(self.u32()?);
            let fieryness = self.byte()?;
            let temperature = self.u32()?;
            let brokenness = self.byte()?;
            if fieryness > 8 || brokenness > 100 {
                return Err(DecodeError::Invalid);
            }
            buildings.push(SeenBuilding { area, fieryness, temperature, brokenness });
        }
        let n = self.len(2)?;
        let mut roads = Vec::with_capacity(n);
        for _ in 0..n {
            let area = AreaIdx(self.u32()?);
            let k = self.len(4)?;
            let mut blockades = Vec::with_capacity(k);
            for _ in 0..k {
                let (id, repair_cost) = (self.u32()?, self.u32()?);
                let (x, y) = (self.i32()?, self.i32()?);
                blockades.push(SeenBlockade { id, repair_cost, x, y });
            }
            roads.push(SeenRoad { area, blockades });
        }
        let n = self.len(6)?;
        let mut humans = Vec::with_capacity(n);
        for _ in 0..n {
            let id = self.u32()?;
            let (kind, carried) = self.flags(0)?;
            let area = AreaIdx(self.u32()?);
            let carried_by = if carried { Some(self.u32()?) } else { None };
            let (hp, damage, buriedness) = (self.u32()?, self.u32()?, self.u32()?);
            humans.push(SeenHuman { id, kind, area, carried_by, hp, damage, buriedness });
        }
        let n = self.len(1)?;
        let mut calls = Vec::with_capacity(n);
        for _ in 0..n {
            calls.push(HelpCall { civilian: self.u32()? });
        }
        Ok(Observation { time, from, own, buildings, roads, humans, calls })
    }

    fn own(&mut self) -> Result<OwnState, DecodeError> {
        if self.bytes.get(self.at).is_some_and(|f| f & 8 == 0) {
            return Err(DecodeError::Invalid);
        }
        let (kind, carrying) = self.flags(8)?;
        let mut v = [0u32; 7];
        for x in &mut v {
            *x = self.u32()?;
        }
        let [id, area, hp, damage, buriedness, stamina, water] = v;
        let carrying = if carrying { Some(self.u32()?) } else { None };
        Ok(OwnState { id, kind, area: AreaIdx(area), hp, damage, buriedness, stamina, water, carrying })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn varints() {
        for v in [0, 1, 127, 128, 300, 16_383, 16_384, u32::MAX] {
            let mut w = Vec::new();
            put_u32(&mut w, v);
            assert_eq!(Reader { bytes: &w, at: 0 }.u32(), Ok(v));
        }
        for v in [0, 1, -1, 63, -64, i32::MAX, i32::MIN] {
            let mut w = Vec::new();
            put_i32(&mut w, v);
            assert_eq!(Reader { bytes: &w, at: 0 }.i32(), Ok(v));
        }
        assert_eq!(Reader { bytes: &[0xFF, 0xFF, 0xFF, 0xFF, 0x1F], at: 0 }.u32(), Err(DecodeError::Overflow));
        assert_eq!(Reader { bytes: &[0x80], at: 0 }.u32(), Err(DecodeError::Truncated));
    }

    #[test]
    fn a_checkpoint_keeps_no_history_and_rewinds_to_the_radio_as_it_was() {
        let mut radio = Radio::with_channels(default_channels(), 7);
        for id in [1, 2, 3] {
            radio.place(id, Point { x: id as i32 * 1000, y: 0 });
            radio.subscribe(id, 1).unwrap();
        }
        let mut kept = None;
        for step in 1..=30 {
            if step == 10 {
                kept = Some((radio.checkpoint(), radio.clone()));
            }
            for from in [1, 2] {
                let _ = radio.send(from, 1, &Message::Raw(vec![step as u8; 10]));
            }
            radio.deliver(step);
        }
        let (checkpoint, then) = kept.unwrap();
        assert!(checkpoint.radio.history.is_empty() && checkpoint.history == 9);
        radio.rewind(checkpoint);
        assert_eq!(format!("{radio:?}"), format!("{then:?}"));
    }

    #[test]
    fn flips_change_the_frame() {
        let original = frame(&Message::Raw(vec![7; 20]));
        for seed in 0..500 {
            let mut b = original.clone();
            flip_bits(&mut b, seed);
            assert_ne!(b, original);
            assert!(unframe(&b).is_err(), "seed {seed}");
        }
    }
}
