% LANGUAGE.md 9.5: the partial order of goals.
goal ako object;
rescueGoal ako goal;
clearGoal ako goal;
douseGoal ako goal;
scoutGoal ako goal;

goal_order ako object with
    before(GoalA: goal, GoalB: goal):
        range [true, false]
        if_needed
            if true then false
                except
                if GoalA == rescueGoal and GoalB == scoutGoal then true because before(rescueGoal, scoutGoal)
                else
                if GoalA == clearGoal and GoalB == scoutGoal then true because before(clearGoal, scoutGoal)
                else
                if GoalA == douseGoal and GoalB == scoutGoal then true because before(douseGoal, scoutGoal)
