framescript_macros::frames! {
    road ako object with
        blocked:
            range [yes, no]
        blocked:
            range [yes, no]
}

fn main() {}
