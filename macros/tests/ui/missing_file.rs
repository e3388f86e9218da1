framescript_macros::frames!(file = "no/such/rules.fs");

fn main() {}
