building ako object with
    goal:
        range [none, scout]
        if_needed
            if true then none
            if true then scout
