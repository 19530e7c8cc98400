//! The `evsweep` binary: everything lives in the library's `cli` module.

fn main() -> std::process::ExitCode {
    evsweep::cli::main()
}
