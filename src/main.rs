//! The `wirebend` command line: argument parsing, files and printing only.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
