//! The searches and heuristics on hand-built tasks: plans replay to a goal, A* is optimal
//! against a brute-force Dijkstra, the admissible heuristics do not overestimate, and the edge
//! cases (no goal, no operators, no time) end as they should.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::time::{Duration, Instant};

use pddl_planner::search::heuristic::{self, Heuristic};
use pddl_planner::search::successors::SuccessorGenerator;
use pddl_planner::search::{search, Algorithm, HeuristicKind, Options, Outcome, Prepared, SearchError, Searched};
use pddl_planner::task::{FactId, OpId, Operator, State, Task};
use proptest::prelude::*;

const ALL_HEURISTICS: [HeuristicKind; 5] =
    [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max, HeuristicKind::LmCut, HeuristicKind::Blind];
const ADMISSIBLE: [HeuristicKind; 3] = [HeuristicKind::Max, HeuristicKind::LmCut, HeuristicKind::Blind];

fn facts(ids: &[u32]) -> Vec<FactId> {
    let mut list: Vec<FactId> = ids.iter().map(|&f| FactId(f)).collect();
    list.sort();
    list.dedup();
    list
}

/// An operator from fact numbers, its lists sorted as a task keeps them.
fn op(name: &str, pre: &[u32], pre_false: &[u32], add: &[u32], del: &[u32], cost: u64) -> Operator {
    Operator {
        name: name.to_string(),
        pre: facts(pre),
        pre_false: facts(pre_false),
        add: facts(add),
        del: facts(del),
        cost,
    }
}

fn task(fact_count: usize, operators: Vec<Operator>, init: &[u32], goal: &[u32], goal_false: &[u32]) -> Task {
    Task {
        facts: (0..fact_count).map(|f| format!("(p{f})")).collect(),
        operators,
        init: facts(init),
        goal: facts(goal),
        goal_false: facts(goal_false),
    }
}

fn run(task: &Task, algorithm: Algorithm, heuristic: HeuristicKind) -> Searched {
    search(task, &Options { algorithm, heuristic, deadline: None, lookahead: false }).expect("the options are valid")
}

/// The plan's cost if it applies step by step from the initial state and ends in a goal state.
fn replay(task: &Task, plan: &[OpId]) -> Option<u64> {
    let mut state = task.initial_state();
    for &step in plan {
        if !task.applicable(&state, step) {
            return None;
        }
        state = task.apply(&state, step);
    }
    task.is_goal(&state).then(|| task.cost(plan))
}

/// The cost of a cheapest plan from `start`, by Dijkstra over all states, scanning every
/// operator in every state.
fn optimal_cost(task: &Task, start: &State) -> Option<u64> {
    let mut best: HashMap<State, u64> = HashMap::new();
    let mut open = BinaryHeap::new();
    best.insert(start.clone(), 0);
    open.push(Reverse((0u64, start.clone())));
    while let Some(Reverse((g, state))) = open.pop() {
        if g > best[&state] {
            continue;
        }
        if task.is_goal(&state) {
            return Some(g);
        }
        for i in 0..task.operators.len() {
            let op = OpId(i as u32);
            if task.applicable(&state, op) {
                let next = task.apply(&state, op);
                let g_next = g + task.operator(op).cost;
                if best.get(&next).is_none_or(|&known| g_next < known) {
                    best.insert(next.clone(), g_next);
                    open.push(Reverse((g_next, next)));
                }
            }
        }
    }
    None
}

/// The state of `fact_count` facts where the facts of `bits` hold.
fn state_of(fact_count: usize, bits: u32) -> State {
    let mut state = State::empty(fact_count);
    for f in 0..fact_count {
        if bits >> f & 1 == 1 {
            state.set(FactId(f as u32), true);
        }
    }
    state
}

