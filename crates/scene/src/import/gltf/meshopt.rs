//! EXT_meshopt_compression (and its ratified twin KHR_meshopt_compression): buffer views
//! whose bytes are stored compressed in another buffer, decoded with meshoptimizer's
//! decoders through the `meshopt` crate (decision 0009).
//!
//! The extension object of every buffer view is read and checked against the rules of the
//! extension's specification before anything is decoded: the stride and count fit the mode
//! and filter, the decoded size equals the view's `byteLength`, and the compressed range
//! lies inside its buffer. The size of the output is also bounded by the size of the input
//! (each codec has a smallest possible encoding per element), so a few bytes cannot claim
//! gigabytes. meshoptimizer's decoders are written for untrusted input; they return an error
//! for a malformed stream, which becomes an error naming the buffer view.
//!
//! The decoded bytes become one more loaded buffer of the import, so that accessors read a
//! compressed view exactly as they read any other.

use std::borrow::Cow;

use gltf::json;

use super::importer::Importer;
use crate::import::ImportError;

/// The vendor extension's name.
pub(super) const EXT_MESHOPT: &str = "EXT_meshopt_compression";

/// The Khronos extension's name (same bitstream, plus version 1 codecs and a colour filter,
/// all of which the decoder reads).
pub(super) const KHR_MESHOPT: &str = "KHR_meshopt_compression";

/// The most decoded bytes one compressed byte may stand for in ATTRIBUTES mode. The densest
/// attribute stream (all deltas zero, version 1 codec) spends one control byte on 256
/// elements of four bytes; anything denser than this cannot be a valid stream.
const MAX_ATTRIBUTE_EXPANSION: u64 = 1024;

/// Bytes an encoded index stream has besides its per-element data: the header byte and the
/// 16-byte tail of TRIANGLES mode (INDICES mode has a 4-byte tail).
const TRIANGLES_OVERHEAD: u64 = 1 + 16;
const INDICES_OVERHEAD: u64 = 1 + 4;

/// How the compressed bytes of a buffer view are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// Vertex attributes and other fixed-size elements.
    Attributes,
    /// A triangle list's indices.
    Triangles,
    /// Any other index sequence.
    Indices,
}

/// The transform applied to ATTRIBUTES data after it is decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
    Color,
}

/// One buffer view's compression record, checked.
#[derive(Clone, Debug)]
pub(super) struct CompressedView {
    /// The pointer of the extension object, for messages.
    pointer: String,
    /// The buffer that holds the compressed bytes.
    buffer: usize,
    /// Where the compressed bytes start in it.
    byte_offset: u64,
    /// How many compressed bytes there are.
    byte_length: u64,
    /// The size of one decoded element.
    byte_stride: u64,
    /// The number of decoded elements.
    count: u64,
    mode: Mode,
    filter: Filter,
}

/// Reads the compression record of every buffer view (`None` for views without one).
pub(super) fn compressed_views(
    importer: &Importer<'_>,
) -> Result<Vec<Option<CompressedView>>, ImportError> {
    let mut out = Vec::with_capacity(importer.root.buffer_views.len());
    for (v, view) in importer.root.buffer_views.iter().enumerate() {
        let others = view.extensions.as_ref().map(|e| &e.others);
        let found = [EXT_MESHOPT, KHR_MESHOPT]
            .into_iter()
            .find_map(|name| Some((name, others?.get(name)?)));
        let Some((name, value)) = found else {
            out.push(None);
            continue;
        };
        let pointer = format!("/bufferViews/{v}/extensions/{name}");
        let record = parse_record(importer, &pointer, value)?;
        check_record(importer, v, view, &record)?;
        out.push(Some(record));
    }
    Ok(out)
}

