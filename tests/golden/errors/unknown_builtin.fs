human ako object with
    buriedness:
        range [non_buried, buried]
    goal:
        range [none, unbury]
        if_replaced
            rdr_fram([buriedness])
