fn main() {
    println!("wxplan");
}
