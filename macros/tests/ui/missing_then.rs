framescript_macros::frames! {
    road ako object with
        goal:
            range [none, unblock]
            if_needed
                if true unblock
}

fn main() {}
