person ako object with
    buriedness:
        range [non_buried, buried]

commander ako object with
    goal:
        range [none, unbury]
        if_needed
            if exists person(P) and burried(P) then unbury(P)
