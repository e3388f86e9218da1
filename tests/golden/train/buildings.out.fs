% LANGUAGE.md 9.3: buildings.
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
