//! One path policy for the files a model names: OBJ `mtllib` libraries and glTF buffer
//! URIs are refused for the same reasons and with the same words.

use std::fs;
use std::path::PathBuf;

use riss_scene::import::obj::DEFAULT_COLOR;
use riss_scene::import::{ImportError, ImportedScene, gltf::import_gltf, obj::import_obj};

/// A folder under the system's temporary folder, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("riss-sandbox-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.0.join(name);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, bytes).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A red triangle whose material library is `library`.
fn obj_with_library(dir: &TempDir, library: &str) -> Result<ImportedScene, ImportError> {
    let text = format!("mtllib {library}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    import_obj(&dir.write("model/m.obj", text.as_bytes()))
}

/// The positions of one triangle, as a glTF buffer.
fn triangle_buffer() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

/// A triangle whose positions are in the external buffer `uri`.
fn gltf_with_buffer(dir: &TempDir, uri: &str) -> Result<ImportedScene, ImportError> {
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
                           "min":[0,0,0],"max":[1,1,0]}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"{uri}"}}]}}"#
    );
    import_gltf(&dir.write("model/m.gltf", json.as_bytes()))
}

fn warnings(scene: &ImportedScene) -> Vec<String> {
    scene.warnings.iter().map(ToString::to_string).collect()
}

#[test]
fn colon_in_a_later_segment_is_refused_by_both_importers() {
    let dir = TempDir::new("colon");
    let library = b"newmtl red\nKd 1 0 0\n";
    // Both files exist (`:` is an ordinary character in Linux file names), so only the
    // policy keeps them from being read.
    dir.write("model/sub/plain.mtl", library);
    dir.write("model/sub/odd:name.mtl", library);
    dir.write("model/sub/plain.bin", &triangle_buffer());
    dir.write("model/sub/odd:name.bin", &triangle_buffer());

    // Without a colon both importers read the file beside the model.
    let obj = obj_with_library(&dir, "sub/plain.mtl").unwrap();
    assert_eq!(obj.meshes[0].color, [1.0, 0.0, 0.0, 1.0]);
    let gltf = gltf_with_buffer(&dir, "sub/plain.bin").unwrap();
    assert_eq!(gltf.meshes[0].positions.len(), 3);

    let reason = "refused: ':' in a path segment";
    let obj = obj_with_library(&dir, "sub/odd:name.mtl").unwrap();
    assert_eq!(obj.meshes[0].color, DEFAULT_COLOR, "the library was read");
    assert!(
        warnings(&obj).iter().any(|w| w.contains(reason)),
        "{:?}",
        warnings(&obj)
    );
    let error = gltf_with_buffer(&dir, "sub/odd:name.bin").unwrap_err();
    assert!(error.to_string().contains(reason), "{error}");
}

#[test]
fn both_importers_refuse_the_same_escapes() {
    let dir = TempDir::new("escapes");
    dir.write("outside.mtl", b"newmtl red\nKd 1 0 0\n");
    dir.write("outside.bin", &triangle_buffer());
    for (name, reason) in [
        ("../outside", "it leads out of the model's folder"),
        ("sub/../../outside", "it leads out of the model's folder"),
        ("..\\\\outside", "it leads out of the model's folder"),
        ("sub/c:/outside", "':' in a path segment"),
    ] {
        // A JSON string needs its backslashes escaped; the OBJ line takes them as they are.
        let obj_name = name.replace("\\\\", "\\");
        let obj = obj_with_library(&dir, &format!("{obj_name}.mtl")).unwrap();
        assert_eq!(obj.meshes[0].color, DEFAULT_COLOR, "{name}");
        assert!(
            warnings(&obj)
                .iter()
                .any(|w| w.contains(&format!("refused: {reason}"))),
            "{name}: {:?}",
            warnings(&obj)
        );
        let error = gltf_with_buffer(&dir, &format!("{name}.bin")).unwrap_err();
        assert!(
            error.to_string().contains(&format!("refused: {reason}")),
            "{name}: {error}"
        );
    }
    // An absolute path, in each format's own spelling.
    let absolute = dir.0.join("outside");
    let obj = obj_with_library(&dir, &format!("{}.mtl", absolute.display())).unwrap();
    assert!(
        warnings(&obj)
            .iter()
            .any(|w| w.contains("refused: absolute paths may not be read")),
        "{:?}",
        warnings(&obj)
    );
    let error = gltf_with_buffer(&dir, &format!("{}.bin", absolute.display())).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("refused: absolute paths may not be read"),
        "{error}"
    );
}
