human ako object with
    goal:
        range [none, unbury]
        if_new
            instances(human, goal, extra)
