//! The `atv` binary: a shim over [`atv_cli::main`].

fn main() -> std::process::ExitCode {
    atv_cli::main()
}
