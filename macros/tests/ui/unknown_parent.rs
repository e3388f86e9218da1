framescript_macros::frames! {
    human ako persn with
        goal:
            range [none, unbury]
}

fn main() {}
