% The rescue rules before the published experiment's training (`rescue paper`): the frames,
% slots and goal classes of the built-in rules, every goal slot with nothing but its default
% rule, and an empty goal order. The simulated expert teaches the rest (docs/expert.md).
human ako object with
    type:
        range [agent, civilian]
    buriedness:
        range [non_buried, buried]
    health:
        range [dead, critical, injured, healthy]
    place:
        range [refuge, building, road, ambulance]
    goal:
        range [none, unbury, carry]
        if_needed
            if true then none because case0

building ako object with
    scouted:
        range [yes, no]
    fieryness:
        range [unburnt, heating, burning, inferno, extinguished, burnt_out]
    goal:
        range [none, scout, douse]
        if_needed
            if true then none because building0

road ako object with
    requested:
        range [yes, no]
    blocked:
        range [yes, no]
    has_civilians:
        range [yes, no]
    to_refuge:
        range [yes, no]
    goal:
        range [none, unblock]
        if_needed
            if true then none because road0

goal ako object;
rescueGoal ako goal;
criticalRescueGoal ako rescueGoal;
clearGoal ako goal;
refugeClearGoal ako clearGoal;
douseGoal ako goal;
scoutGoal ako goal;

goal_order ako object with
    before(GoalA: goal, GoalB: goal):
        range [true, false]
        if_needed
            if true then false

frame(order, [goal_order], []);
