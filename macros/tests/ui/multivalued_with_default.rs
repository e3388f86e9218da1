framescript_macros::frames! {
    person ako object with
        injuries:
            range [burn, fracture]
            multivalued true
            default burn
        goal:
            range [none, treat]
            if_needed
                if true then none
                    except if this injuries == burn then treat
}

fn main() {}
