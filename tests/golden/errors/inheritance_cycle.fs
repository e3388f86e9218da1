a ako c;
b ako a;
c ako b;
