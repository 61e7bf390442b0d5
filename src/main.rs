//! `seda` command line: parsing and dispatch live in [`cli`] (one module
//! per command); everything else is the `seda` library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
