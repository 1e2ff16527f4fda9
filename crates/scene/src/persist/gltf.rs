//! The scene as glTF 2.0: binary `.glb`, or `.gltf` with the buffer embedded as base64.
//!
//! Layout, chosen so that reading the file back with [`crate::import::gltf`] gives the
//! same scene and saving that again gives the same bytes:
//! - nodes in depth-first order (parents first, siblings in order), which is the order
//!   the importer produces; scene 0 lists the roots;
//! - one glTF mesh per riss mesh, in order of first use, with one triangle primitive:
//!   POSITION, NORMAL (computed when the mesh has none) and u32 indices in triangle order, so triangle
//!   indices stay stable; its material carries the colour (double-sided);
//! - node transforms as glTF TRS in f32 (what other programs read) and, in
//!   `extras.riss.trs`, the exact f64 values [tx, ty, tz, qx, qy, qz, qw, sx, sy, sz];
//!   the importer uses them when they round to the f32 TRS (so an edit by another tool
//!   wins); `extras.riss.visible: false` for hidden nodes;
//! - JSON with sorted keys and no timestamps: the same scene always gives the same bytes.

use std::collections::HashMap;

use glam::Vec3;
use serde_json::{Value, json};

use crate::{MeshId, NodeId, Scene};

/// glTF's component type for f32.
const FLOAT: u32 = 5126;
/// glTF's component type for u32.
const UNSIGNED_INT: u32 = 5125;
/// Buffer view targets.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Appends `data` to the binary buffer as one buffer view (4-byte aligned) and returns
/// the view's index.
fn push_view(bin: &mut Vec<u8>, views: &mut Vec<Value>, data: &[u8], target: u32) -> usize {
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    views.push(
        json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len(), "target": target}),
    );
    bin.extend_from_slice(data);
    views.len() - 1
}

/// An f32 as a JSON number with the shortest decimal that reads back as the same f32
/// ("0.1", not "0.10000000149011612").
fn f32_json(value: f32) -> Value {
    let shortest: f64 = value.to_string().parse().unwrap_or(f64::from(value));
    json!(shortest)
}

fn f32s_json(values: &[f32]) -> Value {
    Value::Array(values.iter().map(|&v| f32_json(v)).collect())
}

fn vec3_bytes(values: &[Vec3]) -> Vec<u8> {
    values
        .iter()
        .flat_map(|v| v.to_array())
        .flat_map(f32::to_le_bytes)
        .collect()
}

/// Normals for the file: glTF requires unit length; rescale the (rare) ones that are not,
/// and replace zero or non-finite ones by +Z.
fn unit_normals(normals: &[Vec3]) -> Vec<Vec3> {
    normals
        .iter()
        .map(|n| {
            if (n.length() - 1.0).abs() < 1e-4 {
                *n
            } else {
                n.try_normalize().unwrap_or(Vec3::Z)
            }
        })
        .collect()
}

