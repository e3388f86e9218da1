//! How long a step plans: what is left of a quarter of its deadline once the phases before
//! the expansion are done, and never less than a twentieth of it; or the time set, whatever
//! came before, and never more than the deadline.

use rescue_centre::centre::Centre;
use rescue_centre::formulate::Mirror;
use rescue_world::generate::{GeneratedCity, Spec};
use rescue_world::sim::{City, Params};
use std::time::Duration;

fn centre() -> Centre {
    let spec = Spec::preset("kobe").expect("a preset");
    let g = GeneratedCity::generate(&spec).expect("the preset generates");
    let city = City::new(g.map, g.scenario, spec.settings(), Params::default());
    Centre::new(Mirror::builtin(&city), &city)
}

#[test]
fn a_step_plans_for_what_is_left_of_its_part_of_the_deadline() {
    let ms = Duration::from_millis;
    let c = centre().with_deadline(ms(1000));
    assert_eq!(c.planning(), ms(250));
    assert_eq!(c.planning_after(ms(1)), ms(249));
    assert_eq!(c.planning_after(ms(120)), ms(130));
    // However long the phases before took, a step plans a little.
    assert_eq!(c.planning_after(ms(230)), ms(50));
    assert_eq!(c.planning_after(ms(3000)), ms(50));
    let c = c.with_deadline(ms(2000));
    assert_eq!(c.planning_after(ms(100)), ms(400));
}

#[test]
fn a_planning_time_set_holds_whatever_came_before_and_never_past_the_deadline() {
    let ms = Duration::from_millis;
    let c = centre().with_deadline(ms(1000)).with_planning(ms(100));
    assert_eq!(c.planning_after(Duration::ZERO), ms(100));
    assert_eq!(c.planning_after(ms(900)), ms(100));
    let c = c.with_planning(ms(5000));
    assert_eq!(c.planning(), ms(1000));
}
