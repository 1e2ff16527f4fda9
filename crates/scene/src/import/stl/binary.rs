//! Binary STL: an 80-byte header, a little-endian u32 facet count, then 50 bytes per
//! facet (normal, three corners, attribute bytes).

use std::path::Path;

use glam::Vec3;

use super::{BINARY_HEADER_BYTES, BINARY_TRIANGLE_BYTES, MAX_TRIANGLES, Solid, clean_name};
use crate::import::ImportError;

/// The facet count at byte 80, if the file's size is exactly what that count needs.
pub(super) fn confirmed_count(bytes: &[u8]) -> Option<usize> {
    let count = claimed_count(bytes)?;
    let expected = expected_size(count);
    (expected == bytes.len() as u64).then_some(count as usize)
}

/// The facet count at byte 80, whatever the size; `None` for files shorter than a header.
fn claimed_count(bytes: &[u8]) -> Option<u32> {
    let field = bytes.get(80..BINARY_HEADER_BYTES)?;
    Some(u32::from_le_bytes(field.try_into().ok()?))
}

/// The size a binary STL of `count` facets has (no overflow in u64).
fn expected_size(count: u32) -> u64 {
    BINARY_HEADER_BYTES as u64 + BINARY_TRIANGLE_BYTES as u64 * u64::from(count)
}

/// Reads a binary STL whose size [`confirmed_count`] has checked against `count`.
pub(super) fn read(path: &Path, bytes: &[u8], count: usize) -> Result<Solid, ImportError> {
    if count > MAX_TRIANGLES {
        return Err(binary_error(
            path,
            80,
            format!("{count} triangles; riss reads at most {MAX_TRIANGLES} from one file"),
        ));
    }
    // The size check has confirmed the count, so this reserves what the file holds.
    let mut corners = Vec::with_capacity(count * 3);
    let body = &bytes[BINARY_HEADER_BYTES..];
    for (triangle, facet) in body.chunks_exact(BINARY_TRIANGLE_BYTES).enumerate() {
        // Bytes 0..12 are the stored normal (ignored), 12..48 the corners, 48..50 the
        // attribute bytes (ignored).
        for corner in 0..3 {
            let start = 12 + 12 * corner;
            let value = |axis: usize| {
                let at = start + 4 * axis;
                f32::from_le_bytes([facet[at], facet[at + 1], facet[at + 2], facet[at + 3]])
            };
            let point = Vec3::new(value(0), value(1), value(2));
            if !point.is_finite() {
                let axis = (0..3).find(|&a| !point[a].is_finite()).unwrap_or(0);
                let offset =
                    BINARY_HEADER_BYTES + triangle * BINARY_TRIANGLE_BYTES + start + 4 * axis;
                return Err(binary_error(
                    path,
                    offset as u64,
                    format!(
                        "triangle {triangle}: vertex {corner} has a non-finite coordinate ({})",
                        point[axis]
                    ),
                ));
            }
            corners.push(point);
        }
    }
    Ok(Solid {
        name: header_name(&bytes[..80]),
        corners,
        warnings: Vec::new(),
    })
}

/// The name in a binary header: the text before the first NUL, cleaned, without a
/// leading `solid` keyword (which some writers put there, as in ASCII files).
fn header_name(header: &[u8]) -> String {
    let end = header.iter().position(|&b| b == 0).unwrap_or(header.len());
    let name = clean_name(&header[..end]);
    match name.get(..6) {
        Some(keyword) if keyword.eq_ignore_ascii_case("solid ") => name[6..].trim().to_owned(),
        _ if name.eq_ignore_ascii_case("solid") => String::new(),
        _ => name,
    }
}

/// The error for a file that is not ASCII STL and whose size does not fit a binary STL:
/// too short for a header, truncated (naming the first incomplete triangle), or longer
/// than its count says. `starts_with_solid` adds that it was tried as ASCII too.
pub(super) fn size_error(path: &Path, bytes: &[u8], starts_with_solid: bool) -> ImportError {
    let size = bytes.len() as u64;
    let also = if starts_with_solid {
        " (it starts with `solid` but is not ASCII STL either: it holds NUL bytes)"
    } else {
        ""
    };
    let Some(count) = claimed_count(bytes) else {
        return binary_error(
            path,
            size,
            format!(
                "only {size} bytes: not an ASCII STL (no `solid` at the start) and too short \
                 for a binary STL's {BINARY_HEADER_BYTES}-byte header"
            ),
        );
    };
    let expected = expected_size(count);
    if size < expected {
        let complete = (size - BINARY_HEADER_BYTES as u64) / BINARY_TRIANGLE_BYTES as u64;
        let offset = BINARY_HEADER_BYTES as u64 + complete * BINARY_TRIANGLE_BYTES as u64;
        binary_error(
            path,
            offset,
            format!(
                "truncated binary STL: the header claims {count} triangles ({expected} bytes) \
                 but the file has {size} bytes; triangle {complete} is incomplete{also}"
            ),
        )
    } else {
        binary_error(
            path,
            expected,
            format!(
                "the header claims {count} triangles ({expected} bytes) but the file has \
                 {size} bytes, {} more than that{also}",
                size - expected
            ),
        )
    }
}

fn binary_error(path: &Path, offset: u64, message: String) -> ImportError {
    ImportError::Binary {
        path: path.to_path_buf(),
        offset,
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(text: &[u8]) -> [u8; 80] {
        let mut header = [0u8; 80];
        header[..text.len()].copy_from_slice(text);
        header
    }

    #[test]
    fn header_names() {
        assert_eq!(header_name(&header(b"STLEXP Object01")), "STLEXP Object01");
        assert_eq!(header_name(&header(b"solid part_7   ")), "part_7");
        assert_eq!(header_name(&header(b"SOLID")), "");
        assert_eq!(header_name(&header(b"solidworks")), "solidworks");
        assert_eq!(header_name(&header(b"   ")), "");
        assert_eq!(header_name(&[b' '; 80]), "");
        let mut garbage = header(b"name");
        garbage[10..14].copy_from_slice(b"junk");
        assert_eq!(header_name(&garbage), "name");
    }

    #[test]
    fn counts_are_confirmed_by_the_size() {
        let mut bytes = vec![0u8; 84 + 100];
        bytes[80] = 2;
        assert_eq!(confirmed_count(&bytes), Some(2));
        bytes[80] = 3;
        assert_eq!(confirmed_count(&bytes), None);
        assert_eq!(confirmed_count(&bytes[..83]), None);
        // The largest count a file can claim needs no overflow to check.
        bytes[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(confirmed_count(&bytes), None);
        assert_eq!(expected_size(u32::MAX), 84 + 50 * u64::from(u32::MAX));
    }
}
