//! glTF 2.0 import (`.gltf` JSON and `.glb` binary), guarded against hostile input.
//!
//! The `gltf` crate is used for what it does well: deserializing the JSON into its typed
//! model and validating indices and enum values. Everything that touches bytes is done
//! here, because the crate's loaders trust the file (a GLB header length below 12 underflows,
//! a POSITION accessor index out of range panics inside validation, validation never checks
//! buffer views against their buffers, and `import` opens any relative or `file:` path):
//!
//! - the GLB container is split here, with `byte N` positions in errors;
//! - buffers are loaded here: the GLB BIN chunk, base64 `data:` URIs, and files relative to
//!   the glTF file's folder that do not escape it;
//! - accessors are read here, with every range checked before it is used and every count
//!   checked against [`MAX_ELEMENTS`] before anything is allocated;
//! - the node hierarchy is checked (one parent per node, no cycles) and walked with an
//!   explicit stack, so a 100 000-deep chain of nodes cannot overflow the call stack;
//! - valid glTF 2.0 that the crate is stricter about (accessors without a bufferView,
//!   extension-only texture images, scenes without nodes, KHR_animation_pointer channels)
//!   and KHR_mesh_quantization are accepted (`docs/decisions/0009-gltf-leniency.md`);
//! - EXT_meshopt_compression buffer views are decoded (`meshopt`), after the extension's
//!   rules and a size bound are checked.
//!
//! Conventions (see `docs/conventions.md`): glTF is right-handed and Y up like riss, so
//! nothing is converted. Triangle indices follow the file: primitive 0's triangles first,
//! strips and fans expanded as the glTF specification defines them (section 3.7.2.1).
//! Errors name the file and a JSON pointer such as `/meshes/0/primitives/1/indices`; JSON
//! syntax errors say `line L column C`, GLB container errors say `byte N`.
//!
//! The parts: `container` (GLB), `accessors`, `uris` (buffers and their URIs), `meshopt`
//! (compressed buffer views), `nodes`
//! (node transforms and visibility) and `importer` (hierarchy and meshes); this module
//! holds the entry points and the JSON checks.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use gltf::json;
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;

use super::{ImportError, ImportWarning, ImportedScene};
use crate::panic_message;

mod accessors;
mod container;
mod importer;
mod meshopt;
mod nodes;
mod uris;

use container::{Container, split_glb};
use importer::Importer;

/// The most vertices, or triangle-list indices, one file may produce (2^28), and the most
/// elements one accessor may declare. Counts above it are rejected before any allocation,
/// so a few hundred bytes of JSON cannot ask for gigabytes.
pub const MAX_ELEMENTS: usize = 1 << 28;

/// The largest buffer (declared `byteLength`) riss reads: 4 GiB.
pub const MAX_BUFFER_BYTES: u64 = 1 << 32;

/// The most elements an accessor without a `bufferView` may declare (2^20). Such an
/// accessor is all zeros except for its sparse values, so its count is backed by no data
/// at all: without this, 300 bytes of JSON could make riss allocate 2^28 zero vertices
/// (3 GiB) and then build a BVH over them. Real files use zero-filled accessors for morph
/// targets, which riss does not read.
pub const MAX_ZERO_FILLED_ELEMENTS: usize = 1 << 20;

/// Imports a `.gltf` or `.glb` file.
///
/// The default scene is imported (or scene 0, or, without scenes, every root node).
/// External buffers are read relative to the file's folder and may not leave it.
pub fn import_gltf(path: &Path) -> Result<ImportedScene, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let base_dir = super::folder_of(path);
    import_gltf_bytes(path, &bytes, Some(base_dir))
}

/// Imports glTF from bytes in memory (JSON or GLB, told apart by the `glTF` magic).
///
/// `path_for_messages` names the input in errors and warnings; it is never opened.
/// `base_dir` is the folder external buffer URIs are resolved in; with `None`, external
/// buffers are refused with an error (embedded GLB data and `data:` URIs always work),
/// which suits fuzzing and assets compiled into the program.
///
/// This never panics on any input: a panic inside the importer or the `gltf` crate is
/// caught and reported as an [`ImportError::Gltf`] (the last line of defence; every known
/// panic is prevented by a check before it).
pub fn import_gltf_bytes(
    path_for_messages: &Path,
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<ImportedScene, ImportError> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        import_unguarded(path_for_messages, bytes, base_dir)
    }));
    match result {
        Ok(result) => result,
        Err(payload) => {
            let what = panic_message(payload.as_ref());
            Err(ImportError::Gltf {
                path: path_for_messages.to_path_buf(),
                pointer: "(internal)".to_owned(),
                message: format!("the importer panicked ({what}); this is a bug in riss"),
            })
        }
    }
}

