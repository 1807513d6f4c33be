//! Standard output. Every line a command prints goes through [`outln!`]: when the reader has
//! gone (`softfold design --json | head`), the command ends at once, quietly and with exit code
//! 0, as ripgrep does; any other failure to write (a full device) ends it with a one-line error
//! and exit code 2. Output files are complete by then: they are written before anything is
//! printed, or (`bench`) after the run whose lines these are.
use std::fmt::Arguments;
use std::io::{ErrorKind, Write};

/// `println!` for the commands: [`line`] of its arguments.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cmd::stdout::line(format_args!($($arg)*))
    };
}
pub(crate) use outln;

/// Writes `text` and a newline to standard output, or ends the process as the module says.
pub fn line(text: Arguments) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{text}").and_then(|()| out.flush()) {
        end_on(&e);
    }
}

/// Flushes standard output (a command's last line may still be buffered), ending the process as
/// the module says if that fails.
pub fn flush() {
    if let Err(e) = std::io::stdout().lock().flush() {
        end_on(&e);
    }
}

/// Ends the process after a failed write to standard output: quietly with 0 when the reader has
/// gone, else with the error.
fn end_on(error: &std::io::Error) -> ! {
    if error.kind() == ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    // Best effort: if stderr cannot be written either, the exit code still tells.
    let _ = writeln!(
        std::io::stderr(),
        "error: cannot write to standard output: {error}"
    );
    std::process::exit(2);
}
