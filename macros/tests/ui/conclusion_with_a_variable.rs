framescript_macros::frames! {
    person ako object with
        buriedness:
            range [non_buried, buried]
    commander ako object with
        goal:
            range [do_nothing, unbury]
            if_needed
                if true then do_nothing
                    except if exists person(P) and buried(P) then unbury(P)
}

fn main() {}
