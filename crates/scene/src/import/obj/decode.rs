//! Step 1: file bytes to text. tobj fails a whole file on one non-UTF-8 byte, so text
//! that is not UTF-8 is read as Latin-1; a NUL byte or a UTF-16 byte order mark means the
//! file is not text at all.

use std::borrow::Cow;
use std::path::Path;

use super::{Warnings, parse_error};
use crate::import::ImportError;

/// Turns file bytes into text: UTF-8 when valid (borrowed, no copy), else Latin-1, so
/// that names such as `Terraindæk` from 3ds Max survive. A leading UTF-8 byte order mark
/// is skipped (it would otherwise hide the first keyword). `kind` names the format in
/// messages.
pub(super) fn decode_text<'a>(
    path: &Path,
    bytes: &'a [u8],
    kind: &str,
    warnings: &mut Warnings,
) -> Result<Cow<'a, str>, ImportError> {
    if bytes.starts_with(&[0xFE, 0xFF]) || bytes.starts_with(&[0xFF, 0xFE]) {
        return Err(parse_error(
            path,
            1,
            format!(
                "the file is UTF-16 (it starts with a UTF-16 byte order mark); \
                 {kind} files must be ASCII or UTF-8"
            ),
        ));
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
