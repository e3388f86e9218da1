framescript_macros::frames! {
    goal ako object;
    goal_order ako object with
        before(GoalA: goal, GoalB: goal):
            range [true, false]
            if_needed
                if GoalC == goal then true
}

fn main() {}
