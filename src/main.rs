//! The `friq` command: parse the arguments, run, exit with the command's code.

fn main() {
    // `println!` panics when standard output is gone (a closed pipe, a full disk). That is not
    // a bug of friq: end with exit code 2 and one line, or quietly for a closed pipe.
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to std") {
            if !message.contains("Broken pipe") {
                let _ = std::io::Write::write_all(
                    &mut std::io::stderr(),
                    format!("error: cannot write the output: {message}\n").as_bytes(),
                );
            }
            std::process::exit(2);
        }
        default(info);
    }));
    std::process::exit(friq::cli::main());
}
