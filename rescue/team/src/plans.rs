//! What goes over the radio between the team's agents: an agent's report (what it perceived,
//! in the world's radio encoding) and the centre's plans for its agents. Each message starts
//! with a tag byte; a plan's steps are packed as an action number and, per argument, a kind
//! byte and the entity id as a LEB128 varint (the plan's own agent, every step's first
//! argument, is one byte); with each run of moves sent as one ([`compact`]), a plan takes
//! about 23 bytes.

use rescue_centre::plan::PlanStep;
use rescue_world::sim::perception::Observation;
use rescue_world::sim::radio::{self, Message};

const REPORT: u8 = b'R';
const PLANS: u8 = b'P';

/// The plan an agent is to carry out for a goal; no steps: stop.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanFor {
    pub agent: u32,
    pub goal: u32,
    pub steps: Vec<PlanStep>,
}

/// A team message.
#[derive(Debug, Clone, PartialEq)]
pub enum TeamMessage {
    Report(Observation),
    Plans(Vec<PlanFor>),
}

/// Why bytes heard are no team message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TeamMessageError {
    #[error("an empty message")]
    Empty,
    #[error("an unknown tag {0:#04x}")]
    UnknownTag(u8),
    #[error("a report that does not decode: {0}")]
    Report(String),
    #[error("plans cut short")]
    Truncated,
    #[error("a plan step of unknown action {0}")]
    UnknownAction(u8),
    #[error("a plan step argument of unknown kind {0}")]
    UnknownKind(u8),
}

/// The rescue domain's actions, numbered.
const ACTIONS: [&str; 8] = ["move", "rescue", "load", "unload", "extinguish", "refill", "clear", "look"];
/// The prefixes of PDDL object names (`road255`, `ambulance1302`), numbered.
const KINDS: [&str; 6] = ["road", "building", "ambulance", "police", "brigade", "civilian"];
/// The kind byte that stands for the plan's own agent.
const OWN_AGENT: u8 = 0xff;

pub fn report(obs: &Observation) -> Vec<u8> {
    let mut out = vec![REPORT];
    out.extend(radio::frame(&Message::Report(obs.clone())));
    out
}

/// A plan as the radio carries it: each run of moves as one move from the run's start to its
/// end. The agent routes each move itself over the roads it knows and sends the whole path in
/// its `AK_MOVE`, so it needs only where a run ends; the radio carries five times the plans in
/// the same bytes.
pub fn compact(steps: &[PlanStep]) -> Vec<PlanStep> {
    let mut out: Vec<PlanStep> = Vec::with_capacity(steps.len());
    for s in steps {
        match out.last_mut() {
            Some(last) if last.name == "move" && s.name == "move" && s.args.len() == 3 && last.args.len() == 3 => {
                last.args[2] = s.args[2].clone();
            }
            _ => out.push(s.clone()),
        }
    }
    out
}

/// The bytes of plans, or `None` when a step names an action or object this encoding lacks.
pub fn plans(plans: &[PlanFor]) -> Option<Vec<u8>> {
    let mut out = vec![PLANS];
    put(&mut out, plans.len() as u64);
    for p in plans {
        put(&mut out, u64::from(p.agent));
        put(&mut out, u64::from(p.goal));
        put(&mut out, p.steps.len() as u64);
        let own = p.steps.first().and_then(|s| s.args.first());
        if let Some(own) = own {
            put_name(&mut out, own)?;
        }
        for s in &p.steps {
            out.push(ACTIONS.iter().position(|a| *a == s.name)? as u8);
            out.push(s.args.len() as u8);
            for a in &s.args {
                if Some(a) == own {
                    out.push(OWN_AGENT);
                } else {
                    put_name(&mut out, a)?;
                }
            }
        }
    }
    Some(out)
}

/// An object name as its kind's number and its entity id.
fn put_name(out: &mut Vec<u8>, name: &str) -> Option<()> {
    let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let kind = KINDS.iter().position(|k| *k == &name[..name.len() - digits.len()])?;
    out.push(kind as u8);
    put(out, digits.parse().ok()?);
    Some(())
}

