//! Accessors: typed views of buffer bytes. Every count is checked against the limits
//! before anything is allocated, and every byte range against its buffer view and buffer
//! before it is read; sparse substitutions are applied on top of the dense part.

use std::borrow::Cow;

use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

use super::importer::{DRACO, Importer};
use super::{MAX_ELEMENTS, MAX_ZERO_FILLED_ELEMENTS};
use crate::import::ImportError;

/// The decoded data of one accessor element kind riss reads.
#[derive(Clone, Copy)]
enum Want {
    /// Float VEC3 (POSITION, NORMAL).
    Vec3,
    /// Unsigned SCALAR (indices).
    Index,
}

impl Importer<'_> {
    /// The `count` an accessor declares (0 for an index out of range, which reading it
    /// reports).
    pub(super) fn declared_count(&self, accessor: usize) -> u64 {
        self.root.accessors.get(accessor).map_or(0, |a| a.count.0)
    }

    /// Reads a VEC3 accessor (POSITION, NORMAL) as floats; `used_at` is the pointer of
    /// the attribute that names it, for messages.
    ///
    /// Besides FLOAT, the integer types of KHR_mesh_quantization are read: normalized ones
    /// are mapped to [0, 1] or [-1, 1] as glTF defines (3.11), others are converted as
    /// they are, and the node transforms that dequantize them are kept as the file has
    /// them.
    pub(super) fn read_vec3(
        &mut self,
        accessor: usize,
        used_at: &str,
    ) -> Result<Vec<[f32; 3]>, ImportError> {
        let normalized = self
            .root
            .accessors
            .get(accessor)
            .is_some_and(|a| a.normalized);
        self.read_accessor(accessor, used_at, Want::Vec3, |component, e| {
            let size = component.size();
            [0, 1, 2].map(|k| {
                e.get(size * k..size * (k + 1))
                    .map_or(0.0, |bytes| decode_component(component, normalized, bytes))
            })
        })
    }

    /// Reads an unsigned SCALAR accessor (indices).
    pub(super) fn read_indices(
        &mut self,
        accessor: usize,
        used_at: &str,
    ) -> Result<Vec<u32>, ImportError> {
        self.read_accessor(accessor, used_at, Want::Index, decode_index)
    }

    /// Reads every element of an accessor (dense part and sparse substitutions), checking
    /// its type, its count against [`MAX_ELEMENTS`], and every byte range against its
    /// buffer view and buffer before reading.
    fn read_accessor<T: Copy + Default>(
        &mut self,
        a: usize,
        used_at: &str,
        want: Want,
        decode: impl Fn(ComponentType, &[u8]) -> T,
    ) -> Result<Vec<T>, ImportError> {
        let acc_ptr = format!("/accessors/{a}");
        let Some(accessor) = self.root.accessors.get(a) else {
            return Err(self
                .ctx
                .error(used_at, format!("accessor index {a} is out of range")));
        };
        let (Checked::Valid(component), Checked::Valid(ty)) =
            (accessor.component_type, accessor.type_)
        else {
            return Err(self.ctx.error(acc_ptr, "invalid componentType or type"));
        };
        let component = component.0;
        let type_ok = match want {
            Want::Vec3 => {
                ty == Type::Vec3
                    && matches!(
                        component,
                        ComponentType::F32
                            | ComponentType::I8
                            | ComponentType::U8
                            | ComponentType::I16
                            | ComponentType::U16
                    )
            }
            Want::Index => {
                ty == Type::Scalar
                    && matches!(
                        component,
                        ComponentType::U8 | ComponentType::U16 | ComponentType::U32
                    )
            }
        };
        if !type_ok {
            let expected = match want {
                Want::Vec3 => "FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT VEC3",
                Want::Index => "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT SCALAR",
            };
            return Err(self.ctx.error(
                used_at,
                format!("accessor {a} is {component:?} {ty:?}, expected {expected}"),
            ));
        }
        let count = accessor.count.0;
        if count > MAX_ELEMENTS as u64 {
            return Err(self.ctx.error(
                format!("{acc_ptr}/count"),
                format!("count {count} exceeds the limit of {MAX_ELEMENTS} elements"),
            ));
        }
        let count = count as usize;
        // Only SCALAR and VEC3 are read, so no matrix column padding applies.
        let element = component.size() * ty.multiplicity();
        let dense_view = accessor.buffer_view.map(|v| v.value());
        if dense_view.is_none() && count > MAX_ZERO_FILLED_ELEMENTS {
            return Err(self.ctx.error(
                format!("{acc_ptr}/count"),
                format!(
                    "count {count} exceeds the limit of {MAX_ZERO_FILLED_ELEMENTS} elements for \
                     an accessor without a bufferView (all zeros but for its sparse values)"
                ),
            ));
        }
        // A Draco-compressed primitive's accessors have no bufferView either; reading them
        // as zeros would be silently wrong geometry.
        if dense_view.is_none() && accessor.sparse.is_none() && self.uses_extension(DRACO) {
            return Err(self.ctx.error(
                used_at,
                format!(
                    "accessor {a} has no bufferView and the file uses {DRACO}: its data is \
                     probably Draco-compressed, and riss does not decode {DRACO}"
                ),
            ));
        }
        let dense_offset = accessor.byte_offset.map_or(0, |o| o.0);
        let sparse = accessor.sparse.as_ref().map(|s| {
            (
                s.count.0,
                s.indices.buffer_view.value(),
                s.indices.byte_offset.0,
                s.indices.component_type,
                s.values.buffer_view.value(),
                s.values.byte_offset.0,
            )
        });

        let mut out: Vec<T>;
        if let Some(v) = dense_view {
            let stride = match self
                .root
                .buffer_views
                .get(v)
                .and_then(|view| view.byte_stride)
            {
                Some(stride) if stride.0 < element => {
                    return Err(self.ctx.error(
                        format!("/bufferViews/{v}/byteStride"),
                        format!(
                            "byteStride {} is smaller than the {element}-byte elements of \
                             accessor {a}",
                            stride.0
                        ),
                    ));
                }
                Some(stride) => stride.0,
                None => element,
            };
            let (b, bytes) = self.load_view(v)?;
            let view = slice(&self.buffers, b, bytes);
            let needed = if count == 0 {
                Some(0)
            } else {
                (stride as u64)
                    .checked_mul(count as u64 - 1)
                    .and_then(|n| n.checked_add(element as u64))
                    .and_then(|n| n.checked_add(dense_offset))
            };
            match needed {
                Some(needed) if needed <= view.len() as u64 => {}
                _ => {
                    return Err(self.ctx.error(
                        acc_ptr,
                        format!(
                            "{count} elements of {element} bytes (stride {stride}) from \
                             byteOffset {dense_offset} run past the end of buffer view {v} \
                             ({} bytes); used by {used_at}",
                            view.len()
                        ),
                    ));
                }
            }
            let start = dense_offset as usize;
            out = Vec::with_capacity(count);
            for i in 0..count {
                let at = start + i * stride;
                out.push(decode(component, &view[at..at + element]));
            }
        } else {
            // Without a buffer view the dense part is zeros (only valid with sparse).
            out = vec![T::default(); count];
        }

        if let Some((sparse_count, iv, io, icomp, vv, vo)) = sparse {
            let sparse_ptr = format!("{acc_ptr}/sparse");
            if sparse_count > count as u64 {
                return Err(self.ctx.error(
                    format!("{sparse_ptr}/count"),
                    format!("sparse count {sparse_count} exceeds the accessor count {count}"),
                ));
            }
            let sparse_count = sparse_count as usize;
            let Checked::Valid(icomp) = icomp else {
                return Err(self.ctx.error(
                    format!("{sparse_ptr}/indices/componentType"),
                    "invalid componentType",
                ));
            };
            let icomp = icomp.0;
            let targets: Vec<usize> = {
                let (b, bytes) = self.load_view(iv)?;
                let view = slice(&self.buffers, b, bytes);
                let bytes = range(io, sparse_count, icomp.size(), view.len()).ok_or_else(|| {
                    self.ctx.error(
                        format!("{sparse_ptr}/indices"),
                        format!(
                            "{sparse_count} sparse indices from byteOffset {io} run past the \
                             end of buffer view {iv} ({} bytes)",
                            view.len()
                        ),
                    )
                })?;
                view[bytes]
                    .chunks_exact(icomp.size())
                    .map(|e| decode_index(icomp, e) as usize)
                    .collect()
            };
            if let Some((k, &t)) = targets.iter().enumerate().find(|(_, t)| **t >= count) {
                return Err(self.ctx.error(
                    format!("{sparse_ptr}/indices"),
                    format!("sparse index {k} is {t}, but the accessor has {count} elements"),
                ));
            }
            let (b, bytes) = self.load_view(vv)?;
            let view = slice(&self.buffers, b, bytes);
            let bytes = range(vo, sparse_count, element, view.len()).ok_or_else(|| {
                self.ctx.error(
                    format!("{sparse_ptr}/values"),
                    format!(
                        "{sparse_count} sparse values from byteOffset {vo} run past the end \
                         of buffer view {vv} ({} bytes)",
                        view.len()
                    ),
                )
            })?;
            for (&t, e) in targets.iter().zip(view[bytes].chunks_exact(element)) {
                out[t] = decode(component, e);
            }
        }
        Ok(out)
    }

    /// Loads the buffer of buffer view `v` and returns its index and the view's byte
    /// range in it, checked against the buffer's length. (A range, not a slice, so that
    /// the caller can borrow the buffer and the error context side by side.)
    fn load_view(&mut self, v: usize) -> Result<(usize, std::ops::Range<usize>), ImportError> {
        if let Some(slot) = self.decode_compressed_view(v)? {
            let length = self
                .buffers
                .get(slot)
                .and_then(|d| d.as_deref())
                .map_or(0, <[u8]>::len);
            return Ok((slot, 0..length));
        }
        let Some(view) = self.root.buffer_views.get(v) else {
            return Err(self.ctx.error(
                format!("/bufferViews/{v}"),
                "buffer view index out of range",
            ));
        };
        let (b, offset, length) = (
            view.buffer.value(),
            view.byte_offset.map_or(0, |o| o.0),
            view.byte_length.0,
        );
        self.load_buffer(b)?;
        let data: &[u8] = self
            .buffers
            .get(b)
            .and_then(|d| d.as_deref())
            .unwrap_or(&[]);
        match offset.checked_add(length) {
            Some(end) if end <= data.len() as u64 => Ok((b, offset as usize..end as usize)),
            _ => Err(self.ctx.error(
                format!("/bufferViews/{v}"),
                format!(
                    "bytes {offset}..{} run past the end of buffer {b} ({} bytes)",
                    offset.saturating_add(length),
                    data.len()
                ),
            )),
        }
    }
}

