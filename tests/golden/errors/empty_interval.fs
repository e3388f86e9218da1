cylinder ako object with
    radius:
        range 1000 .. 0
