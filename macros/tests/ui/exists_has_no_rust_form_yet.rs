framescript_macros::frames! {
    person ako object with
        buriedness:
            range [non_buried, buried]
    commander ako object with
        goal:
            range [idle, explore]
            if_needed
                if exists person(P) and buried(P) then explore
}

fn main() {}
