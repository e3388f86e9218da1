person ako object;

commander ako object with
    goal:
        range [none, unbury]
        if_needed
            if exists person(P) and exists person(P) then unbury(P)