/// Gripper, hand-grounded: a robot in room a or b, `balls` balls all starting in room a, two
/// grippers; the goal is every ball in room b.
fn gripper(balls: u32) -> Task {
    let rooms = ["a", "b"];
    let grippers = ["left", "right"];
    let mut names = Vec::new();
    let mut id = HashMap::new();
    let mut fact = |name: String| -> u32 {
        let next = names.len() as u32;
        *id.entry(name.clone()).or_insert_with(|| {
            names.push(name);
            next
        })
    };
    let robot_at: Vec<u32> = rooms.iter().map(|r| fact(format!("(at-robby {r})"))).collect();
    let free: Vec<u32> = grippers.iter().map(|g| fact(format!("(free {g})"))).collect();
    let ball_at: Vec<Vec<u32>> =
        (0..balls).map(|b| rooms.iter().map(|r| fact(format!("(at ball{b} {r})"))).collect()).collect();
    let carry: Vec<Vec<u32>> =
        (0..balls).map(|b| grippers.iter().map(|g| fact(format!("(carry ball{b} {g})"))).collect()).collect();
    let mut operators = Vec::new();
    for (from, to) in [(0, 1), (1, 0)] {
        let name = format!("(move {} {})", rooms[from], rooms[to]);
        operators.push(op(&name, &[robot_at[from]], &[], &[robot_at[to]], &[robot_at[from]], 1));
    }
    for b in 0..balls as usize {
        for (r, room) in rooms.iter().enumerate() {
            for (g, hand) in grippers.iter().enumerate() {
                let (at, holding) = (ball_at[b][r], carry[b][g]);
                let pick = format!("(pick ball{b} {room} {hand})");
                operators.push(op(&pick, &[at, robot_at[r], free[g]], &[], &[holding], &[at, free[g]], 1));
                let drop = format!("(drop ball{b} {room} {hand})");
                operators.push(op(&drop, &[holding, robot_at[r]], &[], &[at, free[g]], &[holding], 1));
            }
        }
    }
    let mut init = vec![robot_at[0], free[0], free[1]];
    init.extend(ball_at.iter().map(|at| at[0]));
    let goal: Vec<u32> = ball_at.iter().map(|at| at[1]).collect();
    Task { facts: names, operators, init: facts(&init), goal: facts(&goal), goal_false: Vec::new() }
}

#[test]
fn gripper_is_solved_optimally_by_astar_and_validly_by_gbfs() {
    let task = gripper(4);
    for kind in ADMISSIBLE {
        let Outcome::Plan(plan) = run(&task, Algorithm::Astar, kind).outcome else { panic!("A* {kind:?}: no plan") };
        assert_eq!(replay(&task, &plan), Some(11), "A* {kind:?}");
    }
    for kind in ALL_HEURISTICS {
        let Outcome::Plan(plan) = run(&task, Algorithm::Gbfs, kind).outcome else { panic!("GBFS {kind:?}: no plan") };
        assert!(replay(&task, &plan).is_some(), "GBFS {kind:?}");
    }
}

#[test]
fn lmcut_guides_astar_on_gripper_better_than_blind() {
    let task = gripper(4);
    let lmcut = run(&task, Algorithm::Astar, HeuristicKind::LmCut).stats;
    let blind = run(&task, Algorithm::Astar, HeuristicKind::Blind).stats;
    assert!(lmcut.expanded < blind.expanded, "lmcut {lmcut:?}, blind {blind:?}");
    let initial = gripper(4).initial_state();
    let h = heuristic::evaluate(&task, HeuristicKind::LmCut, &initial).expect("gripper is solvable");
    assert!(h > heuristic::evaluate(&task, HeuristicKind::Max, &initial).expect("gripper is solvable"));
    assert!(h <= 11);
}

#[test]
fn searches_are_deterministic() {
    let task = gripper(3);
    for algorithm in [Algorithm::Gbfs, Algorithm::Astar] {
        assert_eq!(run(&task, algorithm, HeuristicKind::LmCut), run(&task, algorithm, HeuristicKind::LmCut));
    }
    assert_eq!(run(&task, Algorithm::Gbfs, HeuristicKind::Ff), run(&task, Algorithm::Gbfs, HeuristicKind::Ff));
}

