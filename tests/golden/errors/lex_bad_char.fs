human ako object with
    type:
        range [agent, civilian] # not a comment
