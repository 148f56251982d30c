//! The `noncoax` command line.
fn main() {
    println!("noncoax");
}
