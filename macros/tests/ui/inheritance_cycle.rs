framescript_macros::frames! {
    a ako b;
    b ako a;
}

fn main() {}
