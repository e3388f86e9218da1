human ako object;
frame(h1, [human], []);
frame(h1, [human], []);
