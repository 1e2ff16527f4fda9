//! The GLB container: a 12-byte header and chunks (JSON first, then an optional BIN),
//! split here with every length checked against the file (the `gltf` crate's own
//! splitter computes `length - 12` unchecked). Errors point at `byte N`.

use super::Ctx;
use crate::import::ImportError;

const GLB_HEADER_BYTES: usize = 12;
const GLB_CHUNK_HEADER_BYTES: usize = 8;
const GLB_CHUNK_JSON: [u8; 4] = *b"JSON";
const GLB_CHUNK_BIN: [u8; 4] = *b"BIN\0";

/// The parts of the input: the JSON text and, for GLB, the BIN chunk.
pub(super) struct Container<'a> {
    /// The JSON text (the whole input for a `.gltf`).
    pub(super) json: &'a [u8],
    /// Byte offset of the JSON chunk's data in a GLB (for messages).
    pub(super) json_offset: Option<usize>,
    /// The BIN chunk's data and its byte offset in the file.
    pub(super) bin: Option<(&'a [u8], usize)>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let slice = bytes.get(at..at.checked_add(4)?)?;
    let mut word = [0u8; 4];
    word.copy_from_slice(slice);
    Some(u32::from_le_bytes(word))
}

/// Splits a GLB into its JSON and BIN chunks, checking every length against the file
/// (the `gltf` crate's own splitter computes `length - 12` unchecked).
pub(super) fn split_glb<'a>(ctx: &mut Ctx, bytes: &'a [u8]) -> Result<Container<'a>, ImportError> {
    if bytes.len() < GLB_HEADER_BYTES {
        return Err(ctx.error(
            "byte 0",
            format!(
                "GLB file of {} bytes is too short for the 12-byte header",
                bytes.len()
            ),
        ));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(ctx.error(
            "byte 4",
            format!("GLB version {version} is not supported (only 2)"),
        ));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    if declared < GLB_HEADER_BYTES {
        return Err(ctx.error(
            "byte 8",
            format!("GLB header declares a total length of {declared} bytes, less than the header"),
        ));
    }
    if declared > bytes.len() {
        return Err(ctx.error(
            "byte 8",
            format!(
                "GLB header declares {declared} bytes but the file has {} (truncated?)",
                bytes.len()
            ),
        ));
    }
    if declared < bytes.len() {
        ctx.warn(
            &format!("byte {declared}"),
            format!(
                "{} bytes after the declared end of the GLB were ignored",
                bytes.len() - declared
            ),
        );
    }
    let data = &bytes[..declared];

    let mut offset = GLB_HEADER_BYTES;
    let mut json: Option<(&[u8], usize)> = None;
    let mut bin: Option<(&[u8], usize)> = None;
    while offset < data.len() {
        if data.len() - offset < GLB_CHUNK_HEADER_BYTES {
            return Err(ctx.error(
                format!("byte {offset}"),
                format!(
                    "truncated GLB chunk header: {} bytes left, a chunk header needs 8",
                    data.len() - offset
                ),
            ));
        }
        let length = u32_at(data, offset).unwrap_or(0) as usize;
        let mut kind = [0u8; 4];
        kind.copy_from_slice(&data[offset + 4..offset + 8]);
        let start = offset + GLB_CHUNK_HEADER_BYTES;
        let end = match start.checked_add(length) {
            Some(end) if end <= data.len() => end,
            _ => {
                return Err(ctx.error(
                    format!("byte {offset}"),
                    format!(
                        "GLB chunk of {length} bytes starting at byte {start} runs past the end \
                         of the file ({} bytes)",
                        data.len()
                    ),
                ));
            }
        };
        let chunk = &data[start..end];
        if json.is_none() {
            // The specification requires the JSON chunk first.
            if kind != GLB_CHUNK_JSON {
                return Err(ctx.error(
                    format!("byte {}", offset + 4),
                    format!(
                        "the first GLB chunk must be JSON, found type {:?}",
                        String::from_utf8_lossy(&kind)
                    ),
                ));
            }
            json = Some((chunk, start));
        } else if kind == GLB_CHUNK_BIN {
            if bin.is_none() {
                bin = Some((chunk, start));
            } else {
                ctx.warn(&format!("byte {offset}"), "a second BIN chunk was ignored");
            }
        }
        // Other chunk types are skipped: the specification says clients must ignore them.
        offset = end;
    }
    let Some((json, json_offset)) = json else {
        return Err(ctx.error(
            format!("byte {GLB_HEADER_BYTES}"),
            "GLB file has no JSON chunk",
        ));
    };
    Ok(Container {
        json,
        json_offset: Some(json_offset),
        bin,
    })
}
