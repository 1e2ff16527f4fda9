//! The error type of riss-math.

/// Why a math construction was refused. Each variant is a degenerate input that has no
/// meaningful answer (rather than an answer full of NaN).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MathError {
    /// `look_at` was given an eye equal to the centre: there is no view direction.
    #[error("eye and center coincide: no view direction")]
    EyeAtCenter,
    /// `look_at` was given an up vector parallel to the view direction (or zero).
    #[error("up vector is zero or parallel to the view direction")]
    UpParallelToView,
    /// A direction vector was zero, or not finite.
    #[error("direction is zero or not finite")]
    DegenerateDirection,
    /// A point or scalar input was NaN or infinite.
    #[error("input is not finite")]
    NonFinite,
    /// Three points given for a plane or triangle are collinear (or coincide).
    #[error("points are collinear: no plane")]
    CollinearPoints,
    /// Projection parameters that give a singular or inverted matrix.
    #[error("invalid projection: {0}")]
    InvalidProjection(&'static str),
    /// A viewport with zero or negative size.
    #[error("viewport has no area")]
    EmptyViewport,
    /// A matrix that cannot be inverted.
    #[error("matrix is not invertible")]
    SingularMatrix,
    /// A pick id does not fit the bits of the chosen encoding.
    #[error("pick id (node {node}, triangle {triangle}) does not fit the encoding")]
    PickIdOverflow {
        /// Node part of the id.
        node: u32,
        /// Triangle part of the id.
        triangle: u32,
    },
}
