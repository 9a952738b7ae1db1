#[test]
fn scratch() {
    let path = std::env::var("FRB").unwrap();
    match friq::language::load(std::path::Path::new(&path)) {
        Ok(rb) => print!("{}", friq::language::print(&rb)),
        Err(d) => println!("{d:#}"),
    }
}
