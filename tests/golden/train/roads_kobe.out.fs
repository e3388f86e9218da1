% LANGUAGE.md 9.4: roads.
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
                except
                if this requested == yes and this blocked == yes then unblock because case_road_1
                else
                if this has_civilians == yes and this blocked == yes then unblock because case_road_2

case(case_road_1, [road], [requested: yes, blocked: yes, has_civilians: no]);
case(case_road_2, [road], [requested: no, blocked: yes, has_civilians: yes]);
