framescript_macros::frames! {
    building ako object with
        fieryness:
            rnage [unburnt, burning]
}

fn main() {}
