fn main() {
    println!("dusk {}", env!("CARGO_PKG_VERSION"));
}
