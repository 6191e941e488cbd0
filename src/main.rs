//! The `bmac` binary: parse arguments, run the command, map errors to exit codes
//! (0 ok, 1 a run that failed, 2 bad input or usage).

use clap::Parser;

fn main() {
    let cli = bmac::cli::Cli::parse();
    match bmac::cli::execute(&cli) {
        Ok(text) => print!("{text}"),
        Err(e) => {
            let code = e.exit_code();
            eprintln!("ERROR: {e}");
            eprintln!("{:?}", miette::Report::new(e));
            std::process::exit(code);
        }
    }
}
