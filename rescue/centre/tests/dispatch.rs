//! A plan dispatched from the command centre's knowledge alone: each step the agents report
//! over the radio, and the dispatcher judges the plan's steps by what the centre was told.

use rescue_centre::goal::Goal;
use rescue_centre::plan::{self, Dispatcher};
use rescue_centre::Uplink;
use rescue_world::sim::{Command, HumanKind, Simulation};

mod planner_support;

/// Runs the agent's plan for at most `steps` steps, the dispatcher seeing only the centre's
/// world, and expands the goal again from what the centre knows then whenever the simulator
/// refuses a command (a road believed passable is not) or a step can no longer succeed. Gives
/// whether the goal holds in the true world, and how many times it was expanded.
fn dispatch(sim: &mut Simulation, uplink: &mut Uplink, agent: u32, goal: &Goal, steps: u32) -> (bool, u32) {
    let city = sim.shared_city();
    let expand = |uplink: &Uplink| {
        let plan = plan::plan(&city, &uplink.centre, agent, goal).expect("a plan from the centre's knowledge");
        Dispatcher::new(&city, agent, &plan).unwrap()
    };
    let mut dispatcher = expand(uplink);
    let mut expansions = 1;
    for _ in 0..steps {
        uplink.step(&city, sim.world());
        let command = match dispatcher.next(&city, &uplink.centre) {
            Ok(Some(action)) => vec![Command { agent, action }],
            Ok(None) => break,
            Err(_) => {
                dispatcher = expand(uplink);
                expansions += 1;
                continue;
            }
        };
        let refusals = sim.step(&command);
        if !refusals.is_empty() {
            dispatcher = expand(uplink);
            expansions += 1;
        }
    }
    (plan::achieved(&city, sim.world(), agent, goal), expansions)
}

#[test]
fn a_police_force_scouts_and_clears_from_what_the_centre_knows() {
    let mut sim = Simulation::new(planner_support::test_city(), 2);
    let city = sim.shared_city();
    let mut uplink = Uplink::new(&city, 2);
    // The kernel drops the commands of the first steps; the agents report meanwhile.
    for _ in 0..city.settings.kernel.ignore_until {
        uplink.step(&city, sim.world());
        sim.step(&[]);
    }
    let police = sim.world().humans.iter().find(|h| h.kind == HumanKind::PoliceForce).unwrap().id;
    // Clear the nearest road the centre knows has debris.
    let road = *uplink.centre.roads_with_debris().first().expect("the earthquake left debris in sight");
    let (cleared, expansions) = dispatch(&mut sim, &mut uplink, police, &Goal::Clear { road }, 40);
    assert!(cleared, "road {} still has debris", city.map.area(road).id);
    assert_eq!(expansions, 1, "the road was in sight: the first plan holds");
    // Then go and see a building nobody has reported.
    let unknown = uplink.centre.unknown_buildings();
    let building = *unknown.last().expect("some building is still unknown");
    let (seen, expansions) = dispatch(&mut sim, &mut uplink, police, &Goal::Scout { area: building }, 80);
    assert!(seen, "building {} not in view after {expansions} expansions", city.map.area(building).id);
}
