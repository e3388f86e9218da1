building ako object;
fire ako object with
    location:
        range building

frame(f1, [fire], [location: f2]);
frame(f2, [fire], []);
