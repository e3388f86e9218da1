human ako object with
    buriedness:
        range [non_buried, buried]
    goal:
        range [none, unbury]
        if_needed
            if true then none
                except
                if this buriednes == buried then unbury
