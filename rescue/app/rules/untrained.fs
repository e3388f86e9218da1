% The rescue rules before the published experiment's training (`rescue paper`): the human
% rule of the rescue example (docs/language.md) as its training gives it, and buildings, roads
% and the goal order with nothing but their default rules. The scripted trainer teaches the
% rest.
human ako object with
    type:
        range [agent, civilian]
    buriedness:
        range [non_buried, buried]
    health:
        range [dead, critical, injured, healthy]
    goal:
        range [none, unbury]
        if_needed
            if true then none because case0
                except
                if this buriedness == buried then unbury because case_brigade_1
        if_replaced rdr_frame([buriedness])

case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);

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
    goal:
        range [none, unblock]
        if_needed
            if true then none because road0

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

frame(order, [goal_order], []);
