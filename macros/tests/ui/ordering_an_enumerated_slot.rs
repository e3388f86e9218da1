framescript_macros::frames! {
    building ako object with
        fieryness:
            range [unburnt, burning]
        goal:
            range [none, douse]
            if_needed
                if this fieryness > unburnt then douse
}

fn main() {}
