//! The `wirebend` command line: argument parsing, files and printing only.

mod cli;

#[cfg(unix)]
fn die_quietly_on_broken_pipe() {
    // Rust ignores SIGPIPE, so `wirebend … | head` would panic on the first print after
    // `head` exits. A command-line tool should end quietly instead, as Unix tools do.
    unsafe extern "C" {
        fn signal(signum: i32, handler: usize) -> usize;
    }
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

fn main() -> std::process::ExitCode {
    #[cfg(unix)]
    die_quietly_on_broken_pipe();
    cli::run()
}
