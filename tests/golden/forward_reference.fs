% A slot may refer to an instance declared further down the file.
person ako object with
    friend:
        range person
    buriedness:
        range [non_buried, buried]

frame(p1, [person], [friend: p2, buriedness: buried]);
frame(p2, [person], [friend: p1]);
