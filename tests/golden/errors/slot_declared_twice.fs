human ako object with
    health:
        range [dead, alive]
    health:
        range number
