framescript_macros::frames! {
    building ako object with
        fieryness:
            range [unburnt, burning]
        goal:
            range [none, douse]
            if_needed
                if this fierynes == burning then douse
}

fn main() {}
