goal ako object;
goal_order ako object with
    before(GoalA: goal, GoalA: goal):
        range [true, false]