/// Bytes `bytes` of loaded buffer `b` (empty if either is out of range, which the callers'
/// checks rule out).
fn slice<'s>(
    buffers: &'s [Option<Cow<'_, [u8]>>],
    b: usize,
    bytes: std::ops::Range<usize>,
) -> &'s [u8] {
    buffers
        .get(b)
        .and_then(|d| d.as_deref())
        .and_then(|d| d.get(bytes))
        .unwrap_or(&[])
}

/// The byte range of `count` tightly packed `size`-byte elements from `offset`, if it fits
/// in `len` bytes.
fn range(offset: u64, count: usize, size: usize, len: usize) -> Option<std::ops::Range<usize>> {
    let end = (count as u64)
        .checked_mul(size as u64)?
        .checked_add(offset)?;
    (end <= len as u64).then_some(offset as usize..end as usize)
}

fn decode_index(component: ComponentType, e: &[u8]) -> u32 {
    match (component, e) {
        (ComponentType::U8, [a, ..]) => u32::from(*a),
        (ComponentType::U16, [a, b, ..]) => u32::from(u16::from_le_bytes([*a, *b])),
        (_, [a, b, c, d, ..]) => u32::from_le_bytes([*a, *b, *c, *d]),
        _ => 0,
    }
}

/// One little-endian component as f32: normalized integers as glTF 3.11 defines them
/// (signed ones clamped at -1, since e.g. -128 / 127 is below it), others by value.
fn decode_component(component: ComponentType, normalized: bool, e: &[u8]) -> f32 {
    let scale = |value: f32, max: f32| {
        if normalized {
            (value / max).max(-1.0)
        } else {
            value
        }
    };
    match (component, e) {
        (ComponentType::I8, [a, ..]) => scale(f32::from(*a as i8), 127.0),
        (ComponentType::U8, [a, ..]) => scale(f32::from(*a), 255.0),
        (ComponentType::I16, [a, b, ..]) => scale(f32::from(i16::from_le_bytes([*a, *b])), 32767.0),
        (ComponentType::U16, [a, b, ..]) => scale(f32::from(u16::from_le_bytes([*a, *b])), 65535.0),
        (ComponentType::F32, [a, b, c, d, ..]) => f32::from_le_bytes([*a, *b, *c, *d]),
        _ => 0.0,
    }
}
