human ako object with
    health:
        range [dead, alive]
        default alive
        default dead
