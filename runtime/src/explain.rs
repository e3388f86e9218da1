//! Explanations of decided values (why is this building's goal `douse`?): the rules tried,
//! the last one evaluated, the rule that fired and its cornerstone case, as text and as JSON.

use framescript::interp::{Decision, Interpreter, QueryError, Source};
use framescript::kb::{Instance, KnowledgeBase, Value};
use serde::Serialize;
use std::fmt;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    pub instance: String,
    pub slot: String,
    pub args: Vec<Value>,
    pub value: Option<Value>,
    /// Where the value came from: stored, rule, default or missing.
    pub source: Source,
    /// Every rule whose condition was evaluated, in order.
    pub tried: Vec<Tried>,
    pub fired: Option<RuleRef>,
    pub cornerstone: Option<Cornerstone>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tried {
    pub number: usize,
    pub rule: String,
    pub held: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleRef {
    pub number: usize,
    pub rule: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cornerstone {
    pub name: String,
    /// `false` when no case of that name is stored: it stands for an empty case.
    pub stored: bool,
    #[serde(serialize_with = "as_map")]
    pub values: Vec<(String, Value)>,
}

/// Slot values as a JSON object, in their order.
pub fn as_map<S: serde::Serializer>(values: &[(String, Value)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(values.len()))?;
    for (k, v) in values {
        map.serialize_entry(k, v)?;
    }
    map.end()
}

/// Asks a slot of an instance and explains the answer.
pub fn explain(kb: &KnowledgeBase, this: &Instance, slot: &str, args: &[Value]) -> Result<Explanation, QueryError> {
    let decision = Interpreter::new(kb).query(this, slot, args)?;
    Ok(explanation(kb, this, slot, args, &decision))
}

/// Explains a decision already made.
pub fn explanation(kb: &KnowledgeBase, this: &Instance, slot: &str, args: &[Value], d: &Decision) -> Explanation {
    let rules = kb.instance_slot(this, slot).and_then(|(_, s)| s.rule.as_ref());
    let mut e = Explanation {
        instance: this.name.clone(),
        slot: slot.to_string(),
        args: args.to_vec(),
        value: d.value.clone(),
        source: d.source,
        tried: Vec::new(),
        fired: None,
        cornerstone: None,
    };
    if let (Some(trace), Some(rules)) = (&d.trace, rules) {
        let info = |i: usize| &rules.rules[i];
        e.tried = trace
            .tried
            .iter()
            .map(|s| Tried { number: info(s.rule).number, rule: info(s.rule).text.clone(), held: s.held })
            .collect();
        e.fired = trace.fired.map(|f| RuleRef { number: info(f).number, rule: info(f).text.clone() });
        e.cornerstone = trace.cornerstone.as_ref().map(|name| match kb.case(name) {
            Some(case) => Cornerstone { name: name.clone(), stored: true, values: case.values.clone() },
            None => Cornerstone { name: name.clone(), stored: false, values: Vec::new() },
        });
    }
    e
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.source {
            Source::Stored => return writeln!(f, "  stored in the instance"),
            _ if self.tried.is_empty() => {
                return match self.source {
                    Source::Default => writeln!(f, "  the slot's default"),
                    _ => writeln!(f, "  no stored value, no rule and no default"),
                };
            }
            _ => {}
        }
        writeln!(f, "  rules tried:")?;
        for t in &self.tried {
            writeln!(f, "    {:>3}. {}  [{}]", t.number, t.rule, t.held)?;
        }
        if let Some(last) = self.tried.last() {
            writeln!(f, "  last rule evaluated: {} ({})", last.number, last.held)?;
        }
        match &self.fired {
            Some(r) => writeln!(f, "  fired: rule {}: {}", r.number, r.rule)?,
            None => writeln!(f, "  fired: no rule")?,
        }
        match &self.cornerstone {
            Some(c) if c.stored => {
                let values: Vec<String> = c.values.iter().map(|(k, v)| format!("{k}: {v}")).collect();
                writeln!(f, "  cornerstone case: {} [{}]", c.name, values.join(", "))?;
            }
            Some(c) => writeln!(f, "  cornerstone case: {} (empty)", c.name)?,
            None => writeln!(f, "  cornerstone case: none")?,
        }
        if self.source == Source::Default {
            writeln!(f, "  no rule concluded, so the default applies")?;
        }
        Ok(())
    }
}
