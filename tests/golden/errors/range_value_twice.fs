human ako object with
    health:
        range [dead, alive, dead]
