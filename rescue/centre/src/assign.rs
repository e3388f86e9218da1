//! Assignment: which agent takes which waiting goal. Every agent that may take a goal gets the
//! nearest waiting goal of the best rank it can do, nearest along the paths known passable;
//! pairs are taken greedily by (rank, path length), so the best goals go first and each to its
//! nearest agent.
//!
//! For each kind of agent and each rank, the pairs of (goal, agent) to weigh come from
//! searches along the known-passable roads, from whichever side has fewer that reach the other
//! at all: from each goal to its nearest agents when those goals are fewer, else from each
//! agent to its nearest goals. Who can
//! reach what is counted by component first ([`route::Reach`]), so that a search stops at its
//! last candidate instead of exploring the city, and none starts when nothing is within reach.

use crate::goal::GoalKind;
use framescript_runtime::goals::GoalId;
use rayon::prelude::*;
use rescue_world::map::AreaIdx;
use rescue_world::sim::world::HumanKind;
use rescue_world::sim::{route, City};
use std::collections::{HashMap, HashSet};

/// Candidate goals weighed per agent and rank when assigning.
const CANDIDATES: usize = 4;
/// The kinds of agents, as the assignment counts them.
pub(crate) const AGENT_KINDS: [HumanKind; 3] =
    [HumanKind::AmbulanceTeam, HumanKind::PoliceForce, HumanKind::FireBrigade];
/// Ranks of the goal order: one for each class of goal.
pub(crate) const RANKS: usize = crate::order::RANKS;
/// Rounds of one assignment: an agent whose candidates all went to nearer agents looks again.
const ROUNDS: usize = 3;

/// A goal waiting for an agent, as assignment weighs it.
pub(crate) struct WaitingGoal {
    pub id: GoalId,
    pub kind: GoalKind,
    /// Its rank in the goal order.
    pub rank: usize,
    /// Where an agent goes for it, if the centre knows.
    pub area: Option<AreaIdx>,
}

/// A goal given to an agent, `length` away along the known-passable roads.
pub(crate) struct Choice {
    pub agent: u32,
    pub kind: HumanKind,
    pub goal: GoalId,
    pub length: u64,
}

/// A pair weighed: taken in this order, best rank first, then the shortest path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Pair {
    rank: usize,
    length: u64,
    goal: GoalId,
    agent: u32,
    /// The goal's index among the waiting goals.
    waiting: usize,
}

/// Which searches: for agents of one kind (an index of [`AGENT_KINDS`]) and goals of one
/// rank, from the goals' areas or from the agents'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct SearchKey {
    class: usize,
    rank: usize,
    from_goals: bool,
}

/// Per kind of agent, the best rank among the waiting goals it could do ([`RANKS`]: none).
pub(crate) fn best_rank_for(waiting: &[WaitingGoal]) -> [usize; AGENT_KINDS.len()] {
    let mut best_for = [RANKS; AGENT_KINDS.len()];
    for g in waiting {
        for (class, &kind) in AGENT_KINDS.iter().enumerate() {
            if g.kind.can_be_done_by(kind) {
                best_for[class] = best_for[class].min(g.rank);
            }
        }
    }
    best_for
}

/// The goals `agents` take of `waiting`, in the order they are taken (see the module docs).
pub(crate) fn choose(
    city: &City,
    roads: route::KnownRoads,
    waiting: &[WaitingGoal],
    mut agents: Vec<Candidate>,
) -> Vec<Choice> {
    let by_area = by_area(city, waiting);
    let mut taken = vec![false; waiting.len()];
    let mut busy: HashSet<u32> = HashSet::new();
    let mut searches = Searches::default();
    let mut chosen = Vec::new();
    // The first round looks for as many candidates as it weighs; a later one for enough to
    // serve the rounds after it too, which then search again only when those went as well.
    for round in 0..ROUNDS {
        let looked_for = if round == 0 { CANDIDATES } else { CANDIDATES * (ROUNDS - round) };
        let areas = open_areas(&by_area, waiting, &taken);
        let round = Round { city, roads, waiting, by_area: &by_area, taken: &taken, busy: &busy };
        let mut pairs = round.weigh(&areas, &agents, &mut searches, looked_for);
        if pairs.is_empty() {
            break;
        }
        pairs.sort_unstable();
        let mut starved: HashSet<u32> = pairs.iter().map(|p| p.agent).collect();
        for pair in pairs {
            if taken[pair.waiting] || busy.contains(&pair.agent) {
                continue;
            }
            starved.remove(&pair.agent);
            taken[pair.waiting] = true;
            busy.insert(pair.agent);
            let class = agents.iter().find(|a| a.id == pair.agent).map_or(0, |a| a.class);
            chosen.push(Choice { agent: pair.agent, kind: AGENT_KINDS[class], goal: pair.goal, length: pair.length });
        }
        // Another round only for agents whose every candidate went to a nearer agent.
        starved.retain(|a| !busy.contains(a));
        if starved.is_empty() {
            break;
        }
        agents.retain(|a| starved.contains(&a.id));
    }
    chosen
}

