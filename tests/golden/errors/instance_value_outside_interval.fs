cylinder ako object with
    height:
        range number
        help "height must be a positive number"
    radius:
        range 0 .. 1000

frame(cyl_1, [cylinder], [height: 12, radius: 2000]);
frame(cyl_2, [cylinder], [height: tall]);
