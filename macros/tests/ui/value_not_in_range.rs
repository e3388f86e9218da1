framescript_macros::frames! {
    human ako object with
        buriedness:
            range [non_buried, buried]
        goal:
            range [none, unbury]
            if_needed
                if this buriedness == burried then unbury
}

fn main() {}