/// The waiting goals by area, in the order their areas first come, as indices of `waiting`.
fn by_area(city: &City, waiting: &[WaitingGoal]) -> Vec<(AreaIdx, Vec<usize>)> {
    let mut by_area: Vec<(AreaIdx, Vec<usize>)> = Vec::new();
    // `index[area]` indexes `by_area`.
    let mut index = vec![u32::MAX; city.map.areas().len()];
    for (w, goal) in waiting.iter().enumerate() {
        if let Some(area) = goal.area {
            let slot = &mut index[area.index()];
            if *slot == u32::MAX {
                *slot = by_area.len() as u32;
                by_area.push((area, Vec::new()));
            }
            by_area[*slot as usize].1.push(w);
        }
    }
    by_area
}

/// Per kind of agent and rank, the areas (indices of `by_area`) holding goals not yet taken
/// that agents of the kind could do.
fn open_areas(by_area: &[(AreaIdx, Vec<usize>)], waiting: &[WaitingGoal], taken: &[bool]) -> Vec<Vec<Vec<usize>>> {
    let mut areas: Vec<Vec<Vec<usize>>> = vec![vec![Vec::new(); RANKS]; AGENT_KINDS.len()];
    for (i, (_, goals)) in by_area.iter().enumerate() {
        for &w in goals.iter().filter(|&&w| !taken[w]) {
            for (class, &kind) in AGENT_KINDS.iter().enumerate() {
                let list = &mut areas[class][waiting[w].rank.min(RANKS - 1)];
                if waiting[w].kind.can_be_done_by(kind) && list.last() != Some(&i) {
                    list.push(i);
                }
            }
        }
    }
    areas
}

/// What one round of an assignment weighs its pairs against.
struct Round<'a> {
    city: &'a City,
    roads: route::KnownRoads<'a>,
    waiting: &'a [WaitingGoal],
    by_area: &'a [(AreaIdx, Vec<usize>)],
    taken: &'a [bool],
    busy: &'a HashSet<u32>,
}

impl Round<'_> {
    /// The pairs of this round: for each kind of agent and rank, the free agents of the kind
    /// and the goals of the rank near them.
    fn weigh(
        &self,
        areas: &[Vec<Vec<usize>>],
        agents: &[Candidate],
        searches: &mut Searches,
        looked_for: usize,
    ) -> Vec<Pair> {
        let mut pairs = Vec::new();
        for (class, &kind) in AGENT_KINDS.iter().enumerate() {
            for (rank, goal_areas) in areas[class].iter().enumerate() {
                let free: Vec<&Candidate> = agents
                    .iter()
                    .filter(|a| a.class == class && a.current > rank && !self.busy.contains(&a.id))
                    .collect();
                if goal_areas.is_empty() || free.is_empty() {
                    continue;
                }
                let goal_places: Vec<AreaIdx> = goal_areas.iter().map(|&i| self.by_area[i].0).collect();
                let agent_places: Vec<AreaIdx> = free.iter().map(|a| a.area).collect();
                let (city, roads) = (self.city, self.roads);
                // Searched from the side with fewer that reach the other at all: from many agents
                // to the few goals they reach, every search would cross the city to them.
                let reaching = |from: &[AreaIdx], to: &[AreaIdx]| reaching_count(roads.reach, from, to);
                let from_goals = reaching(&goal_places, &agent_places) <= reaching(&agent_places, &goal_places);
                let key = SearchKey { class, rank, from_goals };
                let found = if from_goals {
                    nearest_pairs(city, roads, &goal_places, &agent_places, searches, key, looked_for)
                } else {
                    nearest_pairs(city, roads, &agent_places, &goal_places, searches, key, looked_for)
                };
                for Near { from, to, length } in found {
                    let (g, a) = if from_goals { (from, to) } else { (to, from) };
                    let fits = |w: &&usize| {
                        let goal = &self.waiting[**w];
                        !self.taken[**w] && goal.rank == rank && goal.kind.can_be_done_by(kind)
                    };
                    for &w in self.by_area[goal_areas[g]].1.iter().filter(fits) {
                        pairs.push(Pair { rank, length, goal: self.waiting[w].id, agent: free[a].id, waiting: w });
                    }
                }
            }
        }
        pairs
    }
}

