//! Reading untrusted input files: a size limit, a diagnosis of text that is not UTF-8 (a
//! byte-order mark, UTF-16), and JSON that refuses duplicate object keys (serde_json keeps the
//! last one silently, so `"type": "A", "type": "B"` would read as B).
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

/// Largest input file read (SEQ.json, design parameters, targets, entropy inputs; a compressed
/// SVG's decompressed text too), bytes: 64 MiB, far above any real input (a 1,000,000-step
/// simulation result is about 15 MB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Errors reading an input; one line each, without the file name (the caller adds it). No
/// variant has a `source`: its message says it all, and `{:#}` would repeat it.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read: {0}")]
    Io(std::io::Error),
    #[error("file is larger than the {} MiB an input may have", MAX_INPUT_BYTES >> 20)]
    TooLarge,
    #[error("{0}")]
    Encoding(String),
}

/// The bytes of `path`, refused above [`MAX_INPUT_BYTES`] without reading further.
pub fn read_limited(path: &Path) -> Result<Vec<u8>, InputError> {
    read_to_limit(std::fs::File::open(path).map_err(InputError::Io)?)
}

/// Everything `reader` yields, refused above [`MAX_INPUT_BYTES`] (e.g. a decompressing reader,
/// whose output the input's size does not bound).
pub fn read_to_limit(reader: impl Read) -> Result<Vec<u8>, InputError> {
    let mut bytes = Vec::new();
    reader
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(InputError::Io)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge);
    }
    Ok(bytes)
}

/// `bytes` as UTF-8 text; otherwise says what the encoding is instead, since a JSON or XML
/// parser would only report an unexpected character at line 1.
pub fn utf8_text(bytes: &[u8]) -> Result<&str, InputError> {
    let encoding = |what: &str| {
        Err(InputError::Encoding(format!(
            "{what}; save the file as UTF-8 without a byte-order mark"
        )))
    };
    if bytes.starts_with(b"\xEF\xBB\xBF") {
        return encoding("text starts with a UTF-8 byte-order mark");
    }
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return encoding("text is UTF-16 (it starts with a UTF-16 byte-order mark)");
    }
    // UTF-16 (or UTF-32) without a mark: ASCII characters come with zero bytes between them.
    if bytes.len() >= 2 && bytes[..bytes.len().min(64)].contains(&0) {
        return encoding("text contains zero bytes: UTF-16 or UTF-32, or not text at all");
    }
    std::str::from_utf8(bytes).or_else(|e| {
        encoding(&format!(
            "text is not UTF-8 (invalid byte at offset {})",
            e.valid_up_to()
        ))
    })
}

/// The text of the file at `path`: size limit and encoding checked, errors naming the file.
pub fn read_text(path: &Path) -> Result<String, NamedInputError> {
    let named = |error| NamedInputError {
        path: path.to_path_buf(),
        error,
    };
    let bytes = read_limited(path).map_err(named)?;
    utf8_text(&bytes).map(str::to_owned).map_err(named)
}

/// An [`InputError`] with the file it came from.
#[derive(Debug, thiserror::Error)]
#[error("{}: {error}", path.display())]
pub struct NamedInputError {
    pub path: PathBuf,
    pub error: InputError,
}

/// Checks that no JSON object in `text` has a key twice (at any depth); the error names the key
/// and where its second occurrence ends. Syntax errors are reported as serde_json reports them.
pub fn check_unique_keys(text: &str) -> Result<(), serde_json::Error> {
    let mut de = serde_json::Deserializer::from_str(text);
    UniqueKeys::deserialize(&mut de)?;
    de.end()
}

/// Any JSON value, checked for repeated keys and then discarded.
struct UniqueKeys;

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniqueKeysVisitor)
    }
}

struct UniqueKeysVisitor;

