building ako object with
    fieryness:
        range [unburnt, burning]
    goal:
        range [none, douse]
        if_needed
            if fieryness of this fieryness == burning then douse
