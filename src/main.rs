//! The `bmac` binary: parse arguments, run the command, print its output, and map a failure to
//! its exit code (0 ok, 1 a run that failed, 2 bad input or usage), printing the error once.

use std::io::Write;

use clap::Parser;

fn fail(e: bmac::cli::CliError) -> ! {
    let code = e.exit_code();
    eprintln!("ERROR: {:?}", miette::Report::new(e));
    std::process::exit(code);
}

/// Write a command's standard output: the one place the binary writes to stdout. A reader
/// that goes away (`bmac ... | head -1`) stops the writing quietly, as with `cat`: the command
/// then ends as it would have (exit 0 unless it failed). Any other write error is reported and
/// exits 1.
fn write_stdout(text: &str) {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        Err(e) => {
            eprintln!("ERROR: cannot write to standard output: {e}");
            std::process::exit(1);
        }
    }
}

fn main() {
    // One line per message, whatever the terminal: scripts grep the file, line, key and rule.
    let _ = miette::set_hook(Box::new(|_| Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())));
    let cli = bmac::cli::Cli::parse();
    match bmac::cli::execute(&cli) {
        Ok(outcome) => {
            write_stdout(&outcome.stdout);
            if let Some(e) = outcome.error {
                fail(e);
            }
        }
        Err(e) => fail(e),
    }
}
