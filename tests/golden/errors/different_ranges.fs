road ako object with
    blocked:
        range [yes, no]
    colour:
        range [red, green]
    goal:
        range [none, unblock]
        if_needed
            if this blocked == this colour then unblock
