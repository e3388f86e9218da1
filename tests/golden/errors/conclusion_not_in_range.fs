building ako object with
    goal:
        range [none, scout, douse]
        if_needed
            if true then none
                except
                if true then dousе
                else extinguish
