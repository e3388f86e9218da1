human ako object with
    health:
        rnage [dead, alive]
