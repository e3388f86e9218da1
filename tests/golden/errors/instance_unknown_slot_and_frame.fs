human ako object with
    health:
        range [dead, alive]

frame(h1, [human], [helth: alive]);
frame(h2, [humn], []);
case(c1, [human], [health: alive, health: dead]);