/// Where errors and warnings go: the file name and the warnings collected so far. Kept
/// apart from the document so that helpers can warn while they borrow the document.
struct Ctx {
    path: PathBuf,
    warnings: Vec<ImportWarning>,
}

impl Ctx {
    fn error(&self, pointer: impl Into<String>, message: impl Into<String>) -> ImportError {
        ImportError::Gltf {
            path: self.path.clone(),
            pointer: pointer.into(),
            message: message.into(),
        }
    }

    fn warn(&mut self, pointer: &str, message: impl std::fmt::Display) {
        self.warnings.push(ImportWarning {
            path: self.path.clone(),
            line: None,
            message: format!("{pointer}: {message}"),
        });
    }
}

fn import_unguarded(
    path: &Path,
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<ImportedScene, ImportError> {
    let mut ctx = Ctx {
        path: path.to_path_buf(),
        warnings: Vec::new(),
    };
    let container = if bytes.starts_with(b"glTF") {
        split_glb(&mut ctx, bytes)?
    } else {
        Container {
            json: bytes,
            json_offset: None,
            bin: None,
        }
    };
    let root = parse_json(&ctx, container.json, container.json_offset)?;
    check_before_validation(&ctx, &root)?;
    let root = validate(&ctx, root)?;
    let mut importer = Importer {
        buffers: vec![None; root.buffers.len()],
        root,
        ctx,
        base_dir,
        bin: container.bin,
        compressed: Vec::new(),
        decoded_views: Vec::new(),
        total_vertices: 0,
        total_indices: 0,
    };
    importer.compressed = meshopt::compressed_views(&importer)?;
    importer.run()
}

// ---------------------------------------------------------------------------------------
// JSON checks
// ---------------------------------------------------------------------------------------

/// Deserializes the JSON into the `gltf` crate's model (not yet validated).
fn parse_json(
    ctx: &Ctx,
    json_bytes: &[u8],
    glb_offset: Option<usize>,
) -> Result<json::Root, ImportError> {
    // Lenient about two things exporters get wrong and that change no meaning: a UTF-8
    // byte order mark, and NUL bytes instead of spaces padding a GLB JSON chunk.
    let text = json_bytes
        .strip_prefix(b"\xEF\xBB\xBF")
        .unwrap_or(json_bytes);
    let end = text.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
    let text = &text[..end];
    let strict = json::deserialize::from_slice::<json::Root>(text);
    let strict = match strict {
        Err(e) if e.is_data() => lenient_parse(text).ok_or(e),
        other => other,
    };
    strict.map_err(|e| {
        let (line, column) = (e.line(), e.column());
        let full = e.to_string();
        let suffix = format!(" at line {line} column {column}");
        let what = full.strip_suffix(&suffix).unwrap_or(&full);
        let kind = if e.is_data() {
            "not a valid glTF document"
        } else if e.is_eof() {
            "unexpected end of the JSON"
        } else {
            "invalid JSON"
        };
        let mut message = format!("{kind}: {what}");
        if let Some(offset) = glb_offset {
            message.push_str(&format!(
                " (in the GLB JSON chunk that starts at byte {offset})"
            ));
        }
        ctx.error(format!("line {line} column {column}"), message)
    })
}

/// Second try for valid glTF 2.0 that the `gltf` crate's model cannot deserialize: a
/// scene without `nodes` (optional in glTF, required by the crate) gets an empty list, and
/// animations are dropped, because riss does not import them and a KHR_animation_pointer
/// channel has no `node`, which the crate requires. `None` when the text still does not
/// deserialize; the caller then reports the first attempt's error, whose line and column
/// refer to the file rather than to this rewritten text.
fn lenient_parse(text: &[u8]) -> Option<json::Root> {
    let mut value: json::Value = json::deserialize::from_slice(text).ok()?;
    let object = value.as_object_mut()?;
    object.remove("animations");
    if let Some(json::Value::Array(scenes)) = object.get_mut("scenes") {
        for scene in scenes.iter_mut().filter_map(json::Value::as_object_mut) {
            scene
                .entry("nodes")
                .or_insert_with(|| json::Value::Array(Vec::new()));
        }
    }
    let text = json::serialize::to_vec(&value).ok()?;
    json::deserialize::from_slice(&text).ok()
}

/// Extensions riss may be required to support although the `gltf` crate does not know
/// them: quantized attributes are decoded by the accessor reader, and textures are never
/// read (only material colours), so image formats that live in extensions do not matter.
const ACCEPTED_REQUIRED_EXTENSIONS: &[&str] = &[
    "KHR_mesh_quantization",
    meshopt::EXT_MESHOPT,
    meshopt::KHR_MESHOPT,
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "MSFT_texture_dds",
];

/// Whether a `gltf` crate validation problem is one that glTF 2.0 allows and riss handles
/// (see `docs/decisions/0009-gltf-leniency.md`).
fn is_lenient(pointer: &str, error: &json::validation::Error, value: Option<&str>) -> bool {
    use json::validation::Error;
    let segments: Vec<&str> = pointer.split('/').skip(1).collect();
    match (segments.as_slice(), error) {
        // An accessor without a bufferView is all zeros (the reader fills them in).
        (["accessors", _, "bufferView"], Error::Missing) => true,
        // A texture whose image is only in an extension: riss never reads textures.
        (["textures", _, "source"], Error::Missing) => true,
        // POSITION bounds are computed by the importer, with a warning.
        (
            [
                "meshes",
                _,
                "primitives",
                _,
                "attributes",
                "POSITION",
                "min" | "max",
            ],
            Error::Missing,
        ) => true,
        (["extensionsRequired", _], Error::Unsupported) => {
            value.is_some_and(|v| ACCEPTED_REQUIRED_EXTENSIONS.contains(&v))
        }
        _ => false,
    }
}

/// Checks that the `gltf` crate's validation assumes instead of checking.
///
/// Its mesh primitive hook indexes `accessors[POSITION]` directly to read `min`/`max`, so
/// an out-of-range POSITION index panics inside validation.
fn check_before_validation(ctx: &Ctx, root: &json::Root) -> Result<(), ImportError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                && index.value() >= root.accessors.len()
            {
                return Err(ctx.error(
                    format!("/meshes/{m}/primitives/{p}/attributes/POSITION"),
                    format!(
                        "accessor index {} is out of range (the file has {} accessors)",
                        index.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Runs the `gltf` crate's validation and maps its first problem to a JSON pointer.
///
/// Problems that glTF 2.0 allows and riss handles ([`is_lenient`]) are left out.
fn validate(ctx: &Ctx, root: json::Root) -> Result<json::Root, ImportError> {
    use json::validation::Validate;
    let mut found = Vec::new();
    root.validate(&root, json::Path::new, &mut |path, error| {
        let (pointer, value) = path_to_pointer(path().as_str());
        if !is_lenient(&pointer, &error, value.as_deref()) {
            found.push((pointer, value, error));
        }
    });
    match found {
        found if found.is_empty() => Ok(root),
        errors => {
            let describe =
                |(pointer, value, error): &(String, Option<String>, json::validation::Error)| {
                    let (pointer, value) = (pointer.clone(), value.clone());
                    let what = match error {
                        json::validation::Error::IndexOutOfBounds => "index out of range",
                        json::validation::Error::Invalid => "invalid value",
                        json::validation::Error::Missing => "required property missing",
                        json::validation::Error::Oversize => {
                            "size exceeds the limits of this system"
                        }
                        json::validation::Error::Unsupported => "not supported",
                    };
                    let what = match value {
                        Some(value) => format!("{what} ({value:?})"),
                        None => what.to_owned(),
                    };
                    (pointer, what)
                };
            let Some(first) = errors.first() else {
                return Err(ctx.error("(document)", "validation failed"));
            };
            let (pointer, mut message) = describe(first);
            if errors.len() > 1 {
                let others: Vec<String> = errors[1..]
                    .iter()
                    .take(5)
                    .map(|e| {
                        let (p, m) = describe(e);
                        format!("{p}: {m}")
                    })
                    .collect();
                message.push_str(&format!(
                    "; {} more problem(s): {}{}",
                    errors.len() - 1,
                    others.join(", "),
                    if errors.len() > 6 { ", ..." } else { "" }
                ));
            }
            Err(ctx.error(pointer, message))
        }
    }
}

/// Converts a `gltf` crate path (`meshes[0].primitives[0].attributes["POSITION"]`, maybe
/// with ` = "value"` appended) into a JSON pointer (`/meshes/0/primitives/0/attributes/
/// POSITION`) and the value, if any.
fn path_to_pointer(path: &str) -> (String, Option<String>) {
    let (path, value) = match path.split_once(" = ") {
        Some((path, value)) => (path, Some(value.trim_matches('"').to_owned())),
        None => (path, None),
    };
    let mut pointer = String::new();
    let mut push = |segment: &str| {
        pointer.push('/');
        // RFC 6901 escapes: `~` first, then `/`.
        pointer.push_str(&segment.replace('~', "~0").replace('/', "~1"));
    };
    let mut rest = path;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("[\"") {
            let end = r.find("\"]").unwrap_or(r.len());
            push(&r[..end]);
            rest = r.get(end + 2..).unwrap_or("");
        } else if let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']').unwrap_or(r.len());
            push(&r[..end]);
            rest = r.get(end + 1..).unwrap_or("");
        } else if let Some(r) = rest.strip_prefix('.') {
            rest = r;
        } else {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            push(&rest[..end]);
            rest = &rest[end..];
        }
    }
    if pointer.is_empty() {
        pointer.push('/');
    }
    (pointer, value)
}