#[test]
fn a_deadline_already_past_runs_out_of_time() {
    let task = gripper(4);
    let now = Instant::now();
    let deadline = Some(now.checked_sub(Duration::from_secs(1)).unwrap_or(now));
    for (algorithm, heuristic) in [(Algorithm::Gbfs, HeuristicKind::Ff), (Algorithm::Astar, HeuristicKind::LmCut)] {
        let searched = search(&task, &Options { algorithm, heuristic, deadline, lookahead: false })
            .expect("the options are valid");
        assert_eq!(searched.outcome, Outcome::OutOfTime, "{algorithm:?}");
    }
}

#[test]
fn a_deadline_far_off_does_not_stop_a_search() {
    let task = gripper(2);
    let deadline = Some(Instant::now() + Duration::from_secs(3600));
    let options = Options { algorithm: Algorithm::Astar, heuristic: HeuristicKind::LmCut, deadline, lookahead: false };
    let searched = search(&task, &options).expect("the options are valid");
    assert!(matches!(searched.outcome, Outcome::Plan(_)));
}

#[test]
fn astar_refuses_inadmissible_heuristics() {
    let task = gripper(1);
    for heuristic in [HeuristicKind::Ff, HeuristicKind::Add] {
        let options = Options { algorithm: Algorithm::Astar, heuristic, deadline: None, lookahead: false };
        assert_eq!(search(&task, &options), Err(SearchError::InadmissibleHeuristic(heuristic)));
    }
}

#[test]
fn a_task_naming_a_missing_fact_is_an_error() {
    let task = task(2, vec![op("(o)", &[0], &[], &[5], &[], 1)], &[0], &[1], &[]);
    let options =
        Options { algorithm: Algorithm::Gbfs, heuristic: HeuristicKind::Ff, deadline: None, lookahead: false };
    assert_eq!(search(&task, &options), Err(SearchError::FactOutOfRange { fact: FactId(5), facts: 2 }));
}

/// Every search with every heuristic it accepts (and GBFS h_FF with a lookahead), and what it
/// found.
fn all_searches(task: &Task) -> Vec<(Algorithm, HeuristicKind, Searched)> {
    let gbfs = ALL_HEURISTICS.map(|kind| (Algorithm::Gbfs, kind));
    let astar = ADMISSIBLE.map(|kind| (Algorithm::Astar, kind));
    let mut all: Vec<_> =
        gbfs.into_iter().chain(astar).map(|(algorithm, kind)| (algorithm, kind, run(task, algorithm, kind))).collect();
    // GBFS with h_FF and a lookahead, which applies relaxed plans as they go.
    let options = Options { algorithm: Algorithm::Gbfs, heuristic: HeuristicKind::Ff, deadline: None, lookahead: true };
    all.push((Algorithm::Gbfs, HeuristicKind::Ff, search(task, &options).expect("the options are valid")));
    all
}

#[test]
fn unsolvable_tasks_are_found_unsolvable() {
    // The goal is out of reach even ignoring deletes: every heuristic sees a dead end.
    let unreachable = task(3, vec![op("(a)", &[0], &[], &[1], &[], 1)], &[0], &[2], &[]);
    // Reachable in the relaxation, which ignores negative preconditions, but not really: the
    // only way to p2 needs p0 false, and nothing deletes p0.
    let blocked = task(
        3,
        vec![
            op("(a)", &[0], &[], &[1], &[], 1),
            op("(b)", &[1], &[0], &[2], &[], 1),
            op("(c)", &[1], &[], &[], &[1], 0),
        ],
        &[0],
        &[2],
        &[],
    );
    // A goal fact that must be false but can only be made true.
    let goal_false = task(2, vec![op("(a)", &[], &[], &[0, 1], &[], 1)], &[1], &[], &[1]);
    let no_operators = task(2, vec![], &[0], &[1], &[]);
    for task in [unreachable, blocked, goal_false, no_operators] {
        for (algorithm, kind, searched) in all_searches(&task) {
            assert_eq!(searched.outcome, Outcome::Unsolvable, "{algorithm:?} {kind:?} on {:?}", task.operators);
        }
    }
}

