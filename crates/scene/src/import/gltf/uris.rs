//! Buffers and their URIs: the GLB BIN chunk, base64 `data:` URIs, and files beside the
//! glTF file. A relative URI is percent-decoded and then resolved with the importers'
//! one path policy ([`crate::import::sandbox`]), so it cannot leave the file's folder.

use std::borrow::Cow;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::MAX_BUFFER_BYTES;
use super::importer::Importer;
use super::meshopt::{EXT_MESHOPT, KHR_MESHOPT};
use crate::import::{ImportError, sandbox};

impl<'a> Importer<'a> {
    /// Loads buffer `b` once, from the GLB BIN chunk, a `data:` URI or a file beside the
    /// glTF file, and cuts it to its declared `byteLength` (data shorter than declared is
    /// an error).
    pub(super) fn load_buffer(&mut self, b: usize) -> Result<(), ImportError> {
        if self.buffers.get(b).is_some_and(Option::is_some) {
            return Ok(());
        }
        let pointer = format!("/buffers/{b}");
        let Some(buffer) = self.root.buffers.get(b) else {
            return Err(self.ctx.error(pointer, "buffer index out of range"));
        };
        let declared = buffer.byte_length.0;
        // The limit, and `usize` (4 GiB does not fit a 32-bit address space).
        let declared = match usize::try_from(declared) {
            Ok(bytes) if declared <= MAX_BUFFER_BYTES => bytes,
            _ => {
                return Err(self.ctx.error(
                    format!("{pointer}/byteLength"),
                    format!("byteLength {declared} exceeds the limit of {MAX_BUFFER_BYTES} bytes"),
                ));
            }
        };
        let uri_ptr = format!("{pointer}/uri");
        let (data, source): (Cow<'a, [u8]>, String) = match &buffer.uri {
            None => match self.bin {
                // The GLB-stored buffer is the first one, without a uri.
                Some((bin, offset)) if b == 0 => (
                    Cow::Borrowed(bin),
                    format!("the GLB BIN chunk at byte {offset}"),
                ),
                _ => {
                    let mut message = "buffer has no uri and is not the GLB BIN chunk (only \
                                       buffer 0 of a .glb with a BIN chunk may omit its uri)"
                        .to_owned();
                    // Such a buffer is usually the placeholder for data that an extension
                    // decompresses; name it rather than leave the reader guessing.
                    if let Some(name) = [EXT_MESHOPT, KHR_MESHOPT]
                        .into_iter()
                        .find(|name| self.uses_extension(name))
                    {
                        message.push_str(&format!(
                            "; it is probably a fallback buffer of {name}, which only \
                             compressed buffer views (with a {name} object) may refer to"
                        ));
                    }
                    return Err(self.ctx.error(pointer, message));
                }
            },
            Some(uri)
                if uri
                    .get(..5)
                    .is_some_and(|s| s.eq_ignore_ascii_case("data:")) =>
            {
                let data = decode_data_uri(uri.get(5..).unwrap_or(""))
                    .map_err(|why| self.ctx.error(uri_ptr.as_str(), why))?;
                (Cow::Owned(data), "its data: URI".to_owned())
            }
            Some(uri) => {
                let Some(base) = self.base_dir else {
                    return Err(self.ctx.error(
                        uri_ptr,
                        format!(
                            "external buffer {uri:?} refused: no base folder was given for \
                             this import"
                        ),
                    ));
                };
                let file = resolve_relative(base, uri)
                    .map_err(|why| self.ctx.error(uri_ptr.as_str(), why))?;
                let data = read_prefix(&file, declared).map_err(|why| {
                    self.ctx.error(
                        uri_ptr.as_str(),
                        format!("cannot read {}: {why}", file.display()),
                    )
                })?;
                (Cow::Owned(data), file.display().to_string())
            }
        };
        if data.len() < declared {
            return Err(self.ctx.error(
                format!("{pointer}/byteLength"),
                format!(
                    "byteLength is {declared} but {source} holds only {} bytes",
                    data.len()
                ),
            ));
        }
        let data = match data {
            Cow::Borrowed(d) => Cow::Borrowed(&d[..declared]),
            Cow::Owned(mut d) => {
                d.truncate(declared);
                Cow::Owned(d)
            }
        };
        if let Some(slot) = self.buffers.get_mut(b) {
            *slot = Some(data);
        }
        Ok(())
    }
}

/// Decodes the part of a `data:` URI after `data:`; only base64 data is supported.
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some((header, payload)) = rest.split_once(',') else {
        return Err("data: URI has no ',' before its data".to_owned());
    };
    if !header.to_ascii_lowercase().ends_with(";base64") {
        return Err(format!(
            "data: URI with media type {header:?} is not base64; only base64 data URIs are \
             supported"
        ));
    }
    decode_base64(payload)
}

/// Standard base64 (RFC 4648 section 4), padding optional.
fn decode_base64(text: &str) -> Result<Vec<u8>, String> {
    let bytes = text.as_bytes();
    let unpadded = bytes
        .strip_suffix(b"==")
        .or_else(|| bytes.strip_suffix(b"="))
        .unwrap_or(bytes);
    if unpadded.len() % 4 == 1 {
        return Err(format!(
            "base64 data of {} characters has an impossible length",
            bytes.len()
        ));
    }
    let mut out = Vec::with_capacity(unpadded.len() / 4 * 3 + 2);
    let mut bits: u32 = 0;
    let mut bit_count = 0;
    for (k, &c) in unpadded.iter().enumerate() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                return Err(format!(
                    "base64 character {k} is {:?}, not in the base64 alphabet",
                    char::from(c)
                ));
            }
        };
        bits = (bits << 6) | u32::from(value);
        bit_count += 6;
        if bit_count >= 8 {
            bit_count -= 8;
            out.push((bits >> bit_count) as u8);
            bits &= (1 << bit_count) - 1;
        }
    }
    Ok(out)
}

/// Resolves a relative buffer URI inside `base`. URI schemes (`file:`, `http:`) are
/// refused here; the percent-decoded path then follows the importers' one path policy
/// ([`sandbox::resolve_in`]: no absolute paths, no `..` past the top, no `:` in a
/// segment).
fn resolve_relative(base: &Path, uri: &str) -> Result<PathBuf, String> {
    let before_path = uri.find(['/', '?', '#']).unwrap_or(uri.len());
    if uri[..before_path].contains(':') {
        return Err(format!(
            "buffer URI {uri:?} refused: only data: URIs and relative paths are supported"
        ));
    }
    let decoded = percent_decode(uri).ok_or_else(|| {
        format!("buffer URI {uri:?} has invalid percent-encoding or is not UTF-8")
    })?;
    sandbox::resolve_in(base, &decoded).map_err(|why| format!("buffer URI {uri:?} refused: {why}"))
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Reads the first `length` bytes of a file (no more, whatever its size).
fn read_prefix(path: &Path, length: usize) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let size = file.metadata()?.len();
    let mut data = Vec::with_capacity(length.min(size as usize));
    file.take(length as u64).read_to_end(&mut data)?;
    Ok(data)
}
