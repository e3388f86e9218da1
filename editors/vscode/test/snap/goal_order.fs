goal ako object;
rescueGoal ako goal;
clearGoal ako goal;
douseGoal ako goal;
scoutGoal ako goal;

% LANGUAGE.md 9.5 (the RDR text is the published one, tabs included)
goal_order ako object with
    before(GoalA: goal, GoalB: goal):
        range [true, false]
        if_needed
            if true then false
            	except
            	if GoalA == rescueGoal and GoalB == scoutGoal
            	    then true because before(rescueGoal, scoutGoal)
            	else
            	if GoalA == clearGoal and GoalB == scoutGoal
            	    then true because before(clearGoal, scoutGoal)
            	else
            	if GoalA == douseGoal and GoalB == scoutGoal
            	    then true because before(douseGoal, scoutGoal);

frame(g1, [rescueGoal], []);
frame(g2, [scoutGoal], []);
frame(g3, [douseGoal], []);
frame(order, [goal_order], []);