#[test]
fn a_task_already_solved_gets_the_empty_plan() {
    let empty_goal = task(2, vec![op("(a)", &[0], &[], &[1], &[], 1)], &[0], &[], &[]);
    let init_is_goal = task(2, vec![op("(a)", &[0], &[], &[1], &[0], 1)], &[0], &[0], &[1]);
    let nothing = task(0, vec![], &[], &[], &[]);
    for task in [empty_goal, init_is_goal, nothing] {
        for (algorithm, kind, searched) in all_searches(&task) {
            assert_eq!(searched.outcome, Outcome::Plan(Vec::new()), "{algorithm:?} {kind:?}");
        }
    }
}

#[test]
fn zero_cost_cycles_do_not_trap_a_search() {
    // p0 and p1 toggle for free forever; the goal needs a costly step from p1.
    let task = task(
        3,
        vec![
            op("(to1)", &[0], &[], &[1], &[0], 0),
            op("(to0)", &[1], &[], &[0], &[1], 0),
            op("(finish)", &[1], &[], &[2], &[], 3),
            op("(expensive)", &[0], &[], &[2], &[], 5),
        ],
        &[0],
        &[2],
        &[],
    );
    for (algorithm, kind, searched) in all_searches(&task) {
        let Outcome::Plan(plan) = searched.outcome else { panic!("{algorithm:?} {kind:?}: no plan") };
        let cost = replay(&task, &plan).expect("the plan reaches the goal");
        if algorithm == Algorithm::Astar {
            assert_eq!(cost, 3, "{kind:?}");
        }
    }
}

#[test]
fn heuristic_values_on_a_shared_achiever() {
    // One operator of cost 2 gives both goal facts; another of cost 3 gives each.
    let task = task(
        3,
        vec![
            op("(both)", &[0], &[], &[1, 2], &[], 2),
            op("(one)", &[0], &[], &[1], &[], 3),
            op("(two)", &[0], &[], &[2], &[], 3),
        ],
        &[0],
        &[1, 2],
        &[],
    );
    let init = task.initial_state();
    let value = |kind| heuristic::evaluate(&task, kind, &init);
    assert_eq!(value(HeuristicKind::Add), Some(4));
    assert_eq!(value(HeuristicKind::Ff), Some(2));
    assert_eq!(value(HeuristicKind::Max), Some(2));
    assert_eq!(value(HeuristicKind::LmCut), Some(2));
    assert_eq!(value(HeuristicKind::Blind), Some(2));
}

#[test]
fn lmcut_adds_up_independent_landmarks_where_hmax_takes_the_largest() {
    let task = task(
        4,
        vec![
            op("(one)", &[0], &[], &[1], &[], 3),
            op("(two)", &[0], &[], &[2], &[], 3),
            op("(three)", &[], &[], &[3], &[], 1),
        ],
        &[0],
        &[1, 2, 3],
        &[],
    );
    let init = task.initial_state();
    assert_eq!(heuristic::evaluate(&task, HeuristicKind::Max, &init), Some(3));
    assert_eq!(heuristic::evaluate(&task, HeuristicKind::LmCut, &init), Some(7));
    assert_eq!(heuristic::evaluate(&task, HeuristicKind::Ff, &init), Some(7));
}

#[test]
fn ff_prefers_the_relaxed_plan_steps_that_apply() {
    // A chain p0 -> p1 -> p2, and a useless operator.
    let task = task(
        4,
        vec![
            op("(step1)", &[0], &[], &[1], &[], 1),
            op("(step2)", &[1], &[], &[2], &[], 1),
            op("(idle)", &[0], &[], &[3], &[], 1),
        ],
        &[0],
        &[2],
        &[],
    );
    let mut ff = heuristic::Ff::new(&task);
    assert_eq!(ff.value(&task.initial_state()), Some(2));
    assert_eq!(ff.preferred(), &[OpId(0)]);
    let after = task.apply(&task.initial_state(), OpId(0));
    assert_eq!(ff.value(&after), Some(1));
    assert_eq!(ff.preferred(), &[OpId(1)]);
}

