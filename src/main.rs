//! The `bmac` binary: parse arguments, run the command, print its output, and map a failure to
//! its exit code (0 ok, 1 a run that failed, 2 bad input or usage), printing the error once.

use clap::Parser;

fn fail(e: bmac::cli::CliError) -> ! {
    let code = e.exit_code();
    eprintln!("ERROR: {:?}", miette::Report::new(e));
    std::process::exit(code);
}

fn main() {
    // One line per message, whatever the terminal: scripts grep the file, line, key and rule.
    let _ = miette::set_hook(Box::new(|_| Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())));
    let cli = bmac::cli::Cli::parse();
    match bmac::cli::execute(&cli) {
        Ok(outcome) => {
            print!("{}", outcome.stdout);
            if let Some(e) = outcome.error {
                fail(e);
            }
        }
        Err(e) => fail(e),
    }
}
