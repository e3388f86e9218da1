cylinder ako object with
    height:
        range number
        help "height must be positive
