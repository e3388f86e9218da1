% LANGUAGE.md 3.1 with `health` added (9.2).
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