/// How many of `from` share a component of the known-passable roads with one of `to` (an
/// area in none, itself blocked, counts: a search from it still meets what it stands on).
fn reaching_count(reach: &route::Reach, from: &[AreaIdx], to: &[AreaIdx]) -> usize {
    let mut has = vec![false; reach.count()];
    for &a in to {
        for &c in reach.components(a) {
            has[c as usize] = true;
        }
    }
    from.iter()
        .filter(|&&a| {
            let components = reach.components(a);
            components.is_empty() || components.iter().any(|&c| has[c as usize])
        })
        .count()
}

/// An agent that may take a goal.
pub(crate) struct Candidate {
    pub id: u32,
    /// Its kind, as an index of [`AGENT_KINDS`].
    pub class: usize,
    pub area: AreaIdx,
    /// The rank of the goal it pursues ([`RANKS`] when free).
    pub current: usize,
}

/// The searches of one assignment, kept from one round to the next: by [`SearchKey`] and start,
/// the targets met, nearest first, and whether they are all
/// it reaches. A later round's targets are some of an earlier round's (goals get taken, agents
/// busy), and the order in which a search meets areas does not depend on which are targets,
/// so the nearest of the fewer targets are the first of those met that are still targets.
#[derive(Default)]
struct Searches {
    met: HashMap<(SearchKey, AreaIdx), Met>,
}

/// What one search met: targets nearest first, with their path lengths, and whether they are
/// all it reaches.
struct Met {
    targets: Vec<(AreaIdx, u64)>,
    all: bool,
}

/// One of `to` near one of `from`, by their indices, and the path's length between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Near {
    from: usize,
    to: usize,
    length: u64,
}

/// What a start of [`nearest_pairs`] wants: how many of its targets it reaches, and the
/// nearest of them read off an earlier round's search, if that search has them.
struct Want {
    within: usize,
    found: Option<Vec<(AreaIdx, u64)>>,
}

impl Want {
    /// Whether a new search must find them.
    fn searches(&self) -> bool {
        self.within > 0 && self.found.is_none()
    }
}