fn parse_record(
    importer: &Importer<'_>,
    pointer: &str,
    value: &json::Value,
) -> Result<CompressedView, ImportError> {
    let ctx = &importer.ctx;
    let Some(object) = value.as_object() else {
        return Err(ctx.error(pointer, "the extension must be a JSON object"));
    };
    let integer = |key: &str, default: Option<u64>| -> Result<u64, ImportError> {
        match object.get(key) {
            None => default
                .ok_or_else(|| ctx.error(format!("{pointer}/{key}"), "required property missing")),
            Some(v) => v.as_u64().ok_or_else(|| {
                ctx.error(
                    format!("{pointer}/{key}"),
                    format!("expected a non-negative integer, found {v}"),
                )
            }),
        }
    };
    let text = |key: &str, default: Option<&'static str>| -> Result<String, ImportError> {
        match object.get(key) {
            None => default
                .map(str::to_owned)
                .ok_or_else(|| ctx.error(format!("{pointer}/{key}"), "required property missing")),
            Some(v) => v.as_str().map(str::to_owned).ok_or_else(|| {
                ctx.error(
                    format!("{pointer}/{key}"),
                    format!("expected a string, found {v}"),
                )
            }),
        }
    };
    let mode = match text("mode", None)?.as_str() {
        "ATTRIBUTES" => Mode::Attributes,
        "TRIANGLES" => Mode::Triangles,
        "INDICES" => Mode::Indices,
        other => {
            return Err(ctx.error(
                format!("{pointer}/mode"),
                format!("unknown mode {other:?} (expected ATTRIBUTES, TRIANGLES or INDICES)"),
            ));
        }
    };
    let filter = match text("filter", Some("NONE"))?.as_str() {
        "NONE" => Filter::None,
        "OCTAHEDRAL" => Filter::Octahedral,
        "QUATERNION" => Filter::Quaternion,
        "EXPONENTIAL" => Filter::Exponential,
        "COLOR" => Filter::Color,
        other => {
            return Err(ctx.error(
                format!("{pointer}/filter"),
                format!(
                    "unknown filter {other:?} (expected NONE, OCTAHEDRAL, QUATERNION, \
                     EXPONENTIAL or COLOR)"
                ),
            ));
        }
    };
    let buffer = integer("buffer", None)?;
    Ok(CompressedView {
        pointer: pointer.to_owned(),
        buffer: usize::try_from(buffer).unwrap_or(usize::MAX),
        byte_offset: integer("byteOffset", Some(0))?,
        byte_length: integer("byteLength", None)?,
        byte_stride: integer("byteStride", None)?,
        count: integer("count", None)?,
        mode,
        filter,
    })
}

