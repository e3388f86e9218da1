building ako object with
    scouted:
        range [yes, no]
    goal:
        range [none, scout, douse]
        if_needed
            if true then none
                except
                if this scouted == then scout
                else
                if this scouted == yes douse
                else
                if this scouted == no then scout because ok
    colour:
        range [red, rd]
        default blue