/// A small random task: each operator gives each fact a role in its precondition (positive,
/// negative, none) and in its effects (add, delete, both, none).
fn random_task() -> impl Strategy<Value = Task> {
    const FACTS: usize = 6;
    let operator = (prop::collection::vec(0u8..5, FACTS), prop::collection::vec(0u8..6, FACTS), 0u64..5);
    (prop::collection::vec(operator, 0..=8), 0u32..64, prop::collection::vec(0u8..4, FACTS)).prop_map(
        |(operators, init, goal_roles)| {
            let pick = |roles: &[u8], wanted: &[u8]| -> Vec<u32> {
                (0..FACTS as u32).filter(|&f| wanted.contains(&roles[f as usize])).collect()
            };
            let operators = operators
                .iter()
                .enumerate()
                .map(|(i, (pre, eff, cost))| {
                    op(
                        &format!("(o{i})"),
                        &pick(pre, &[0]),
                        &pick(pre, &[1]),
                        &pick(eff, &[0, 1, 3]),
                        &pick(eff, &[2, 3]),
                        *cost,
                    )
                })
                .collect();
            let init: Vec<u32> = (0..FACTS as u32).filter(|&f| init >> f & 1 == 1).collect();
            task(FACTS, operators, &init, &pick(&goal_roles, &[0]), &pick(&goal_roles, &[1]))
        },
    )
}

