human ako persn with
    type:
        range [agent, civilian]

person ako object;
