//! The expert's judgement of one human, building or road: an ordered policy, each line a
//! condition over the entity's facts and the goal it wants. The first line that holds decides;
//! its tests are the reasons given.

use crate::{Facts, Judgement, Test};

/// The frames the expert judges.
pub const FRAMES: [&str; 3] = ["human", "building", "road"];

/// What the expert wants for an entity of `frame` (`None` for a frame it does not judge).
pub fn judge(frame: &str, facts: &Facts) -> Option<Judgement> {
    Some(match frame {
        "human" => human(facts),
        "building" => building(facts),
        "road" => road(facts),
        _ => return None,
    })
}

fn want(wanted: &'static str, line: &'static str, because: Vec<Test>) -> Judgement {
    Judgement { wanted, because, line }
}

/// `slot == value` when the fact is known to be that.
fn is(facts: &Facts, slot: &str, value: &str) -> Option<Test> {
    (facts.get(slot) == Some(value)).then(|| Test::is(slot, value))
}

/// `slot == v` for the value the fact has, when it is one of `values`.
fn one_of(facts: &Facts, slot: &str, values: &[&str]) -> Option<Test> {
    facts.get(slot).filter(|v| values.contains(v)).map(|v| Test::is(slot, v))
}

/// `slot != value` when the fact is not that (an unknown fact is not it).
fn is_not(facts: &Facts, slot: &str, value: &str) -> Option<Test> {
    (facts.get(slot) != Some(value)).then(|| Test::is_not(slot, value))
}

/// The facts as they are, for the reasons of a default judgement.
fn as_they_are(facts: &Facts, slots: &[&str]) -> Vec<Test> {
    slots.iter().filter_map(|s| facts.get(s).map(|v| Test::is(s, v))).collect()
}

fn human(f: &Facts) -> Judgement {
    if let Some(dead) = is(f, "health", "dead") {
        return want("none", "the dead need no one", vec![dead]);
    }
    if let Some(buried) = is(f, "buriedness", "buried") {
        return want("unbury", "dig out the buried", vec![buried]);
    }
    let carry = [
        is(f, "type", "civilian"),
        is(f, "buriedness", "non_buried"),
        one_of(f, "health", &["critical", "injured"]),
        is_not(f, "place", "refuge"),
    ];
    if carry.iter().all(Option::is_some) {
        return want("carry", "carry the injured to a refuge", carry.into_iter().flatten().collect());
    }
    want("none", "nobody else needs an ambulance", as_they_are(f, &["type", "health", "place"]))
}

fn building(f: &Facts) -> Judgement {
    if let Some(fire) = one_of(f, "fieryness", &["heating", "burning", "inferno"]) {
        return want("douse", "put fires out, searched or not", vec![fire]);
    }
    if let Some(burnt_out) = is(f, "fieryness", "burnt_out") {
        return want("none", "no one lives in a burnt-out building", vec![burnt_out]);
    }
    if let Some(unsearched) = is(f, "scouted", "no") {
        return want("scout", "search what no one has searched", vec![unsearched]);
    }
    want("none", "nothing to do in a searched building not on fire", as_they_are(f, &["scouted", "fieryness"]))
}

fn road(f: &Facts) -> Judgement {
    if let Some(blocked) = is(f, "blocked", "yes") {
        for (slot, line) in [
            ("to_refuge", "keep the ways to refuges open"),
            ("requested", "clear where an agent asks for it"),
            ("has_civilians", "clear where civilians wait"),
        ] {
            if let Some(why) = is(f, slot, "yes") {
                return want("unblock", line, vec![why, blocked]);
            }
        }
    }
    want(
        "none",
        "leave other roads as they are",
        as_they_are(f, &["blocked", "to_refuge", "requested", "has_civilians"]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wanted(frame: &str, facts: &[(&str, &str)]) -> &'static str {
        judge(frame, &Facts::new(facts.iter().copied())).unwrap().wanted
    }

    #[test]
    fn humans() {
        let buried = [("type", "civilian"), ("buriedness", "buried"), ("health", "injured"), ("place", "building")];
        assert_eq!(wanted("human", &buried), "unbury");
        assert_eq!(wanted("human", &[("buriedness", "buried"), ("health", "dead")]), "none");
        let out = [("type", "civilian"), ("buriedness", "non_buried"), ("health", "critical"), ("place", "road")];
        assert_eq!(wanted("human", &out), "carry");
        let safe = [("type", "civilian"), ("buriedness", "non_buried"), ("health", "injured"), ("place", "refuge")];
        assert_eq!(wanted("human", &safe), "none");
        let agent = [("type", "agent"), ("buriedness", "non_buried"), ("health", "injured"), ("place", "road")];
        assert_eq!(wanted("human", &agent), "none");
        let well = [("type", "civilian"), ("buriedness", "non_buried"), ("health", "healthy"), ("place", "road")];
        assert_eq!(wanted("human", &well), "none");
    }

    #[test]
    fn buildings_on_fire_are_doused_before_they_are_searched() {
        assert_eq!(wanted("building", &[("scouted", "no"), ("fieryness", "burning")]), "douse");
        assert_eq!(wanted("building", &[("scouted", "no")]), "scout");
        assert_eq!(wanted("building", &[("scouted", "no"), ("fieryness", "burnt_out")]), "none");
        assert_eq!(wanted("building", &[("scouted", "yes"), ("fieryness", "extinguished")]), "none");
    }

    #[test]
    fn roads_and_the_reasons_given() {
        let j = judge("road", &Facts::new([("blocked", "yes"), ("requested", "yes"), ("to_refuge", "no")])).unwrap();
        assert_eq!(j.wanted, "unblock");
        assert_eq!(j.because, [Test::is("requested", "yes"), Test::is("blocked", "yes")]);
        assert_eq!(wanted("road", &[("blocked", "yes"), ("to_refuge", "yes")]), "unblock");
        assert_eq!(wanted("road", &[("blocked", "no"), ("to_refuge", "yes")]), "none");
        assert_eq!(wanted("road", &[("blocked", "yes"), ("to_refuge", "no"), ("requested", "no")]), "none");
        assert!(judge("vehicle", &Facts::default()).is_none());
    }
}
