% LANGUAGE.md 9.4: roads.
road ako object with
    requested:
        range [yes, no]
    blocked:
        range [yes, no]
    has_civilians:
        range [yes, no]
    goal:
        range [none, unblock]
        if_needed
            if true then none because road0