impl<'de> Visitor<'de> for UniqueKeysVisitor {
    type Value = UniqueKeys;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_i64<E>(self, _: i64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_u64<E>(self, _: u64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_f64<E>(self, _: f64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_str<E>(self, _: &str) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_unit<E>(self) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<UniqueKeys, A::Error> {
        while seq.next_element::<UniqueKeys>()?.is_some() {}
        Ok(UniqueKeys)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<UniqueKeys, A::Error> {
        let mut keys = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !keys.insert(key.clone()) {
                return Err(de::Error::custom(format!("duplicate key `{key}`")));
            }
            map.next_value::<UniqueKeys>()?;
        }
        Ok(UniqueKeys)
    }
}

/// Most characters of an input's text (a key, a value, a name) that a message quotes.
pub const MAX_QUOTED_CHARS: usize = 80;

/// `text` as a message may quote it: control characters escaped, so that the message stays on
/// one line, and cut after `max_chars` characters, saying how long it was (a 30 MB key is not
/// worth echoing).
pub fn quoted(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    let mut chars = text.chars();
    for c in chars.by_ref().take(max_chars) {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    if chars.next().is_some() {
        out.push_str(&format!("... ({} bytes in all)", text.len()));
    }
    out
}

/// A message about untrusted input, made fit to print: one line (control characters escaped),
/// and every span quoted in backticks or double quotes (serde's way of naming a key or value)
/// cut to [`MAX_QUOTED_CHARS`].
pub fn one_line(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(open) = rest.find(['`', '"']) {
        let quote = rest.as_bytes()[open] as char;
        out.push_str(&quoted(&rest[..=open], usize::MAX));
        rest = &rest[open + 1..];
        let Some(close) = rest.find(quote) else {
            break;
        };
        out.push_str(&quoted(&rest[..close], MAX_QUOTED_CHARS));
        out.push(quote);
        rest = &rest[close + 1..];
    }
    out.push_str(&quoted(rest, usize::MAX));
    out
}

/// A struct (or any value with a map form) that must be written as a JSON object, for
/// `#[serde(deserialize_with)]`: serde's derive also reads a struct from an array of its fields
/// in order, so that `"sim": []` would silently mean every default.
pub fn object<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct Object<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> Visitor<'de> for Object<T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a JSON object")
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            T::deserialize(de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_map(Object(std::marker::PhantomData))
}

/// `text` as a `T` written as one JSON object ([`object`]), with no key twice.
pub fn from_json_object<T: serde::de::DeserializeOwned>(text: &str) -> serde_json::Result<T> {
    check_unique_keys(text)?;
    let mut de = serde_json::Deserializer::from_str(text);
    let value = object(&mut de)?;
    de.end()?;
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_quote_briefly_and_on_one_line() {
        let key = "k".repeat(1000);
        let line = one_line(&format!(
            "unknown field `{key}`, expected `cells` at line 1"
        ));
        assert_eq!(
            line,
            format!(
                "unknown field `{}... (1000 bytes in all)`, expected `cells` at line 1",
                "k".repeat(MAX_QUOTED_CHARS)
            )
        );
        assert_eq!(one_line("a\nb \"c\td\""), "a\\nb \"c\\td\"");
        // An unclosed quote keeps the rest as it is, escaped.
        assert_eq!(one_line("x `y\nz"), "x `y\\nz");
    }

    #[derive(Debug, Default, Deserialize, PartialEq)]
    #[serde(default, deny_unknown_fields)]
    struct Settings {
        n: u32,
    }

    #[test]
    fn a_struct_is_read_from_an_object_only() {
        assert_eq!(from_json_object::<Settings>(r#"{"n": 3}"#).unwrap().n, 3);
        for text in ["[]", "[3]", "3", r#"{"n": 1} {}"#] {
            assert!(from_json_object::<Settings>(text).is_err(), "{text}");
        }
        let error = from_json_object::<Settings>(r#"{"n": 1, "n": 2}"#).unwrap_err();
        assert!(error.to_string().contains("duplicate key `n`"), "{error}");
    }
}
