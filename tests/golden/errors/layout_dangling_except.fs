building ako object with
    goal:
        range [none, scout]
        if_needed
            if true then none
                except
    other:
        range [a]
