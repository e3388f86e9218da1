% LANGUAGE.md 9.3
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
                if this scouted == no
                    then scout because building1
                else
                if this fieryness == heating
                    then douse because case_building_1
                else
                if this fieryness == burning
                    then douse because case_building_2
                else
                if this fieryness == inferno
                    then douse because case_building_3

frame(building_1, [building], [scouted: no, fieryness: unburnt]);
frame(building_2, [building], [scouted: yes, fieryness: burning]);
frame(building_3, [building], [scouted: yes, fieryness: unburnt]);
