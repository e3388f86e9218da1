% The built-in rescue rules: the rescue example of `docs/language.md` as training gives it (the golden replays
% under tests/golden/train/), with their cornerstone cases. The command centre mirrors what it
% knows into instances of human, building and road every step and reads their goals.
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
                except
                if this scouted == no then scout because building1
                else
                if this fieryness == heating then douse because case_building_1
                else
                if this fieryness == burning then douse because case_building_2
                else
                if this fieryness == inferno then douse because case_building_3

case(building1, [building], [scouted: no, fieryness: unburnt]);
case(case_building_1, [building], [scouted: yes, fieryness: heating]);
case(case_building_2, [building], [scouted: yes, fieryness: burning]);
case(case_building_3, [building], [scouted: yes, fieryness: inferno]);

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
                except
                if this requested == yes and this blocked == yes then unblock because case_road_1
                else
                if this has_civilians == yes and this blocked == yes then unblock because case_road_2

case(case_road_1, [road], [requested: yes, blocked: yes, has_civilians: no]);
case(case_road_2, [road], [requested: no, blocked: yes, has_civilians: yes]);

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
                except
                if GoalA == rescueGoal and GoalB == scoutGoal then true because before(rescueGoal, scoutGoal)
                else
                if GoalA == clearGoal and GoalB == scoutGoal then true because before(clearGoal, scoutGoal)
                else
                if GoalA == douseGoal and GoalB == scoutGoal then true because before(douseGoal, scoutGoal)

frame(order, [goal_order], []);
