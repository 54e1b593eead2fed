//! The `hakka-museum` command: with no arguments it opens the museum; subcommands generate,
//! inspect, convert and photograph without a window.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    keep_freed_memory();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Keeps freed memory in the process instead of handing it back to the system at once. The
/// geometry allocates and frees buffers of megabytes many times a second (a decomposition's
/// patches, each frame's scan and redress work); glibc's defaults map the largest afresh and trim
/// the heap after each, so every round faulted its pages in again (about 490 page faults, 3 % of
/// a 15k-triangle decomposition). The process keeps up to 256 MiB it freed for reuse.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 64 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
    }
}
