framescript_macros::frames! {
    person ako object with
        friend:
            range person
        buriedness:
            range [non_buried, buried]
        goal:
            range [none, unbury]
            if_needed
                if true then none
                    except if buriedness of this friend == buried then unbury
}

fn main() {}
