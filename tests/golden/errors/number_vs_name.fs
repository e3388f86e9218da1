cylinder ako object with
    height:
        range number
    kind:
        range [tall, short]
    size:
        range [small, large]
        if_needed
            if this height == tall then large
            else
            if this kind == 3 then small
