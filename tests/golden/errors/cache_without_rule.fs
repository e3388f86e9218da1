cylinder ako object with
    size:
        range [small, large]
        cache true
