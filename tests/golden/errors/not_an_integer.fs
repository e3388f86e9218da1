building ako object with
    floors:
        range integer

frame(b1, [building], [floors: 2.5]);
