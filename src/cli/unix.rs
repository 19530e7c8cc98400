//! Unix manners of the binary: signals, a closed stdout, colour.
//!
//! - SIGINT and SIGTERM set [`STOP`]; `evsweep run` then stops between
//!   chunks (see `run::StopFlag`) and exits 130 or 143. The handlers are
//!   one-shot (`SA_RESETHAND`): a second Ctrl-C ends the process at once,
//!   which still leaves a consistent output (every file is atomic).
//! - SIGXFSZ is ignored, so a file-size limit (`ulimit -f`) makes a write
//!   fail with an error that names the file instead of killing the process.
//! - SIGPIPE stays ignored (Rust's default); [`print`] treats a closed
//!   stdout (`evsweep cycles | head -1`) as the reader having seen enough:
//!   nothing more is written and the command ends with status 0.
//! - Colour: clap colours help and usage errors only on a terminal; with
//!   `NO_COLOR` set (non-empty, <https://no-color.org>) never, even when
//!   `CLICOLOR_FORCE` asks for it. Nothing else evsweep prints is coloured;
//!   the progress bar is drawn only when stderr is a terminal.

use super::CliError;
use crate::run::StopFlag;
use std::io::Write as _;

/// Set by the SIGINT/SIGTERM handler.
pub static STOP: StopFlag = StopFlag::new();

#[cfg(unix)]
extern "C" fn on_stop_signal(signal: libc::c_int) {
    // Async-signal-safe: one atomic store.
    STOP.request(signal);
}

/// Installs the SIGINT/SIGTERM handlers of the module docs (for `evsweep`,
/// whose `run` checks [`STOP`]; the fleet binary keeps the default: its
/// projection never looks at the flag, so Ctrl-C must end it at once).
pub fn install_signal_handlers() {
    #[cfg(unix)]
    // SAFETY: sigaction with a zeroed (then filled) struct and a handler
    // that only does an atomic store.
    unsafe {
        let mut sa: libc::sigaction = std::mem::zeroed();
        sa.sa_sigaction = on_stop_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        sa.sa_flags = libc::SA_RESETHAND | libc::SA_RESTART;
        libc::sigemptyset(&mut sa.sa_mask);
        for sig in [libc::SIGINT, libc::SIGTERM] {
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// Ignores SIGXFSZ (module docs): every evsweep binary.
pub fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: signal(SIG_IGN) has no preconditions.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Writes `text` to stdout. A closed pipe is not an error: the reader has
/// what it wanted, and the command succeeds quietly.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::runtime(format!("writing to stdout: {e}"))),
    }
}

/// Writes a line to stderr; a closed stderr is ignored (there is nowhere
/// left to say anything).
pub fn eprint(text: &str) {
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// Whether `NO_COLOR` forbids colour.
pub fn no_color() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
}
