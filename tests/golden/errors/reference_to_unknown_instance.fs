building ako object;
fire ako object with
    location:
        range building

frame(b1, [building], []);
frame(f1, [fire], [location: b2]);