/// The rules the extension's specification lists for a valid extension object, and the
/// bounds that keep the decoded size proportional to the compressed one.
fn check_record(
    importer: &Importer<'_>,
    v: usize,
    view: &json::buffer::View,
    r: &CompressedView,
) -> Result<(), ImportError> {
    let ctx = &importer.ctx;
    let p = &r.pointer;
    let stride = r.byte_stride;
    let stride_ok = match r.mode {
        Mode::Attributes => stride > 0 && stride.is_multiple_of(4) && stride <= 256,
        Mode::Triangles | Mode::Indices => stride == 2 || stride == 4,
    };
    if !stride_ok {
        let rule = match r.mode {
            Mode::Attributes => "a multiple of 4 from 4 to 256 in ATTRIBUTES mode",
            _ => "2 or 4 in TRIANGLES and INDICES modes",
        };
        return Err(ctx.error(
            format!("{p}/byteStride"),
            format!("byteStride {stride} must be {rule}"),
        ));
    }
    if r.mode == Mode::Triangles && !r.count.is_multiple_of(3) {
        return Err(ctx.error(
            format!("{p}/count"),
            format!("count {} is not a multiple of 3 in TRIANGLES mode", r.count),
        ));
    }
    let filter_ok = match (r.mode, r.filter) {
        (_, Filter::None) => true,
        (Mode::Triangles | Mode::Indices, _) => false,
        (Mode::Attributes, Filter::Octahedral) => stride == 4 || stride == 8,
        (Mode::Attributes, Filter::Quaternion) => stride == 8,
        (Mode::Attributes, Filter::Exponential) => true,
        (Mode::Attributes, Filter::Color) => stride == 4 || stride == 8,
    };
    if !filter_ok {
        return Err(ctx.error(
            format!("{p}/filter"),
            format!(
                "filter {:?} is not allowed with mode {:?} and byteStride {stride} (octahedral \
                 and colour need 4 or 8, quaternion 8, and index modes no filter)",
                r.filter, r.mode
            ),
        ));
    }
    if let Some(parent) = view.byte_stride
        && parent.0 as u64 != stride
    {
        return Err(ctx.error(
            format!("/bufferViews/{v}/byteStride"),
            format!(
                "byteStride {} differs from the {stride} of the compression extension",
                parent.0
            ),
        ));
    }
    let decoded = stride.checked_mul(r.count);
    if decoded != Some(view.byte_length.0) {
        return Err(ctx.error(
            format!("/bufferViews/{v}/byteLength"),
            format!(
                "byteLength {} is not the extension's count {} times byteStride {stride}",
                view.byte_length.0, r.count
            ),
        ));
    }
    let decoded = view.byte_length.0;
    let fits = match r.mode {
        Mode::Attributes => decoded <= r.byte_length.saturating_mul(MAX_ATTRIBUTE_EXPANSION),
        // One code byte per triangle, at least one byte per index.
        Mode::Triangles => r.count / 3 + TRIANGLES_OVERHEAD <= r.byte_length,
        Mode::Indices => r.count + INDICES_OVERHEAD <= r.byte_length,
    };
    if !fits {
        return Err(ctx.error(
            format!("{p}/byteLength"),
            format!(
                "{} compressed bytes cannot hold {} elements in {:?} mode",
                r.byte_length, r.count, r.mode
            ),
        ));
    }
    Ok(())
}

impl Importer<'_> {
    /// Decodes compressed buffer view `v` (once) into a buffer slot of its own and returns
    /// that slot; `None` if the view is not compressed.
    pub(super) fn decode_compressed_view(
        &mut self,
        v: usize,
    ) -> Result<Option<usize>, ImportError> {
        let Some(Some(record)) = self.compressed.get(v).cloned() else {
            return Ok(None);
        };
        if let Some(&(_, slot)) = self.decoded_views.iter().find(|(view, _)| *view == v) {
            return Ok(Some(slot));
        }
        self.load_buffer(record.buffer)?;
        let source: &[u8] = self
            .buffers
            .get(record.buffer)
            .and_then(|b| b.as_deref())
            .unwrap_or(&[]);
        let end = record.byte_offset.checked_add(record.byte_length);
        let Some(encoded) = end
            .filter(|&end| end <= source.len() as u64)
            .and_then(|end| source.get(record.byte_offset as usize..end as usize))
        else {
            return Err(self.ctx.error(
                record.pointer.as_str(),
                format!(
                    "compressed bytes {}..{} run past the end of buffer {} ({} bytes)",
                    record.byte_offset,
                    record.byte_offset.saturating_add(record.byte_length),
                    record.buffer,
                    source.len()
                ),
            ));
        };
        let decoded = decode(encoded, &record).map_err(|why| {
            self.ctx.error(
                record.pointer.as_str(),
                format!("buffer view {v} does not decode: {why}"),
            )
        })?;
        let slot = self.buffers.len();
        self.buffers.push(Some(Cow::Owned(decoded)));
        self.decoded_views.push((v, slot));
        Ok(Some(slot))
    }
}

