building ako object with
    danger:
        range [low, high]
        if_needed
            if this goal == douse then high
    goal:
        range [none, douse]
        if_needed
            if this danger == high then douse
