//! Image-space picking ids: which (node, triangle) a pixel of the select buffer shows.
//!
//! The lecture packs the id into a 24-bit RGB colour, 8 bits for the object and 16 for the
//! triangle: at most 255 objects and 65 536 triangles each, and no hierarchy. riss renders
//! into a two-channel 32-bit integer target instead ([`PickId::to_rg32`]). In both
//! encodings the value 0 in the node channel means "background", so the node is stored
//! plus one.

use crate::MathError;

/// A (node, triangle) pair as written into the select buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PickId {
    /// The node's pick index (0-based).
    pub node: u32,
    /// The triangle index within the node's mesh (0-based, file order).
    pub triangle: u32,
}

impl PickId {
    /// Largest node index the 24-bit encoding can hold (254: R = node + 1, 0 is background).
    pub const RGB24_MAX_NODE: u32 = 254;
    /// Largest triangle index the 24-bit encoding can hold (G = high byte, B = low byte).
    pub const RGB24_MAX_TRIANGLE: u32 = 0xFFFF;

    /// The lecture's 8/16 split: R = node + 1, G = triangle >> 8, B = triangle & 0xFF.
    /// Errors if either part does not fit.
    pub fn to_rgb24(self) -> Result<[u8; 3], MathError> {
        if self.node > Self::RGB24_MAX_NODE || self.triangle > Self::RGB24_MAX_TRIANGLE {
            return Err(MathError::PickIdOverflow {
                node: self.node,
                triangle: self.triangle,
            });
        }
        Ok([
            (self.node + 1) as u8,
            (self.triangle >> 8) as u8,
            self.triangle as u8,
        ])
    }

    /// Decodes [`PickId::to_rgb24`]; `None` for the background (R = 0).
    pub fn from_rgb24(rgb: [u8; 3]) -> Option<Self> {
        let node = u32::from(rgb[0]).checked_sub(1)?;
        Some(Self {
            node,
            triangle: (u32::from(rgb[1]) << 8) | u32::from(rgb[2]),
        })
    }

    /// The 32-bit integer encoding for an `Rg32Uint` target: [node + 1, triangle]. Errors
    /// only for node = u32::MAX.
    pub fn to_rg32(self) -> Result<[u32; 2], MathError> {
        let node = self.node.checked_add(1).ok_or(MathError::PickIdOverflow {
            node: self.node,
            triangle: self.triangle,
        })?;
        Ok([node, self.triangle])
    }

    /// Decodes [`PickId::to_rg32`]; `None` for the background (first channel 0).
    pub fn from_rg32(value: [u32; 2]) -> Option<Self> {
        Some(Self {
            node: value[0].checked_sub(1)?,
            triangle: value[1],
        })
    }
}
