//! The `sonarmap` command-line tool: a thin user of the same crates as the page (see `src/cli/`
//! and ARCHITECTURE.md).

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    cli::run(&args, &mut std::io::stdout().lock(), &mut std::io::stderr().lock())
}

/// Integration tests build the binary for wasm32 too; there it has nothing to do.
#[cfg(target_arch = "wasm32")]
fn main() {}
