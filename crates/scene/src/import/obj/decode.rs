//! Step 1: file bytes to text. tobj fails a whole file on one non-UTF-8 byte, so text
//! that is not UTF-8 is read as Latin-1; text with a UTF-16 byte order mark (Windows
//! editors write it) is decoded from UTF-16; a NUL byte in other text means the file is
//! not text at all.

use std::borrow::Cow;
use std::path::Path;

use super::{Warnings, parse_error};
use crate::import::ImportError;

/// Turns file bytes into text: UTF-8 when valid (borrowed, no copy), else Latin-1, so
/// that names such as `Terraindæk` from 3ds Max survive. A leading UTF-8 byte order mark
/// is skipped (it would otherwise hide the first keyword); a UTF-16 one (little or big
/// endian) makes the rest UTF-16 ([`decode_utf16`]). `kind` names the format in messages.
pub(super) fn decode_text<'a>(
    path: &Path,
    bytes: &'a [u8],
    kind: &str,
    warnings: &mut Warnings,
) -> Result<Cow<'a, str>, ImportError> {
    if let Some(units) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return decode_utf16(path, units, u16::from_le_bytes, kind).map(Cow::Owned);
    }
    if let Some(units) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return decode_utf16(path, units, u16::from_be_bytes, kind).map(Cow::Owned);
    }
    // `contains` on bytes is a memchr, so the common case costs little.
    if bytes.contains(&0) {
        let offset = bytes.iter().position(|&b| b == 0).unwrap_or(0);
        return Err(parse_error(
            path,
            line_of_offset(bytes, offset),
            format!(
                "NUL byte: this is a binary or UTF-16 file, not {kind} text \
                 (byte offset {offset})"
            ),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(text) => Ok(Cow::Borrowed(text)),
        Err(error) => {
            let line = line_of_offset(bytes, error.valid_up_to());
            warnings.warn_in(Some(path), Some(line), || {
                "the file is not UTF-8; read as Latin-1 (ISO 8859-1)".to_owned()
            });
            Ok(Cow::Owned(bytes.iter().map(|&b| char::from(b)).collect()))
        }
    }
}

/// Decodes UTF-16 code units (after the byte order mark) of the given byte order. An odd
/// byte count, an unpaired surrogate or a NUL character is an error naming its line.
fn decode_utf16(
    path: &Path,
    bytes: &[u8],
    unit: fn([u8; 2]) -> u16,
    kind: &str,
) -> Result<String, ImportError> {
    let units = bytes.chunks_exact(2).map(|pair| unit([pair[0], pair[1]]));
    let mut text = String::with_capacity(bytes.len() / 2);
    // The line of an error, counted in the text decoded so far as the lexer counts.
    let line_now = |text: &str| line_of_offset(text.as_bytes(), text.len());
    for decoded in char::decode_utf16(units) {
        match decoded {
            Ok('\0') => {
                return Err(parse_error(
                    path,
                    line_now(&text),
                    format!("NUL character in UTF-16 text: this is not {kind} text"),
                ));
            }
            Ok(c) => text.push(c),
            Err(e) => {
                return Err(parse_error(
                    path,
                    line_now(&text),
                    format!(
                        "invalid UTF-16: unpaired surrogate {:#06x}",
                        e.unpaired_surrogate()
                    ),
                ));
            }
        }
    }
    if bytes.len() % 2 == 1 {
        return Err(parse_error(
            path,
            line_now(&text),
            "the UTF-16 text ends in half a character (an odd number of bytes)".to_owned(),
        ));
    }
    Ok(text)
}

/// 1-based line of a byte offset, counting line ends as [`super::lex::Lines`] does (LF, CRLF, lone CR).
pub(super) fn line_of_offset(bytes: &[u8], offset: usize) -> usize {
    let head = &bytes[..offset.min(bytes.len())];
    let mut line = 1;
    for (i, &b) in head.iter().enumerate() {
        if b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')) {
            line += 1;
        }
    }
    line
}
