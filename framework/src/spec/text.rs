//! Reading a spec's text from a file: bounded in size, checked to be UTF-8 (with the place of
//! the first bad byte), and without the byte-order mark some editors put first.

use std::io::Read;
use std::path::Path;

use crate::error::Location;

/// The largest spec or included file cohort reads, bytes. A spec is text a person writes (the
/// paper's is 6 KB, a 10^4-agent swarm written out agent by agent about 1 MB); a path such as
/// `/dev/zero` must not make cohort read until memory runs out.
pub const MAX_SPEC_BYTES: u64 = 64 << 20;

/// Why a spec's text could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TextError {
    /// The file could not be opened or read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file is larger than [`MAX_SPEC_BYTES`] (or endless, as a device is).
    #[error("is larger than {} MB, more than any spec (is it a spec file?)", MAX_SPEC_BYTES >> 20)]
    TooLarge,
    /// A byte sequence is not UTF-8.
    #[error("line {}, column {}: byte 0x{byte:02x} is not UTF-8 text; a spec is UTF-8", location.line, location.column)]
    NotUtf8 {
        /// Where the first bad byte is.
        location: Location,
        /// That byte.
        byte: u8,
    },
}

/// Reads a spec file's text (see [`TextError`] for what is refused).
pub fn read_spec_text(path: &Path) -> Result<String, TextError> {
    let file = std::fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(TextError::Io(std::io::Error::other("is a directory, not a spec file")));
    }
    let mut bytes = Vec::new();
    file.take(MAX_SPEC_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_SPEC_BYTES {
        return Err(TextError::TooLarge);
    }
    spec_text_from_bytes(bytes)
}

/// UTF-8 text from a file's bytes, without a leading byte-order mark.
pub fn spec_text_from_bytes(bytes: Vec<u8>) -> Result<String, TextError> {
    match String::from_utf8(bytes) {
        Ok(text) => Ok(without_bom(text)),
        Err(e) => {
            let bytes = e.as_bytes();
            let valid = e.utf8_error().valid_up_to();
            // the text before the bad byte is valid UTF-8
            let before = std::str::from_utf8(&bytes[..valid]).unwrap_or_default();
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            Err(TextError::NotUtf8 { location: Location { line, column }, byte: bytes[valid] })
        }
    }
}

/// The text without a leading U+FEFF (a UTF-8 byte-order mark).
pub fn without_bom(text: String) -> String {
    match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_byte_is_located_in_characters_and_a_bom_is_dropped() {
        let e = spec_text_from_bytes(b"(\n  name: \"\xc3\xa9t\xff\",\n)".to_vec()).unwrap_err();
        match e {
            TextError::NotUtf8 { location, byte } => {
                assert_eq!((location.line, location.column, byte), (2, 12, 0xff));
            }
            e => panic!("{e}"),
        }
        assert_eq!(spec_text_from_bytes(b"\xef\xbb\xbf(a: 1)".to_vec()).unwrap(), "(a: 1)");
    }

    #[test]
    fn an_endless_file_is_refused() {
        if Path::new("/dev/zero").exists() {
            assert!(matches!(read_spec_text(Path::new("/dev/zero")), Err(TextError::TooLarge)));
        }
    }
}
