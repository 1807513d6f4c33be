//! How the library's reports are written: one format for every JSON file, so that a report
//! built by the CLI and one built by the Python package are the same bytes.
use serde::Serialize;

/// `value` as the files are written: pretty JSON, newline-terminated.
pub fn pretty_json<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    Ok(text)
}
