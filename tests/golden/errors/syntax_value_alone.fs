building ako object with
    goal:
        range [none, scout]
        if_needed
            if scouted then scout
