% LANGUAGE.md 9.6 (iProlog style)
cylinder ako object with
    height:
        range number
        help "height must be a positive number"
    radius:
        range 0 .. 1000
    size:
        range [small, large]
        if_needed
            if true then small because cyl0
                except
                if this height > 10 and this radius > 2 then large because cyl1
        cache true

frame(cyl_1, [cylinder], [height: 12, radius: 3]);
frame(cyl_2, [cylinder], [height: 5, radius: 3]);