/// The glTF JSON document and its binary buffer.
fn document(scene: &Scene) -> Result<(Value, Vec<u8>), String> {
    let order = scene.depth_first();
    let index_of: HashMap<NodeId, usize> = order
        .iter()
        .enumerate()
        .map(|(i, &(id, _))| (id, i))
        .collect();
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut materials = Vec::new();
    let mut mesh_index: HashMap<MeshId, usize> = HashMap::new();
    let mut nodes = Vec::with_capacity(order.len());
    for &(id, _) in &order {
        let node = scene.node(id).expect("depth_first lists live nodes");
        let mut out = serde_json::Map::new();
        out.insert("name".into(), json!(node.name()));
        let children: Vec<usize> = node.children().iter().map(|c| index_of[c]).collect();
        if !children.is_empty() {
            out.insert("children".into(), json!(children));
        }
        if let Some(mesh_id) = node.mesh()
            && let Some(mesh) = scene.mesh(mesh_id)
            && mesh.triangle_count() > 0
        {
            let index = match mesh_index.get(&mesh_id) {
                Some(&i) => i,
                None => {
                    let positions = mesh.positions();
                    if positions.len() > u32::MAX as usize
                        || mesh.triangle_count() > (u32::MAX / 3) as usize
                    {
                        return Err(format!(
                            "mesh {:?} is too large for glTF's u32 counts",
                            mesh.name()
                        ));
                    }
                    let min = positions.iter().fold(Vec3::INFINITY, |a, &p| a.min(p));
                    let max = positions.iter().fold(Vec3::NEG_INFINITY, |a, &p| a.max(p));
                    let view =
                        push_view(&mut bin, &mut views, &vec3_bytes(positions), ARRAY_BUFFER);
                    accessors.push(json!({
                        "bufferView": view, "componentType": FLOAT, "count": positions.len(),
                        "type": "VEC3", "min": f32s_json(&min.to_array()), "max": f32s_json(&max.to_array()),
                    }));
                    let mut attributes = serde_json::Map::new();
                    attributes.insert("POSITION".into(), json!(accessors.len() - 1));
                    // Always write normals: the importer computes missing ones, so a file
                    // without them would not read back to the same bytes.
                    let normals = match mesh.normals() {
                        Some(normals) => unit_normals(normals),
                        None => {
                            crate::compute_vertex_normals(positions, &mesh.triangles().concat())
                        }
                    };
                    let view = push_view(&mut bin, &mut views, &vec3_bytes(&normals), ARRAY_BUFFER);
                    accessors.push(json!({"bufferView": view, "componentType": FLOAT, "count": normals.len(), "type": "VEC3"}));
                    attributes.insert("NORMAL".into(), json!(accessors.len() - 1));
                    let indices: Vec<u8> = mesh
                        .triangles()
                        .iter()
                        .flatten()
                        .flat_map(|i| i.to_le_bytes())
                        .collect();
                    let view = push_view(&mut bin, &mut views, &indices, ELEMENT_ARRAY_BUFFER);
                    accessors.push(json!({
                        "bufferView": view, "componentType": UNSIGNED_INT,
                        "count": mesh.triangle_count() * 3, "type": "SCALAR",
                    }));
                    let color = mesh.color().map(|c| {
                        if c.is_finite() {
                            c.clamp(0.0, 1.0)
                        } else {
                            1.0
                        }
                    });
                    materials.push(json!({
                        "name": mesh.name(),
                        "pbrMetallicRoughness": {"baseColorFactor": f32s_json(&color), "metallicFactor": 0.0, "roughnessFactor": 1.0},
                        "doubleSided": true,
                    }));
                    meshes.push(json!({
                        "name": mesh.name(),
                        "primitives": [{"attributes": attributes, "indices": accessors.len() - 1, "material": materials.len() - 1, "mode": 4}],
                    }));
                    mesh_index.insert(mesh_id, meshes.len() - 1);
                    meshes.len() - 1
                }
            };
            out.insert("mesh".into(), json!(index));
        }
        let t = node.local_transform();
        out.insert(
            "translation".into(),
            f32s_json(&t.translation.as_vec3().to_array()),
        );
        out.insert(
            "rotation".into(),
            f32s_json(&t.rotation.as_quat().to_array()),
        );
        out.insert("scale".into(), f32s_json(&t.scale.as_vec3().to_array()));
        let mut riss = serde_json::Map::new();
        let exact: Vec<f64> = t
            .translation
            .to_array()
            .into_iter()
            .chain(t.rotation.to_array())
            .chain(t.scale.to_array())
            .collect();
        riss.insert("trs".into(), json!(exact));
        if !node.visible() {
            riss.insert("visible".into(), json!(false));
        }
        out.insert("extras".into(), json!({"riss": riss}));
        nodes.push(Value::Object(out));
    }
    let roots: Vec<usize> = scene.roots().iter().map(|r| index_of[r]).collect();
    let mut root = serde_json::Map::new();
    root.insert(
        "asset".into(),
        json!({"version": "2.0", "generator": "riss"}),
    );
    root.insert("scene".into(), json!(0));
    root.insert("scenes".into(), json!([{"nodes": roots}]));
    if !nodes.is_empty() {
        root.insert("nodes".into(), Value::Array(nodes));
    }
    if !meshes.is_empty() {
        root.insert("meshes".into(), Value::Array(meshes));
        root.insert("materials".into(), Value::Array(materials));
        root.insert("accessors".into(), Value::Array(accessors));
        root.insert("bufferViews".into(), Value::Array(views));
        root.insert("buffers".into(), json!([{"byteLength": bin.len()}]));
    }
    Ok((Value::Object(root), bin))
}

/// The scene as a binary glTF (`.glb`) file: header, JSON chunk (padded with spaces),
/// BIN chunk (padded with zeros).
pub fn to_glb(scene: &Scene) -> Result<Vec<u8>, String> {
    let (document, mut bin) = document(scene)?;
    let mut json = serde_json::to_vec(&document).map_err(|e| e.to_string())?;
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json.len() + bin_chunk;
    let total = u32::try_from(total)
        .map_err(|_| "the scene is larger than a .glb can hold (4 GiB)".to_string())?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

/// The scene as a `.gltf` JSON file with the buffer embedded as a base64 data URI.
pub fn to_gltf_embedded(scene: &Scene) -> Result<Vec<u8>, String> {
    let (mut document, bin) = document(scene)?;
    if let Some(buffers) = document.get_mut("buffers").and_then(Value::as_array_mut)
        && let Some(buffer) = buffers.first_mut()
    {
        buffer["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64(&bin)
        ));
    }
    let mut text = serde_json::to_vec_pretty(&document).map_err(|e| e.to_string())?;
    text.push(b'\n');
    Ok(text)
}

/// Standard base64 with padding (RFC 4648).
fn base64(data: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }
}