/// Decodes one checked record's bytes.
fn decode(encoded: &[u8], r: &CompressedView) -> Result<Vec<u8>, String> {
    let count = usize::try_from(r.count).map_err(|_| "count too large".to_owned())?;
    let failed = |e: meshopt::Error| format!("{e:?}");
    match r.mode {
        Mode::Attributes => {
            let mut bytes = decode_attributes(encoded, count, r.byte_stride as usize)?;
            apply_filter(&mut bytes, r.filter, r.byte_stride as usize);
            Ok(bytes)
        }
        Mode::Triangles if r.byte_stride == 2 => {
            let indices: Vec<u16> = meshopt::decode_index_buffer(encoded, count).map_err(failed)?;
            Ok(indices.iter().flat_map(|i| i.to_le_bytes()).collect())
        }
        Mode::Triangles => {
            let indices: Vec<u32> = meshopt::decode_index_buffer(encoded, count).map_err(failed)?;
            Ok(indices.iter().flat_map(|i| i.to_le_bytes()).collect())
        }
        Mode::Indices if r.byte_stride == 2 => {
            let indices: Vec<u16> =
                meshopt::decode_index_sequence(encoded, count).map_err(failed)?;
            Ok(indices.iter().flat_map(|i| i.to_le_bytes()).collect())
        }
        Mode::Indices => {
            let indices: Vec<u32> =
                meshopt::decode_index_sequence(encoded, count).map_err(failed)?;
            Ok(indices.iter().flat_map(|i| i.to_le_bytes()).collect())
        }
    }
}

/// One decoded element of `N` bytes: the attribute decoder takes its element size from the
/// type it decodes into.
#[derive(Clone, Copy)]
struct Element<const N: usize>([u8; N]);

impl<const N: usize> Default for Element<N> {
    fn default() -> Self {
        Self([0; N])
    }
}

fn decode_elements<const N: usize>(encoded: &[u8], count: usize) -> Result<Vec<u8>, String> {
    let elements: Vec<Element<N>> =
        meshopt::decode_vertex_buffer(encoded, count).map_err(|e| format!("{e:?}"))?;
    Ok(elements.iter().flat_map(|e| e.0).collect())
}

/// Dispatches a stride known at run time to the element type of that size.
macro_rules! decode_by_stride {
    ($encoded:expr, $count:expr, $stride:expr, [$($n:literal)*]) => {
        match $stride {
            $($n => decode_elements::<$n>($encoded, $count),)*
            other => Err(format!("byteStride {other} is not supported")),
        }
    };
}

fn decode_attributes(encoded: &[u8], count: usize, stride: usize) -> Result<Vec<u8>, String> {
    decode_by_stride!(encoded, count, stride, [
        4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108 112
        116 120 124 128 132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192 196 200
        204 208 212 216 220 224 228 232 236 240 244 248 252 256
    ])
}

/// Applies a checked filter in place (the stride was checked to suit it).
fn apply_filter(bytes: &mut [u8], filter: Filter, stride: usize) {
    match (filter, stride) {
        (Filter::None, _) => {}
        (Filter::Octahedral, 4) => {
            let mut data = to_i8x4(bytes);
            meshopt::decode_filter_oct(&mut data);
            from_i8x4(&data, bytes);
        }
        (Filter::Octahedral, _) => {
            let mut data = to_i16x4(bytes);
            meshopt::decode_filter_oct(&mut data);
            from_i16x4(&data, bytes);
        }
        (Filter::Color, 4) => {
            let mut data = to_i8x4(bytes);
            meshopt::decode_filter_color(&mut data);
            from_i8x4(&data, bytes);
        }
        (Filter::Color, _) => {
            let mut data = to_i16x4(bytes);
            meshopt::decode_filter_color(&mut data);
            from_i16x4(&data, bytes);
        }
        (Filter::Quaternion, _) => {
            let mut data = to_i16x4(bytes);
            meshopt::decode_filter_quat(&mut data);
            from_i16x4(&data, bytes);
        }
        (Filter::Exponential, _) => {
            // Each 32-bit component decodes on its own, so one component per element
            // gives the same result as the view's stride.
            let mut data: Vec<[u32; 1]> = bytes
                .chunks_exact(4)
                .map(|c| [u32::from_le_bytes([c[0], c[1], c[2], c[3]])])
                .collect();
            meshopt::decode_filter_exp(&mut data);
            for (out, [value]) in bytes.chunks_exact_mut(4).zip(data) {
                out.copy_from_slice(&value.to_le_bytes());
            }
        }
    }
}

