object ako thing;
