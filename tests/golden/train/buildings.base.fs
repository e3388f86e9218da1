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