/// The task `task` was before it gained its operators after the first `cut` and the facts
/// only those read: its first operators, over the facts they read and change, with its initial
/// state and goal among those facts.
fn prefix(task: &Task, cut: usize) -> Task {
    let operators: Vec<Operator> = task.operators.iter().take(cut).cloned().collect();
    let used = operators.iter().flat_map(|o| o.pre.iter().chain(&o.pre_false).chain(&o.add).chain(&o.del));
    let facts = used.map(|f| f.index() + 1).max().unwrap_or(0);
    let within = |list: &[FactId]| list.iter().copied().filter(|f| f.index() < facts).collect::<Vec<_>>();
    Task {
        facts: task.facts[..facts].to_vec(),
        operators,
        init: within(&task.init),
        goal: within(&task.goal),
        goal_false: within(&task.goal_false),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn astar_is_optimal_and_gbfs_sound_and_complete(task in random_task()) {
        let optimal = optimal_cost(&task, &task.initial_state());
        for (algorithm, kind, searched) in all_searches(&task) {
            match (searched.outcome, optimal) {
                (Outcome::Plan(plan), Some(best)) => {
                    let cost = replay(&task, &plan);
                    prop_assert!(cost.is_some(), "{:?} {:?}: the plan does not reach the goal", algorithm, kind);
                    if algorithm == Algorithm::Astar {
                        prop_assert_eq!(cost, Some(best), "{:?} {:?}", algorithm, kind);
                    }
                }
                (Outcome::Unsolvable, None) => {}
                (outcome, optimal) => prop_assert!(false, "{:?} {:?}: {:?}, optimal {:?}", algorithm, kind, outcome, optimal),
            }
        }
    }

    #[test]
    fn admissible_heuristics_do_not_overestimate(task in random_task()) {
        let mut hmax = heuristic::Max::new(&task);
        let mut lmcut = heuristic::LmCut::new(&task);
        let mut others: Vec<Box<dyn Heuristic>> = [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Blind]
            .map(|kind| heuristic::create(&task, kind))
            .into();
        for bits in 0..64 {
            let state = state_of(task.facts.len(), bits);
            let optimal = optimal_cost(&task, &state);
            let (h_max, h_lmcut) = (hmax.value(&state), lmcut.value(&state));
            // A relaxed heuristic may miss a dead end (so nothing to check where there is no
            // plan), but never invents one.
            if let Some(best) = optimal {
                prop_assert!(h_max.is_some_and(|h| h <= best), "h_max {:?} > {} in {:06b}", h_max, best, bits);
                prop_assert!(h_lmcut.is_some_and(|h| h <= best), "LM-cut {:?} > {} in {:06b}", h_lmcut, best, bits);
            }
            prop_assert_eq!(h_max.is_none(), h_lmcut.is_none());
            prop_assert!(h_lmcut >= h_max, "LM-cut {:?} < h_max {:?} in {:06b}", h_lmcut, h_max, bits);
            for (kind, other) in [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Blind].iter().zip(&mut others) {
                let h = other.value(&state);
                prop_assert!(
                    other.preferred().iter().all(|&op| task.applicable(&state, op)),
                    "{:?}: a preferred operator does not apply in {:06b}", kind, bits
                );
                // h_FF and h_add see the same relaxed dead ends as h_max; blind sees none.
                let dead_end = *kind != HeuristicKind::Blind && h_max.is_none();
                prop_assert_eq!(h.is_none(), dead_end, "{:?} in {:06b}", kind, bits);
                if task.is_goal(&state) {
                    prop_assert_eq!(h, Some(0), "{:?} at a goal state {:06b}", kind, bits);
                }
            }
        }
    }

    #[test]
    fn a_relaxation_given_a_new_goal_is_the_one_built_for_it(
        first in random_task(), goals in prop::collection::vec(prop::collection::vec(0u32..6, 0..4), 1..4),
    ) {
        let kinds = [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max, HeuristicKind::LmCut];
        let mut relaxed = heuristic::RelaxedTask::new(&first);
        // Every heuristic lent here takes its buffers from those the ones before left.
        let spare = heuristic::Spare::default();
        for goal in goals {
            let mut task = first.clone();
            task.goal = goal.into_iter().map(FactId).collect();
            relaxed.set_goal(&task.goal);
            for kind in kinds {
                let (mut lent, mut built) = (heuristic::create_over(&task, kind, &relaxed, Some(&spare)), heuristic::create(&task, kind));
                for bits in 0..64 {
                    let state = state_of(task.facts.len(), bits);
                    prop_assert_eq!(lent.value(&state), built.value(&state), "{:?} in {:06b}", kind, bits);
                    prop_assert_eq!(lent.preferred(), built.preferred());
                    prop_assert_eq!(lent.relaxed_plan(), built.relaxed_plan());
                }
            }
            // Holding each state's constant facts in turn, as a search does, changes nothing.
            for bits in (0..64).rev().chain(0..64) {
                let state = state_of(task.facts.len(), bits);
                relaxed.hold(&state);
                let afresh = heuristic::Held::new(&relaxed, heuristic::Held::bits_of(&relaxed, &state));
                prop_assert_eq!(relaxed.held.as_ref(), Some(&afresh));
                for kind in kinds {
                    let (mut lent, mut built) = (heuristic::create_over(&task, kind, &relaxed, Some(&spare)), heuristic::create(&task, kind));
                    prop_assert_eq!(lent.value(&state), built.value(&state), "{:?} held in {:06b}", kind, bits);
                    prop_assert_eq!(lent.relaxed_plan(), built.relaxed_plan());
                }
            }
        }
    }

    #[test]
    fn a_preparation_grown_with_its_task_is_the_one_made_afresh(full in random_task(), cut in 0usize..=8) {
        let before = prefix(&full, cut);
        let kinds = [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max, HeuristicKind::LmCut];
        // The relaxation and the successor generator, grown from the smaller task.
        let mut relaxed = heuristic::RelaxedTask::new(&before);
        relaxed.extend(&full);
        let mut successors = SuccessorGenerator::new(&before);
        successors.grow(&full);
        let fresh = SuccessorGenerator::new(&full);
        let spare = heuristic::Spare::default();
        for bits in 0..64 {
            let state = state_of(full.facts.len(), bits);
            relaxed.hold(&state);
            for kind in kinds {
                let (mut grown, mut built) =
                    (heuristic::create_over(&full, kind, &relaxed, Some(&spare)), heuristic::create(&full, kind));
                prop_assert_eq!(grown.value(&state), built.value(&state), "{:?} in {:06b}", kind, bits);
                prop_assert_eq!(grown.preferred(), built.preferred());
                prop_assert_eq!(grown.relaxed_plan(), built.relaxed_plan());
            }
            let (mut a, mut b) = (Vec::new(), Vec::new());
            successors.applicable(&full, &state, &mut a);
            fresh.applicable(&full, &state, &mut b);
            prop_assert_eq!(a, b, "in {:06b}", bits);
        }
        // And a whole search, prepared for the smaller task first.
        for algorithm in [Algorithm::Gbfs, Algorithm::Astar] {
            for kind in kinds {
                let options = Options { algorithm, heuristic: kind, deadline: None, lookahead: algorithm == Algorithm::Gbfs };
                if algorithm == Algorithm::Astar && !kind.is_admissible() {
                    continue;
                }
                let mut grown = Prepared::with_relaxation(&before).expect("a valid task");
                grown.search(&before, &options).expect("valid options");
                grown.extend(&full).expect("a valid task");
                let afresh = Prepared::new(&full).expect("a valid task").search(&full, &options);
                prop_assert_eq!(grown.search(&full, &options).expect("valid options"), afresh.expect("valid options"));
            }
        }
    }

    #[test]
    fn loops_are_cut_as_whole_states_would_cut_them(task in random_task(), picks in prop::collection::vec(0usize..8, 0..24)) {
        // A plan that applies: at each step one of the operators that apply, as picked.
        let (mut state, mut plan, mut states) = (task.initial_state(), Vec::new(), vec![task.initial_state()]);
        for pick in picks {
            let applicable: Vec<OpId> =
                (0..task.operators.len() as u32).map(OpId).filter(|&op| task.applicable(&state, op)).collect();
            if applicable.is_empty() {
                break;
            }
            let op = applicable[pick % applicable.len()];
            state = task.apply(&state, op);
            plan.push(op);
            states.push(state.clone());
        }
        // The same cut made with the whole states.
        let mut expected = Vec::new();
        let mut i = 0;
        while i < plan.len() {
            let j = states.iter().rposition(|s| *s == states[i]).expect("it is there");
            if j >= plan.len() {
                break;
            }
            expected.push(plan[j]);
            i = j + 1;
        }
        prop_assert_eq!(pddl_planner::search::without_loops(&task, &plan), expected);
    }

    #[test]
    fn the_successor_generator_finds_exactly_the_applicable_operators(task in random_task(), bits in 0u32..64) {
        let state = state_of(task.facts.len(), bits);
        let mut found = Vec::new();
        SuccessorGenerator::new(&task).applicable(&task, &state, &mut found);
        let expected: Vec<OpId> =
            (0..task.operators.len() as u32).map(OpId).filter(|&op| task.applicable(&state, op)).collect();
        prop_assert_eq!(found, expected);
    }
}

#[test]
fn loops_are_cut_from_a_plan() {
    // A line a - b - c (facts 0, 1, 2: where one is), steps both ways.
    let ops = vec![
        op("(ab)", &[0], &[], &[1], &[0], 1),
        op("(ba)", &[1], &[], &[0], &[1], 1),
        op("(bc)", &[1], &[], &[2], &[1], 1),
        op("(cb)", &[2], &[], &[1], &[2], 1),
    ];
    let t = task(3, ops, &[0], &[2], &[]);
    let [ab, ba, bc, cb] = [0, 1, 2, 3].map(OpId);
    assert_eq!(pddl_planner::search::without_loops(&t, &[ab, ba, ab, bc]), [ab, bc]);
    assert_eq!(pddl_planner::search::without_loops(&t, &[ab, bc, cb, bc]), [ab, bc]);
    assert_eq!(pddl_planner::search::without_loops(&t, &[ab, bc]), [ab, bc]);
    // Back where it started: nothing left.
    assert_eq!(pddl_planner::search::without_loops(&t, &[ab, ba]), []);
}
