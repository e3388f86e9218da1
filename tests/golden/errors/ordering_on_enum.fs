building ako object with
    fieryness:
        range [unburnt, heating, burning]
    goal:
        range [none, douse]
        if_needed
            if this fieryness > heating then douse
