//! Local transforms: translation, rotation, scale.

use glam::{DAffine3, DQuat, DVec3};

/// A node's transform relative to its parent: parent_from_local = T * R * S. Scale may be
/// non-uniform, negative (a mirror) or zero (collapsed; such a node cannot be picked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Translation T.
    pub translation: DVec3,
    /// Rotation R, a unit quaternion.
    pub rotation: DQuat,
    /// Scale S per local axis.
    pub scale: DVec3,
}

impl Transform {
    /// No translation, rotation or scale.
    pub const IDENTITY: Self = Self {
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
    };

    /// A pure translation.
    pub fn from_translation(translation: DVec3) -> Self {
        Self {
            translation,
            ..Self::IDENTITY
        }
    }

    /// `parent_from_local` as an affine matrix, T * R * S.
    pub fn to_affine(&self) -> DAffine3 {
        DAffine3::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// Decomposes an affine matrix into T, R, S. Exact for matrices without shear; a
    /// matrix with shear gets the nearest T * R * S.
    pub fn from_affine(matrix: &DAffine3) -> Self {
        let (scale, rotation, translation) = matrix.to_scale_rotation_translation();
        Self {
            translation,
            rotation,
            scale,
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.translation.is_finite() && self.rotation.is_finite() && self.scale.is_finite()
    }
}
