person ako object with
    buriedness:
        range [no, buried]
    injured:
        range [no, yes]

commander ako object with
    goal:
        range [none, unbury]
        if_needed
            if exists person(P) and no(P) then unbury(P)
