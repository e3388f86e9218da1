building ako object with
    scouted:
        range [yes, no]
    goal:
        range [none, scout, douse]
        if_needed
            if true then none
                except
                if this scouted == no scout
                else
                if this scouted == yes then douse
