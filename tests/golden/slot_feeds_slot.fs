% A slot decided by rules feeds the rules of another slot, here and across frames.
building ako object with
    fieryness:
        range [unburnt, heating, burning, inferno]
    danger:
        range [low, high]
        default low
        if_needed
            if this fieryness in [burning, inferno] then high because hot
    goal:
        range [none, douse, evacuate]
        if_needed
            if true then none because building0
                except
                if this danger == high then douse because dangerous
                    except
                    if exists civilian(C) and location of C == this name then evacuate(C) because occupied
    name:
        range [b1, b2, elsewhere]

civilian ako object with
    location:
        range [b1, b2, elsewhere]

frame(b1, [building], [fieryness: burning, name: b1]);
frame(b2, [building], [fieryness: heating, name: b2]);
frame(c1, [civilian], [location: b1]);