fn to_i8x4(bytes: &[u8]) -> Vec<[i8; 4]> {
    bytes
        .chunks_exact(4)
        .map(|c| [c[0] as i8, c[1] as i8, c[2] as i8, c[3] as i8])
        .collect()
}

fn from_i8x4(data: &[[i8; 4]], bytes: &mut [u8]) {
    for (out, element) in bytes.chunks_exact_mut(4).zip(data) {
        for (b, v) in out.iter_mut().zip(element) {
            *b = *v as u8;
        }
    }
}

fn to_i16x4(bytes: &[u8]) -> Vec<[i16; 4]> {
    bytes
        .chunks_exact(8)
        .map(|c| [0, 1, 2, 3].map(|k| i16::from_le_bytes([c[2 * k], c[2 * k + 1]])))
        .collect()
}

fn from_i16x4(data: &[[i16; 4]], bytes: &mut [u8]) {
    for (out, element) in bytes.chunks_exact_mut(8).zip(data) {
        for (pair, v) in out.chunks_exact_mut(2).zip(element) {
            pair.copy_from_slice(&v.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(mode: Mode, filter: Filter, stride: u64, count: u64, len: usize) -> CompressedView {
        CompressedView {
            pointer: "/bufferViews/0/extensions/EXT_meshopt_compression".to_owned(),
            buffer: 0,
            byte_offset: 0,
            byte_length: len as u64,
            byte_stride: stride,
            count,
            mode,
            filter,
        }
    }

    #[test]
    fn attributes_of_every_stride_round_trip() {
        for stride in (4..=256).step_by(4) {
            let count = 300;
            let bytes: Vec<u8> = (0..count * stride).map(|i| (i * 7 % 251) as u8).collect();
            let chunks: Vec<Vec<u8>> = bytes.chunks(stride).map(<[u8]>::to_vec).collect();
            let encoded = encode_raw(&chunks, stride);
            let r = record(
                Mode::Attributes,
                Filter::None,
                stride as u64,
                count as u64,
                encoded.len(),
            );
            assert_eq!(decode(&encoded, &r).unwrap(), bytes, "stride {stride}");
        }
    }

    /// Encodes elements of a run-time stride with the crate's encoder (which takes its
    /// element size from the type, like the decoder).
    fn encode_raw(elements: &[Vec<u8>], stride: usize) -> Vec<u8> {
        macro_rules! by_stride {
            ([$($n:literal)*]) => {
                match stride {
                    $($n => {
                        let typed: Vec<Element<$n>> = elements
                            .iter()
                            .map(|e| Element(e.as_slice().try_into().unwrap()))
                            .collect();
                        meshopt::encode_vertex_buffer(&typed).unwrap()
                    })*
                    _ => unreachable!(),
                }
            };
        }
        by_stride!([
            4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108
            112 116 120 124 128 132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192
            196 200 204 208 212 216 220 224 228 232 236 240 244 248 252 256
        ])
    }

    /// Each triangle rotated to start at its smallest index (the winding kept).
    fn canonical(indices: &[u32]) -> Vec<[u32; 3]> {
        indices
            .chunks_exact(3)
            .map(|t| {
                let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
                [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
            })
            .collect()
    }

    #[test]
    fn index_modes_round_trip() {
        let triangles: Vec<u32> = (0..600u32).map(|i| (i * 37) % 500).collect();
        let encoded = meshopt::encode_index_buffer(&triangles, 500).unwrap();
        for stride in [2u64, 4] {
            let r = record(Mode::Triangles, Filter::None, stride, 600, encoded.len());
            let decoded = decode(&encoded, &r).unwrap();
            let read: Vec<u32> = decoded
                .chunks_exact(stride as usize)
                .map(|c| {
                    if stride == 2 {
                        u32::from(u16::from_le_bytes([c[0], c[1]]))
                    } else {
                        u32::from_le_bytes([c[0], c[1], c[2], c[3]])
                    }
                })
                .collect();
            // The triangle codec may rotate a triangle's corners (keeping its winding).
            assert_eq!(canonical(&read), canonical(&triangles));
        }
        let strip: Vec<u32> = vec![0, 1, 2, 3, 4, 5, 9, 8, 7, 1000, 2];
        let encoded = meshopt::encode_index_sequence(&strip, 1001).unwrap();
        let r = record(Mode::Indices, Filter::None, 4, 11, encoded.len());
        let decoded = decode(&encoded, &r).unwrap();
        let read: Vec<u32> = decoded
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(read, strip);
    }

    #[test]
    fn filters_decode_what_the_encoders_wrote() {
        // Octahedral, 16-bit: unit vectors come back within the filter's precision.
        let normals = [
            [0.0f32, 0.0, 1.0, 0.0],
            [0.6, -0.8, 0.0, 0.0],
            [-0.48, 0.6, -0.64, 0.0],
        ];
        let encoded: Vec<[i16; 4]> = meshopt::encode_filter_oct(&normals, 16);
        let mut bytes: Vec<u8> = encoded
            .iter()
            .flat_map(|e| e.iter().flat_map(|v| v.to_le_bytes()))
            .collect();
        apply_filter(&mut bytes, Filter::Octahedral, 8);
        for (n, c) in normals.iter().zip(to_i16x4(&bytes)) {
            for k in 0..3 {
                let got = f32::from(c[k]) / 32767.0;
                assert!((got - n[k]).abs() < 1e-3, "{got} vs {}", n[k]);
            }
        }
        // Quaternion.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let quats = [[0.0f32, 0.0, 0.0, 1.0], [h, 0.0, 0.0, h]];
        let encoded = meshopt::encode_filter_quat(&quats, 16);
        let mut bytes: Vec<u8> = encoded
            .iter()
            .flat_map(|e| e.iter().flat_map(|v| v.to_le_bytes()))
            .collect();
        apply_filter(&mut bytes, Filter::Quaternion, 8);
        for (q, c) in quats.iter().zip(to_i16x4(&bytes)) {
            for k in 0..4 {
                let got = f32::from(c[k]) / 32767.0;
                assert!((got - q[k]).abs() < 1e-3, "{got} vs {}", q[k]);
            }
        }
        // Exponential: with a 24-bit mantissa these values are exact.
        let values = [[1.5f32, -1000.25, 0.0], [1e5, 3.0, -0.125]];
        let encoded = meshopt::encode_filter_exp(&values, 24, meshopt::EncodeExpMode::Separate);
        let mut bytes: Vec<u8> = encoded
            .iter()
            .flat_map(|e| e.iter().flat_map(|v| v.to_le_bytes()))
            .collect();
        apply_filter(&mut bytes, Filter::Exponential, 12);
        let got: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(got, values.concat());
    }

    #[test]
    fn a_corrupt_stream_is_an_error_not_garbage() {
        let bytes = vec![5u8; 16 * 40];
        let chunks: Vec<Vec<u8>> = bytes.chunks(16).map(<[u8]>::to_vec).collect();
        let mut encoded = encode_raw(&chunks, 16);
        encoded.truncate(encoded.len() / 2);
        let r = record(Mode::Attributes, Filter::None, 16, 40, encoded.len());
        assert!(decode(&encoded, &r).is_err());
        let r = record(Mode::Triangles, Filter::None, 4, 30, 20);
        assert!(decode(&[0xe1; 20], &r).is_err());
    }

    #[test]
    fn the_densest_attribute_stream_is_within_the_expansion_bound() {
        // The default (newest) codec version; the wrapper only sets others unsafely.
        let zeros = vec![vec![0u8; 4]; 100_000];
        let encoded = encode_raw(&zeros, 4);
        let ratio = (zeros.len() * 4) as u64 / encoded.len() as u64;
        assert!(
            ratio <= MAX_ATTRIBUTE_EXPANSION,
            "the encoder reached {ratio}:1, above the bound"
        );
    }
}