pub fn decode(bytes: &[u8]) -> Result<TeamMessage, TeamMessageError> {
    let (&tag, rest) = bytes.split_first().ok_or(TeamMessageError::Empty)?;
    match tag {
        REPORT => match radio::unframe(rest) {
            Ok(Message::Report(obs)) => Ok(TeamMessage::Report(obs)),
            Ok(_) => Err(TeamMessageError::Report("not a report".into())),
            Err(e) => Err(TeamMessageError::Report(e.to_string())),
        },
        PLANS => {
            let mut r = Reader(rest);
            let n = r.int()?;
            let mut out = Vec::new();
            for _ in 0..n {
                let agent = r.int()? as u32;
                let goal = r.int()? as u32;
                let count = r.int()?;
                let mut steps: Vec<PlanStep> = Vec::new();
                let own = if count > 0 { Some(r.name()?) } else { None };
                for _ in 0..count {
                    let action = r.byte()?;
                    let name = ACTIONS.get(action as usize).ok_or(TeamMessageError::UnknownAction(action))?;
                    let arity = r.byte()?;
                    let mut args = Vec::with_capacity(arity as usize);
                    for _ in 0..arity {
                        let kind = r.byte()?;
                        if kind == OWN_AGENT {
                            args.push(own.clone().ok_or(TeamMessageError::UnknownKind(kind))?);
                        } else {
                            args.push(r.name_of_kind(kind)?);
                        }
                    }
                    steps.push(PlanStep { name: name.to_string(), args });
                }
                out.push(PlanFor { agent, goal, steps });
            }
            Ok(TeamMessage::Plans(out))
        }
        other => Err(TeamMessageError::UnknownTag(other)),
    }
}

fn put(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn name(&mut self) -> Result<String, TeamMessageError> {
        let kind = self.byte()?;
        self.name_of_kind(kind)
    }

    fn name_of_kind(&mut self, kind: u8) -> Result<String, TeamMessageError> {
        let prefix = KINDS.get(kind as usize).ok_or(TeamMessageError::UnknownKind(kind))?;
        Ok(format!("{prefix}{}", self.int()?))
    }

    fn byte(&mut self) -> Result<u8, TeamMessageError> {
        let (&b, rest) = self.0.split_first().ok_or(TeamMessageError::Truncated)?;
        self.0 = rest;
        Ok(b)
    }

    fn int(&mut self) -> Result<u64, TeamMessageError> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(TeamMessageError::Truncated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(text: &str) -> PlanStep {
        PlanStep::parse(text).unwrap()
    }

    #[test]
    fn a_run_of_moves_is_sent_as_one() {
        let plan = [
            step("(move police7 road1 road2)"),
            step("(move police7 road2 road3)"),
            step("(move police7 road3 road4)"),
            step("(clear police7 road5 road4)"),
            step("(move police7 road4 road5)"),
        ];
        let sent = compact(&plan);
        let text: Vec<String> = sent.iter().map(ToString::to_string).collect();
        assert_eq!(text, ["(move police7 road1 road4)", "(clear police7 road5 road4)", "(move police7 road4 road5)"]);
        assert_eq!(compact(&sent), sent);
    }

    #[test]
    fn plans_decode_to_themselves() {
        let plans = vec![
            PlanFor {
                agent: 2627,
                goal: 759,
                steps: vec![
                    step("(move ambulance2627 road2197 road1268)"),
                    step("(rescue ambulance2627 civilian2529 building329)"),
                    step("(load ambulance2627 civilian2529 building329)"),
                    step("(unload ambulance2627 civilian2529 building587)"),
                ],
            },
            PlanFor { agent: 5, goal: 1, steps: vec![] },
            PlanFor { agent: 7, goal: 2, steps: vec![step("(refill brigade7 building12)")] },
        ];
        let bytes = super::plans(&plans).unwrap();
        assert_eq!(decode(&bytes), Ok(TeamMessage::Plans(plans)));
        assert_eq!(decode(&bytes[..bytes.len() - 1]), Err(TeamMessageError::Truncated));
        assert_eq!(decode(&[]), Err(TeamMessageError::Empty));
        assert_eq!(decode(b"Zx"), Err(TeamMessageError::UnknownTag(b'Z')));
    }
}
