framescript_macros::frames! {
    road ako object with
        goal:
            range [none, unblock]
            if_needed
                if true then clear
}

fn main() {}