/// For each of `from`, its [`CANDIDATES`] nearest of `to` along the known-passable roads.
/// Several of `to` may stand in one area.
/// `key` names the searches in `searches`; a new
/// search looks for `looked_for` targets (at least [`CANDIDATES`]), so that later rounds can
/// read theirs off it. The new searches run in parallel, one per start area: each depends only
/// on its start, and their answers are read in the order of `from`, so the pairs are those of
/// one search after another.
fn nearest_pairs(
    city: &City,
    roads: route::KnownRoads,
    from: &[AreaIdx],
    to: &[AreaIdx],
    searches: &mut Searches,
    key: SearchKey,
    looked_for: usize,
) -> Vec<Near> {
    let route::KnownRoads { blocked, reach } = roads;
    // `to` by area, as lists threaded through `next` (no allocation per area): the search's
    // target test is then one array read.
    const END: u32 = u32::MAX;
    let mut head = vec![END; city.map.areas().len()];
    let mut next = vec![END; to.len()];
    let mut by_component = vec![0usize; reach.count()];
    for (j, &a) in to.iter().enumerate() {
        if head[a.index()] == END {
            for &c in reach.components(a) {
                by_component[c as usize] += 1;
            }
        }
        next[j] = head[a.index()];
        head[a.index()] = j as u32;
    }
    let is_target = |a: AreaIdx| head[a.index()] != END;
    let mut wants: Vec<Want> = Vec::with_capacity(from.len());
    for &start in from {
        // How many areas of `to` it reaches: the search stops at the last one it wants.
        let mut within: usize = reach.components(start).iter().map(|&c| by_component[c as usize]).sum();
        if is_target(start) && reach.components(start).is_empty() {
            within += 1;
        }
        let wanted = CANDIDATES.min(within);
        let earlier = searches.met.get(&(key, start)).filter(|_| within > 0).and_then(|met| {
            let still: Vec<(AreaIdx, u64)> =
                met.targets.iter().copied().filter(|&(a, _)| is_target(a)).take(wanted).collect();
            (still.len() == wanted || met.all).then_some(still)
        });
        wants.push(Want { within, found: earlier });
    }
    // The new searches, one per area, are independent of one another: run in parallel.
    let mut fresh: Vec<usize> = (0..from.len()).filter(|&i| wants[i].searches()).collect();
    fresh.sort_by_key(|&i| (from[i], i));
    fresh.dedup_by_key(|i| from[*i]);
    let looking_for = |i: usize| looked_for.max(CANDIDATES).min(wants[i].within);
    let searched: Vec<Vec<(AreaIdx, u64)>> =
        fresh.par_iter().map(|&i| route::nearest_k(city, blocked, from[i], looking_for(i), is_target)).collect();
    for (&i, targets) in fresh.iter().zip(searched) {
        // Fewer than looked for: it met every target it reaches.
        let all = targets.len() < looking_for(i);
        searches.met.insert((key, from[i]), Met { targets, all });
    }
    for (i, want) in wants.iter_mut().enumerate() {
        if want.searches() {
            let met = &searches.met[&(key, from[i])];
            want.found = Some(met.targets.iter().copied().take(CANDIDATES.min(want.within)).collect());
        }
    }
    let mut out = Vec::new();
    for (i, want) in wants.into_iter().enumerate() {
        for (area, length) in want.found.unwrap_or_default() {
            let mut j = head[area.index()];
            while j != END {
                out.push(Near { from: i, to: j as usize, length });
                j = next[j as usize];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rescue_world::sim::City;
    use splitmix::SplitMix64;

    /// A later round reads its candidates off the searches of earlier ones: they must be those
    /// a fresh search would find, for any targets taken in between.
    #[test]
    fn searches_kept_between_rounds_find_what_fresh_ones_would() {
        let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
        let generated = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
        let city = City::new(generated.map, generated.scenario, spec.settings(), rescue_world::sim::Params::default());
        let n = city.map.areas().len();
        let mut rng = SplitMix64::new(7);
        let mut pick =
            |count: usize| -> Vec<AreaIdx> { (0..count).map(|_| AreaIdx(rng.below(n as u64) as u32)).collect() };
        let blocked_areas = pick(n / 6);
        let mut blocked = vec![false; n];
        for a in blocked_areas {
            blocked[a.index()] = true;
        }
        let reach = route::Reach::new(&city, &blocked);
        let roads = route::KnownRoads { blocked: &blocked, reach: &reach };
        let (from, mut to) = (pick(30), pick(120));
        let mut kept = Searches::default();
        let key = SearchKey { class: 0, rank: 0, from_goals: false };
        let first = nearest_pairs(&city, roads, &from, &to, &mut kept, key, CANDIDATES);
        assert!(first.len() > 30, "the searches find candidates");
        for round in 1..4 {
            // Take the targets some of the pairs found, as nearer agents would.
            let found = nearest_pairs(&city, roads, &from, &to, &mut Searches::default(), key, CANDIDATES);
            let taken: HashSet<usize> = found.iter().step_by(2).map(|near| near.to).collect();
            to = to.iter().enumerate().filter(|(j, _)| !taken.contains(j)).map(|(_, &a)| a).collect();
            let fresh = nearest_pairs(&city, roads, &from, &to, &mut Searches::default(), key, CANDIDATES);
            let read = nearest_pairs(&city, roads, &from, &to, &mut kept, key, CANDIDATES * (4 - round));
            assert_eq!(read, fresh, "round {round}");
        }
    }
}
