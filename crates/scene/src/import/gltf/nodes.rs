//! Node transforms and visibility: TRS converted exactly from f32 (or riss's own exact
//! f64 copy in `extras`), matrices decomposed with a warning on shear, and riss's
//! visibility flag read from `extras`.

use glam::{DMat4, DQuat, DVec3, DVec4};
use gltf::json;

use super::Ctx;
use crate::import::ImportError;

/// Relative tolerance for "this matrix is a TRS": a decomposed matrix whose recomposition
/// differs by more than this (relative to the largest entry of its 3x3 part) has shear.
const SHEAR_TOLERANCE: f64 = 1e-5;

/// How far from unit length a node rotation may be before it is normalized (with a
/// warning). Exporters write quaternions in f32 with 6 to 9 digits, so they are never
/// exactly unit; within this they are used as they are.
const UNIT_QUATERNION_TOLERANCE: f64 = 1e-4;

/// A node's local transform, converted exactly from f32 for TRS, decomposed for matrices.
pub(super) fn node_transform(
    ctx: &mut Ctx,
    index: usize,
    node: &json::Node,
) -> Result<(DVec3, DQuat, DVec3), ImportError> {
    let node_ptr = format!("/nodes/{index}");
    if let Some(matrix) = node.matrix {
        if node.translation.is_some() || node.rotation.is_some() || node.scale.is_some() {
            ctx.warn(
                &node_ptr,
                "node has both a matrix and translation/rotation/scale; the matrix was used",
            );
        }
        if let Some(k) = matrix.iter().position(|v| !v.is_finite()) {
            return Err(ctx.error(
                format!("{node_ptr}/matrix/{k}"),
                format!("matrix element is {}; it must be finite", matrix[k]),
            ));
        }
        return Ok(decompose(ctx, &node_ptr, &matrix));
    }

    let translation = node.translation.unwrap_or([0.0; 3]);
    let rotation = node.rotation.unwrap_or_default().0;
    let scale = node.scale.unwrap_or([1.0; 3]);
    for (field, values) in [
        ("translation", &translation[..]),
        ("rotation", &rotation[..]),
        ("scale", &scale[..]),
    ] {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(ctx.error(
                format!("{node_ptr}/{field}/{k}"),
                format!("{field} element is {}; it must be finite", values[k]),
            ));
        }
    }
    // riss writes the exact f64 transform beside the f32 one; use it when it still
    // rounds to what the file says (another tool that edited the node wins otherwise).
    if let Some(exact) = exact_trs(node) {
        let rounds_to =
            |values: &[f64], file: &[f32]| values.iter().zip(file).all(|(&v, &f)| v as f32 == f);
        if rounds_to(&exact[0..3], &translation)
            && rounds_to(&exact[3..7], &rotation)
            && rounds_to(&exact[7..10], &scale)
        {
            let rotation = DQuat::from_xyzw(exact[3], exact[4], exact[5], exact[6]);
            if (rotation.length() - 1.0).abs() <= UNIT_QUATERNION_TOLERANCE {
                return Ok((
                    DVec3::new(exact[0], exact[1], exact[2]),
                    rotation,
                    DVec3::new(exact[7], exact[8], exact[9]),
                ));
            }
        }
    }
    let translation = DVec3::from_array(translation.map(f64::from));
    let scale = DVec3::from_array(scale.map(f64::from));
    let [x, y, z, w] = rotation.map(f64::from);
    let mut rotation = DQuat::from_xyzw(x, y, z, w);
    let length = rotation.length();
    if length == 0.0 {
        return Err(ctx.error(
            format!("{node_ptr}/rotation"),
            "rotation is the zero quaternion, which is no rotation",
        ));
    }
    if (length - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
        ctx.warn(
            &format!("{node_ptr}/rotation"),
            format!("rotation quaternion has length {length}; normalized"),
        );
        rotation /= length;
    }
    Ok((translation, rotation, scale))
}

/// Decomposes a column-major glTF matrix into translation, rotation and scale; warns when
/// the matrix is not exactly a TRS (shear, projection, or singular).
fn decompose(ctx: &mut Ctx, node_ptr: &str, matrix: &[f32; 16]) -> (DVec3, DQuat, DVec3) {
    let m = DMat4::from_cols_array(&matrix.map(f64::from));
    let (scale, rotation, translation) = m.to_scale_rotation_translation();
    let length = rotation.length();
    if !(rotation.is_finite() && scale.is_finite() && length > 0.0 && length.is_finite())
        || scale.cmpeq(DVec3::ZERO).any()
    {
        // A singular matrix has no rotation to recover; keep the axis lengths.
        let scale = DVec3::new(
            m.x_axis.truncate().length(),
            m.y_axis.truncate().length(),
            m.z_axis.truncate().length(),
        );
        ctx.warn(
            &format!("{node_ptr}/matrix"),
            "matrix is singular; its rotation cannot be recovered, identity used",
        );
        return (translation, DQuat::IDENTITY, scale);
    }
    // With shear the normalized columns are not orthonormal and the quaternion is not
    // quite unit; make it unit so the node's rotation is a rotation.
    let rotation = rotation / length;
    let back = DMat4::from_scale_rotation_translation(scale, rotation, translation);
    let columns = [m.x_axis, m.y_axis, m.z_axis];
    let back_columns = [back.x_axis, back.y_axis, back.z_axis];
    let largest = columns
        .iter()
        .map(|c| c.truncate().abs().max_element())
        .fold(0.0, f64::max);
    let linear_error = columns
        .iter()
        .zip(&back_columns)
        .map(|(a, b)| (a.truncate() - b.truncate()).abs().max_element())
        .fold(0.0, f64::max);
    let projective_error = (m.row(3) - DVec4::W).abs().max_element();
    if linear_error > SHEAR_TOLERANCE * largest || projective_error > SHEAR_TOLERANCE {
        ctx.warn(
            &format!("{node_ptr}/matrix"),
            format!(
                "matrix has shear or projection and is not a translation * rotation * scale; \
                 its decomposition was kept, which differs by up to {:.3e}",
                linear_error.max(projective_error)
            ),
        );
    }
    (translation, rotation, scale)
}

/// Reads the exact transform riss saves in `extras.riss.trs` (ten finite numbers:
/// translation, rotation xyzw, scale), if present and well-formed.
fn exact_trs(node: &json::Node) -> Option<[f64; 10]> {
    let raw = node.extras.as_ref()?;
    let value: json::Value = json::deserialize::from_str(raw.get()).ok()?;
    let list = value.get("riss")?.get("trs")?.as_array()?;
    if list.len() != 10 {
        return None;
    }
    let mut out = [0.0; 10];
    for (slot, item) in out.iter_mut().zip(list) {
        *slot = item.as_f64().filter(|v| v.is_finite())?;
    }
    Some(out)
}

/// Reads `{"riss": {"visible": false}}` from a node's extras (glTF has no visibility).
pub(super) fn node_visible(ctx: &mut Ctx, index: usize, node: &json::Node) -> bool {
    let Some(raw) = &node.extras else {
        return true;
    };
    let pointer = format!("/nodes/{index}/extras/riss/visible");
    // serde_json's recursion limit keeps deeply nested extras from overflowing the stack.
    let value: json::Value = match json::deserialize::from_str(raw.get()) {
        Ok(value) => value,
        Err(_) => return true,
    };
    match value.get("riss").and_then(|riss| riss.get("visible")) {
        None => true,
        Some(json::Value::Bool(visible)) => *visible,
        Some(other) => {
            ctx.warn(
                &pointer,
                format!("{other} is not true or false; the node is shown"),
            );
            true
        }
    }
}
