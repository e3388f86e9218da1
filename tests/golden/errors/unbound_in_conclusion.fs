person ako object with
    buriedness:
        range [non_buried, buried]

commander ako object with
    goal:
        range [none, unbury]
        if_needed
            if not exists person(P) and buried(P) then unbury(P)
