% LANGUAGE.md 9.1 and 9.2: people, humans and the goal of a human.
person ako object with
    buriedness:
        range [non_buried, buried]

human ako person with
    type:
        range [agent, civilian]
    health:
        range [dead, critical, injured, healthy]
    goal:
        range [none, unbury]
        if_needed
            if true then none because case0
                except
                if this buriedness == buried then
                    unbury because case_brigade_1
        if_replaced
            rdr_frame([buriedness])

commander ako object with
    goal:
        range [do_nothing, unbury, explore]
        if_needed
            if true then do_nothing
                except if exists person(P) and buried(P) then unbury(P)
                else explore

frame(human_937073426, [human], [buriedness: buried]);
frame(human_1, [human], [buriedness: non_buried, type: civilian]);
frame(centre_1, [commander], []);
case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);
