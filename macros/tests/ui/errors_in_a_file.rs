// Relative to the crate that calls the macro (here the test harness's, under target/).
framescript_macros::frames!(file = "../../../../macros/tests/ui/broken.fs.txt");

fn main() {}
