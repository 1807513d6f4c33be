//! A panic is a bug, and reaches the user as a bug report of one line (`error: internal error
//! ...`, exit code 2) rather than as a backtrace; a panic from printing to a reader that has
//! gone (see [`super::stdout`]) ends the process quietly instead.
use std::any::Any;
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Replaces the panic hook with one that prints one line on stderr. It returns, so that a panic
/// the server catches in a job (and answers as an error) does not end the server.
pub fn report_panics_in_one_line() {
    std::panic::set_hook(Box::new(|info| {
        let message = payload_text(info.payload());
        if message.starts_with("failed printing to std") {
            // A print that bypassed `outln!`: the reader is gone, or stderr is unwritable.
            let quiet = message.contains("Broken pipe");
            std::process::exit(if quiet { 0 } else { 2 });
        }
        let place = info.location().map(|l| (l.file(), l.line()));
        let _ = writeln!(std::io::stderr(), "{}", bug_report(&message, place));
    }));
}

/// Runs `command`; `None` if it panicked (the hook has printed the report).
pub fn exit_code_2_on_panic<T>(command: impl FnOnce() -> T) -> Option<T> {
    // Nothing outlives the command but the process's exit.
    catch_unwind(AssertUnwindSafe(command)).ok()
}

/// The one line of a panic: what failed, where (file and line), and what to do.
fn bug_report(message: &str, place: Option<(&str, u32)>) -> String {
    let place = place.map_or(String::new(), |(file, line)| format!(" at {file}:{line}"));
    format!(
        "error: internal error (a bug in softfold {}): {}{place}; please report it with the command and input that caused it",
        env!("CARGO_PKG_VERSION"),
        softfold::input::one_line(message)
    )
}

/// A panic's message, when it has one.
pub fn payload_text(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_reported_in_one_line() {
        let report = bug_report("capacity overflow\nat depth 3", Some(("src/x.rs", 7)));
        assert_eq!(report.lines().count(), 1, "{report}");
        assert!(report.starts_with("error: internal error (a bug in softfold "));
        assert!(
            report.contains(r"capacity overflow\nat depth 3 at src/x.rs:7;"),
            "{report}"
        );
    }

    #[test]
    fn a_panic_ends_the_command_not_the_process() {
        assert_eq!(exit_code_2_on_panic(|| -> u8 { panic!("a bug") }), None);
        assert_eq!(exit_code_2_on_panic(|| 7), Some(7));
    }
}
