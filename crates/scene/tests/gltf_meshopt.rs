//! EXT_meshopt_compression: files written by gltfpack decode to the same geometry as their
//! uncompressed twins, and broken compression records or streams are errors naming the
//! buffer view, never a panic or wrong geometry.

use std::path::{Path, PathBuf};

use riss_scene::import::gltf::import_gltf_bytes;
use riss_scene::import::{ImportError, ImportedScene, import_file};
use serde_json::Value;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gltf-meshopt")
        .join(name)
}

fn load(name: &str) -> ImportedScene {
    import_file(&data(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// The JSON and BIN chunks of a GLB.
fn split(glb: &[u8]) -> (Value, Vec<u8>) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = u32::from_le_bytes(glb[bin_at..bin_at + 4].try_into().unwrap()) as usize;
    (json, glb[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

/// A GLB from a JSON document and a BIN chunk.
fn join(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Each triangle rotated to start at its smallest index, winding kept: the triangle codec
/// may rotate corners, which changes no triangle.
fn canonical(indices: &[u32]) -> Vec<[u32; 3]> {
    indices
        .chunks_exact(3)
        .map(|t| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        })
        .collect()
}

fn meshopt_glb() -> (Value, Vec<u8>) {
    split(&std::fs::read(data("rabbit_meshopt.glb")).unwrap())
}

fn import_err(json: &Value, bin: &[u8]) -> (String, String) {
    match import_gltf_bytes(Path::new("edited.glb"), &join(json, bin), None) {
        Ok(scene) => panic!("expected an error, got {} meshes", scene.meshes.len()),
        Err(ImportError::Gltf {
            pointer, message, ..
        }) => (pointer, message),
        Err(other) => panic!("not a glTF error: {other}"),
    }
}

#[test]
fn compressed_files_decode_to_their_uncompressed_twins_exactly() {
    for (compressed, plain) in [
        ("rabbit_meshopt.glb", "rabbit_quantized.glb"),
        ("groups_meshopt.glb", "groups_quantized.glb"),
    ] {
        let (a, b) = (load(compressed), load(plain));
        assert!(a.warnings.is_empty(), "{compressed}: {:?}", a.warnings);
        assert_eq!(a.meshes.len(), b.meshes.len(), "{compressed}");
        assert!(!a.meshes.is_empty());
        for (ma, mb) in a.meshes.iter().zip(&b.meshes) {
            assert!(!ma.indices.is_empty());
            assert_eq!(ma.positions, mb.positions, "{compressed}: {}", ma.name);
            assert_eq!(
                canonical(&ma.indices),
                canonical(&mb.indices),
                "{compressed}: {}",
                ma.name
            );
            assert_eq!(ma.normals, mb.normals, "{compressed}: {}", ma.name);
        }
        assert_eq!(a.nodes.len(), b.nodes.len());
        for (na, nb) in a.nodes.iter().zip(&b.nodes) {
            assert_eq!(
                (na.translation, na.rotation, na.scale, na.mesh),
                (nb.translation, nb.rotation, nb.scale, nb.mesh)
            );
        }
    }
}

#[test]
fn exponential_filter_decodes_to_the_uncompressed_floats() {
    // Positions through the exponential filter; the twin stores the same floats rounded to
    // gltfpack's default 14-bit mantissa, and the filter keeps them within that precision
    // (an exponent shared per component can cost small values a few bits).
    let a = load("rabbit_meshopt_exp.glb");
    let b = load("rabbit_float.glb");
    let (ma, mb) = (&a.meshes[0], &b.meshes[0]);
    assert_eq!(canonical(&ma.indices), canonical(&mb.indices));
    assert_eq!(ma.positions.len(), mb.positions.len());
    let extent = mb
        .positions
        .iter()
        .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
    for (pa, pb) in ma.positions.iter().zip(&mb.positions) {
        assert!(
            (*pa - *pb).abs().max_element() <= extent / 8192.0,
            "{pa} vs {pb}"
        );
    }
    assert_eq!(ma.normals, mb.normals);
}

#[test]
fn octahedral_normals_agree_with_the_surface() {
    // Normals through the octahedral filter (8 bits): unit length, and on the side of the
    // surface the triangles around each vertex face.
    let scene = load("rabbit_meshopt_oct.glb");
    let mesh = &scene.meshes[0];
    let normals = mesh.normals.as_ref().expect("the file has normals");
    let mut around = vec![glam::Vec3::ZERO; mesh.positions.len()];
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
        let face = (b - a).cross(c - a);
        for &i in t {
            around[i as usize] += face;
        }
    }
    let mut agreeing = 0;
    for (n, f) in normals.iter().zip(&around) {
        assert!((n.length() - 1.0).abs() < 0.02, "{n}");
        if n.dot(f.normalize_or_zero()) > 0.5 {
            agreeing += 1;
        }
    }
    // Seams and creases split normals, so not every vertex agrees with the average.
    assert!(
        agreeing * 10 >= normals.len() * 9,
        "{agreeing} of {}",
        normals.len()
    );
}

#[test]
fn a_count_the_compressed_bytes_cannot_hold_is_refused_before_decoding() {
    let (mut json, bin) = meshopt_glb();
    // Index data: 3756 indices claimed as 30 million.
    let ext = &mut json["bufferViews"][2]["extensions"]["EXT_meshopt_compression"];
    ext["count"] = 30_000_000.into();
    json["bufferViews"][2]["byteLength"] = 60_000_000.into();
    let (pointer, message) = import_err(&json, &bin);
    assert_eq!(
        pointer,
        "/bufferViews/2/extensions/EXT_meshopt_compression/byteLength"
    );
    assert!(message.contains("cannot hold"), "{message}");
}

#[test]
fn a_decoded_size_other_than_the_views_length_is_refused() {
    let (mut json, bin) = meshopt_glb();
    json["bufferViews"][0]["byteLength"] = 5400.into();
    let (pointer, message) = import_err(&json, &bin);
    assert_eq!(pointer, "/bufferViews/0/byteLength");
    assert!(
        message.contains("count 676 times byteStride 8"),
        "{message}"
    );
}

#[test]
fn rules_of_the_extension_are_checked() {
    let cases: [(&str, usize, Value, &str); 4] = [
        ("filter", 2, "OCTAHEDRAL".into(), "/filter"),
        ("byteStride", 0, 6.into(), "/byteStride"),
        ("mode", 0, "ZIP".into(), "/mode"),
        ("count", 2, 3755.into(), "/count"),
    ];
    for (key, view, value, at) in cases {
        let (mut json, bin) = meshopt_glb();
        json["bufferViews"][view]["extensions"]["EXT_meshopt_compression"][key] = value;
        let (pointer, message) = import_err(&json, &bin);
        assert_eq!(
            pointer,
            format!("/bufferViews/{view}/extensions/EXT_meshopt_compression{at}"),
            "{key}: {message}"
        );
    }
}

#[test]
fn compressed_bytes_outside_their_buffer_are_refused() {
    let (mut json, bin) = meshopt_glb();
    json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteOffset"] =
        (bin.len() as u64).into();
    let (pointer, message) = import_err(&json, &bin);
    assert_eq!(pointer, "/bufferViews/1/extensions/EXT_meshopt_compression");
    assert!(
        message.contains("run past the end of buffer 0"),
        "{message}"
    );
}

#[test]
fn a_truncated_stream_is_an_error_naming_the_view() {
    let (mut json, bin) = meshopt_glb();
    let ext = &mut json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"];
    let length = ext["byteLength"].as_u64().unwrap();
    ext["byteLength"] = (length / 2).into();
    let (pointer, message) = import_err(&json, &bin);
    assert_eq!(pointer, "/bufferViews/0/extensions/EXT_meshopt_compression");
    assert!(message.contains("does not decode"), "{message}");
}

#[test]
fn corrupted_streams_never_panic_or_index_out_of_range() {
    let (json, bin) = meshopt_glb();
    // Every 7th byte of the compressed data, flipped in turn: each import either fails with
    // a glTF error or yields triangles whose indices are in range.
    let mut loaded = 0;
    for at in (0..bin.len()).step_by(7) {
        let mut broken = bin.clone();
        broken[at] ^= 0x5a;
        match import_gltf_bytes(Path::new("broken.glb"), &join(&json, &broken), None) {
            Ok(scene) => {
                loaded += 1;
                for mesh in &scene.meshes {
                    assert!(
                        mesh.indices
                            .iter()
                            .all(|&i| (i as usize) < mesh.positions.len())
                    );
                }
            }
            Err(ImportError::Gltf { .. }) => {}
            Err(other) => panic!("byte {at}: not a glTF error: {other}"),
        }
    }
    // Flipping a delta byte changes values, not structure: some still load.
    assert!(loaded > 0);
}
