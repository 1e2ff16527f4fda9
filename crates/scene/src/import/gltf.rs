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
//!   explicit stack, so a 100 000-deep chain of nodes cannot overflow the call stack.
//!
//! Conventions (see `docs/conventions.md`): glTF is right-handed and Y up like riss, so
//! nothing is converted. Triangle indices follow the file: primitive 0's triangles first,
//! strips and fans expanded as the glTF specification defines them (section 3.7.2.1).
//! Errors name the file and a JSON pointer such as `/meshes/0/primitives/1/indices`; JSON
//! syntax errors say `line L column C`, GLB container errors say `byte N`.

use std::borrow::Cow;
use std::io::Read;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use glam::{DMat4, DQuat, DVec3, DVec4, Vec3};
use gltf::json;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::{ImportError, ImportWarning, ImportedMesh, ImportedNode, ImportedScene};
use crate::panic_message;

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

/// Relative tolerance for "this matrix is a TRS": a decomposed matrix whose recomposition
/// differs by more than this (relative to the largest entry of its 3x3 part) has shear.
const SHEAR_TOLERANCE: f64 = 1e-5;

/// How far from unit length a node rotation may be before it is normalized (with a
/// warning). Exporters write quaternions in f32 with 6 to 9 digits, so they are never
/// exactly unit; within this they are used as they are.
const UNIT_QUATERNION_TOLERANCE: f64 = 1e-4;

const GLB_HEADER_BYTES: usize = 12;
const GLB_CHUNK_HEADER_BYTES: usize = 8;
const GLB_CHUNK_JSON: [u8; 4] = *b"JSON";
const GLB_CHUNK_BIN: [u8; 4] = *b"BIN\0";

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
    let importer = Importer {
        buffers: vec![None; root.buffers.len()],
        root,
        ctx,
        base_dir,
        bin: container.bin,
        total_vertices: 0,
        total_indices: 0,
    };
    importer.run()
}

// ---------------------------------------------------------------------------------------
// Container and JSON
// ---------------------------------------------------------------------------------------

/// The parts of the input: the JSON text and, for GLB, the BIN chunk.
struct Container<'a> {
    json: &'a [u8],
    /// Byte offset of the JSON chunk's data in a GLB (for messages).
    json_offset: Option<usize>,
    /// The BIN chunk's data and its byte offset in the file.
    bin: Option<(&'a [u8], usize)>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let slice = bytes.get(at..at.checked_add(4)?)?;
    let mut word = [0u8; 4];
    word.copy_from_slice(slice);
    Some(u32::from_le_bytes(word))
}

/// Splits a GLB into its JSON and BIN chunks, checking every length against the file
/// (the `gltf` crate's own splitter computes `length - 12` unchecked).
fn split_glb<'a>(ctx: &mut Ctx, bytes: &'a [u8]) -> Result<Container<'a>, ImportError> {
    if bytes.len() < GLB_HEADER_BYTES {
        return Err(ctx.error(
            "byte 0",
            format!(
                "GLB file of {} bytes is too short for the 12-byte header",
                bytes.len()
            ),
        ));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(ctx.error(
            "byte 4",
            format!("GLB version {version} is not supported (only 2)"),
        ));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    if declared < GLB_HEADER_BYTES {
        return Err(ctx.error(
            "byte 8",
            format!("GLB header declares a total length of {declared} bytes, less than the header"),
        ));
    }
    if declared > bytes.len() {
        return Err(ctx.error(
            "byte 8",
            format!(
                "GLB header declares {declared} bytes but the file has {} (truncated?)",
                bytes.len()
            ),
        ));
    }
    if declared < bytes.len() {
        ctx.warn(
            &format!("byte {declared}"),
            format!(
                "{} bytes after the declared end of the GLB were ignored",
                bytes.len() - declared
            ),
        );
    }
    let data = &bytes[..declared];

    let mut offset = GLB_HEADER_BYTES;
    let mut json: Option<(&[u8], usize)> = None;
    let mut bin: Option<(&[u8], usize)> = None;
    while offset < data.len() {
        if data.len() - offset < GLB_CHUNK_HEADER_BYTES {
            return Err(ctx.error(
                format!("byte {offset}"),
                format!(
                    "truncated GLB chunk header: {} bytes left, a chunk header needs 8",
                    data.len() - offset
                ),
            ));
        }
        let length = u32_at(data, offset).unwrap_or(0) as usize;
        let mut kind = [0u8; 4];
        kind.copy_from_slice(&data[offset + 4..offset + 8]);
        let start = offset + GLB_CHUNK_HEADER_BYTES;
        let end = match start.checked_add(length) {
            Some(end) if end <= data.len() => end,
            _ => {
                return Err(ctx.error(
                    format!("byte {offset}"),
                    format!(
                        "GLB chunk of {length} bytes starting at byte {start} runs past the end \
                         of the file ({} bytes)",
                        data.len()
                    ),
                ));
            }
        };
        let chunk = &data[start..end];
        if json.is_none() {
            // The specification requires the JSON chunk first.
            if kind != GLB_CHUNK_JSON {
                return Err(ctx.error(
                    format!("byte {}", offset + 4),
                    format!(
                        "the first GLB chunk must be JSON, found type {:?}",
                        String::from_utf8_lossy(&kind)
                    ),
                ));
            }
            json = Some((chunk, start));
        } else if kind == GLB_CHUNK_BIN {
            if bin.is_none() {
                bin = Some((chunk, start));
            } else {
                ctx.warn(&format!("byte {offset}"), "a second BIN chunk was ignored");
            }
        }
        // Other chunk types are skipped: the specification says clients must ignore them.
        offset = end;
    }
    let Some((json, json_offset)) = json else {
        return Err(ctx.error(
            format!("byte {GLB_HEADER_BYTES}"),
            "GLB file has no JSON chunk",
        ));
    };
    Ok(Container {
        json,
        json_offset: Some(json_offset),
        bin,
    })
}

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
    json::deserialize::from_slice::<json::Root>(text).map_err(|e| {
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
fn validate(ctx: &Ctx, root: json::Root) -> Result<json::Root, ImportError> {
    match gltf::Document::from_json(root) {
        Ok(document) => Ok(document.into_json()),
        Err(gltf::Error::Validation(errors)) => {
            let describe = |(path, error): &(json::Path, json::validation::Error)| {
                let (pointer, value) = path_to_pointer(path.as_str());
                let what = match error {
                    json::validation::Error::IndexOutOfBounds => "index out of range",
                    json::validation::Error::Invalid => "invalid value",
                    json::validation::Error::Missing => "required property missing",
                    json::validation::Error::Oversize => "size exceeds the limits of this system",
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
        Err(other) => Err(ctx.error("(document)", other.to_string())),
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

// ---------------------------------------------------------------------------------------
// The importer proper
// ---------------------------------------------------------------------------------------

struct Importer<'a> {
    ctx: Ctx,
    root: json::Root,
    base_dir: Option<&'a Path>,
    bin: Option<(&'a [u8], usize)>,
    /// Loaded buffer data, each cut to its declared `byteLength`; loaded on first use so
    /// that a missing file no mesh uses does not fail the import.
    buffers: Vec<Option<Cow<'a, [u8]>>>,
    total_vertices: usize,
    total_indices: usize,
}

/// Whether the normals given in the file can be used for a whole mesh.
enum NormalsState {
    /// Every triangle primitive so far has finite, non-zero normals.
    Usable,
    /// The primitive at this pointer has no NORMAL attribute.
    Missing(String),
    /// The NORMAL accessor at this pointer has non-finite or zero-length normals.
    Bad(String),
}

/// The decoded data of one accessor element kind riss reads.
#[derive(Clone, Copy)]
enum Want {
    /// Float VEC3 (POSITION, NORMAL).
    Vec3,
    /// Unsigned SCALAR (indices).
    Index,
}

impl<'a> Importer<'a> {
    fn run(mut self) -> Result<ImportedScene, ImportError> {
        let parents = self.check_hierarchy()?;
        let roots = self.scene_roots(&parents)?;

        // Depth-first, children in file order, with an explicit stack: parents come before
        // their children, and input depth never becomes call-stack depth. The hierarchy
        // check above guarantees every node is reached at most once.
        let mut nodes = Vec::new();
        let mut node_meshes: Vec<Option<usize>> = Vec::new();
        let mut stack: Vec<(usize, Option<usize>)> =
            roots.iter().rev().map(|&r| (r, None)).collect();
        while let Some((index, parent)) = stack.pop() {
            let node = &self.root.nodes[index];
            let (translation, rotation, scale) = node_transform(&mut self.ctx, index, node)?;
            let visible = node_visible(&mut self.ctx, index, node);
            let name = node.name.clone().unwrap_or_else(|| format!("node{index}"));
            let out_index = nodes.len();
            nodes.push(ImportedNode {
                name,
                parent,
                translation,
                rotation,
                scale,
                mesh: None,
                visible,
            });
            node_meshes.push(node.mesh.map(|m| m.value()));
            if let Some(children) = &node.children {
                stack.extend(children.iter().rev().map(|c| (c.value(), Some(out_index))));
            }
        }

        // Each glTF mesh used becomes one ImportedMesh, in glTF index order, shared by
        // every node that uses it (instancing).
        let mut used: Vec<usize> = node_meshes.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        let mut mesh_map = vec![None; self.root.meshes.len()];
        let mut meshes = Vec::with_capacity(used.len());
        for m in used {
            let Some(slot) = mesh_map.get_mut(m) else {
                return Err(self
                    .ctx
                    .error(format!("/meshes/{m}"), "mesh index out of range"));
            };
            *slot = Some(meshes.len());
            meshes.push(self.import_mesh(m)?);
        }
        for (node, gltf_mesh) in nodes.iter_mut().zip(node_meshes) {
            node.mesh = gltf_mesh.and_then(|m| mesh_map.get(m).copied().flatten());
        }

        Ok(ImportedScene {
            nodes,
            meshes,
            warnings: self.ctx.warnings,
        })
    }

    /// Checks that the nodes form disjoint trees (what glTF requires) and returns each
    /// node's parent and its slot in the parent's `children`.
    ///
    /// Checking the whole node array, not just the scene, means no later walk can loop.
    fn check_hierarchy(&self) -> Result<Vec<Option<(usize, usize)>>, ImportError> {
        let nodes = &self.root.nodes;
        let mut parents: Vec<Option<(usize, usize)>> = vec![None; nodes.len()];
        for (p, node) in nodes.iter().enumerate() {
            for (k, child) in node.children.iter().flatten().enumerate() {
                let c = child.value();
                let pointer = format!("/nodes/{p}/children/{k}");
                if c >= nodes.len() {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node index {c} is out of range")));
                }
                if c == p {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node {p} is its own child")));
                }
                if let Some((q, j)) = parents[c] {
                    return Err(self.ctx.error(
                        pointer,
                        format!(
                            "node {c} already has a parent (/nodes/{q}/children/{j}); a glTF \
                             node may have only one parent"
                        ),
                    ));
                }
                parents[c] = Some((p, k));
            }
        }

        // With one parent per node, a node lies in a tree exactly when walking up its
        // parents ends at a root; otherwise the walk enters a cycle. Each node is walked
        // once: 0 = unknown, 1 = on the current walk, 2 = known to reach a root.
        let mut state = vec![0u8; nodes.len()];
        let mut walk: Vec<usize> = Vec::new();
        for start in 0..nodes.len() {
            let mut current = start;
            walk.clear();
            loop {
                match state[current] {
                    2 => break,
                    1 => {
                        // `current` was reached again: the walk closed a cycle.
                        let (parent, slot) = parents[current].unwrap_or((current, 0));
                        let first = walk.iter().position(|&n| n == current).unwrap_or(0);
                        let cycle: Vec<String> = walk[first..]
                            .iter()
                            .take(8)
                            .map(|n| n.to_string())
                            .collect();
                        return Err(self.ctx.error(
                            format!("/nodes/{parent}/children/{slot}"),
                            format!(
                                "the node hierarchy has a cycle (child to parent: {}{}); glTF \
                                 nodes must form trees",
                                cycle.join(" -> "),
                                if walk.len() - first > 8 {
                                    " -> ..."
                                } else {
                                    ""
                                }
                            ),
                        ));
                    }
                    _ => {
                        state[current] = 1;
                        walk.push(current);
                        match parents[current] {
                            Some((parent, _)) => current = parent,
                            None => break,
                        }
                    }
                }
            }
            for &n in &walk {
                state[n] = 2;
            }
        }
        Ok(parents)
    }

    /// The root nodes to import: the default scene's, scene 0's, or every root node.
    fn scene_roots(&self, parents: &[Option<(usize, usize)>]) -> Result<Vec<usize>, ImportError> {
        let scene = match self.root.scene {
            Some(index) => Some(index.value()),
            None if !self.root.scenes.is_empty() => Some(0),
            None => None,
        };
        let Some(s) = scene else {
            return Ok((0..parents.len())
                .filter(|&n| parents[n].is_none())
                .collect());
        };
        let Some(scene) = self.root.scenes.get(s) else {
            return Err(self
                .ctx
                .error("/scene", format!("scene index {s} is out of range")));
        };
        let mut seen = vec![false; parents.len()];
        let mut roots = Vec::with_capacity(scene.nodes.len());
        for (k, node) in scene.nodes.iter().enumerate() {
            let n = node.value();
            let pointer = format!("/scenes/{s}/nodes/{k}");
            match (parents.get(n), seen.get(n)) {
                (None, _) | (_, None) => {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node index {n} is out of range")));
                }
                (Some(Some((p, j))), _) => {
                    return Err(self.ctx.error(
                        pointer,
                        format!(
                            "node {n} is a root of scene {s} but also a child of node {p} \
                             (/nodes/{p}/children/{j})"
                        ),
                    ));
                }
                (_, Some(true)) => {
                    return Err(self
                        .ctx
                        .error(pointer, format!("node {n} is listed twice in scene {s}")));
                }
                _ => {}
            }
            seen[n] = true;
            roots.push(n);
        }
        Ok(roots)
    }

    /// Imports glTF mesh `m`: its triangle primitives merged, in order, into one mesh.
    fn import_mesh(&mut self, m: usize) -> Result<ImportedMesh, ImportError> {
        let Some(mesh) = self.root.meshes.get(m) else {
            return Err(self
                .ctx
                .error(format!("/meshes/{m}"), "mesh index out of range"));
        };
        let name = mesh.name.clone().unwrap_or_else(|| format!("mesh{m}"));
        let primitive_count = mesh.primitives.len();

        let mut positions: Vec<Vec3> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut given_normals: Vec<Vec3> = Vec::new();
        let mut normals = NormalsState::Usable;
        let mut any_normals_given = false;
        let mut triangle_primitives = 0usize;
        let mut color: Option<[f32; 4]> = None;

        for p in 0..primitive_count {
            let prim_ptr = format!("/meshes/{m}/primitives/{p}");
            let primitive = &self.root.meshes[m].primitives[p];
            let mode = match primitive.mode {
                Checked::Valid(mode) => mode,
                Checked::Invalid => {
                    return Err(self.ctx.error(format!("{prim_ptr}/mode"), "invalid mode"));
                }
            };
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                self.ctx.warn(
                    &prim_ptr,
                    format!("{mode:?} primitive skipped (riss imports triangles only)"),
                );
                continue;
            }
            let Some(position_accessor) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                .map(|a| a.value())
            else {
                return Err(self.ctx.error(
                    format!("{prim_ptr}/attributes"),
                    "primitive has no POSITION attribute",
                ));
            };
            let normal_accessor = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Normals))
                .map(|a| a.value());
            let index_accessor = primitive.indices.map(|a| a.value());
            let material = primitive.material.map(|a| a.value());

            if color.is_none() {
                color = Some(self.base_color(material)?);
            }

            // Positions: within the scene-wide vertex budget (checked on the declared
            // count, before anything is read; a count over the limit by itself is the
            // accessor's error), and finite.
            let pos_ptr = format!("{prim_ptr}/attributes/POSITION");
            let declared = self.declared_count(position_accessor);
            if declared <= MAX_ELEMENTS as u64
                && (self.total_vertices as u64).saturating_add(declared) > MAX_ELEMENTS as u64
            {
                return Err(self.ctx.error(
                    pos_ptr,
                    format!(
                        "the file has more than {MAX_ELEMENTS} vertices in all (this primitive \
                         adds {declared} to {})",
                        self.total_vertices
                    ),
                ));
            }
            let prim_positions = self.read_vec3(position_accessor, &pos_ptr)?;
            if let Some((k, v)) = prim_positions
                .iter()
                .enumerate()
                .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
            {
                return Err(self.ctx.error(
                    pos_ptr,
                    format!(
                        "vertex {k} is ({}, {}, {}); positions must be finite",
                        v[0], v[1], v[2]
                    ),
                ));
            }
            let vertex_count = prim_positions.len();
            self.total_vertices = self.total_vertices.saturating_add(vertex_count);

            // Indices: the triangle list they make within the scene-wide budget (checked
            // on the declared count, before reading), each below the vertex count.
            let idx_ptr = format!("{prim_ptr}/indices");
            let declared = index_accessor.map_or(vertex_count as u64, |a| self.declared_count(a));
            let declared_triangle_indices = match mode {
                Mode::Triangles => declared / 3 * 3,
                _ => declared.saturating_sub(2).saturating_mul(3),
            };
            if declared <= MAX_ELEMENTS as u64
                && (self.total_indices as u64).saturating_add(declared_triangle_indices)
                    > MAX_ELEMENTS as u64
            {
                return Err(self.ctx.error(
                    idx_ptr,
                    format!(
                        "the file has more than {MAX_ELEMENTS} triangle indices in all (this \
                         primitive adds {declared_triangle_indices} to {})",
                        self.total_indices
                    ),
                ));
            }
            let local: Vec<u32> = match index_accessor {
                Some(a) => {
                    let local = self.read_indices(a, &idx_ptr)?;
                    if let Some((k, &i)) = local
                        .iter()
                        .enumerate()
                        .find(|(_, i)| **i as usize >= vertex_count)
                    {
                        return Err(self.ctx.error(
                            idx_ptr,
                            format!(
                                "index {k} is {i}, but the primitive has {vertex_count} vertices"
                            ),
                        ));
                    }
                    local
                }
                // Non-indexed: vertices in order. vertex_count <= MAX_ELEMENTS < 2^32.
                None => (0..vertex_count as u32).collect(),
            };

            // Triangle list, offset by the vertices already merged.
            let triangle_count = match mode {
                Mode::Triangles => local.len() / 3,
                _ => local.len().saturating_sub(2),
            };
            self.total_indices = self.total_indices.saturating_add(triangle_count * 3);
            if self.total_indices > MAX_ELEMENTS {
                return Err(self.ctx.error(
                    idx_ptr,
                    format!("the file has more than {MAX_ELEMENTS} triangle indices in all"),
                ));
            }
            let leftover = match mode {
                Mode::Triangles => local.len() % 3,
                _ if local.len() < 3 => local.len(),
                _ => 0,
            };
            if leftover != 0 {
                self.ctx.warn(
                    &idx_ptr,
                    format!("{leftover} index(es) that make no whole triangle were ignored"),
                );
            }
            let base = positions.len() as u32;
            indices.reserve(triangle_count * 3);
            append_triangles(mode, &local, base, &mut indices);
            positions.extend(prim_positions.iter().map(|v| Vec3::from_array(*v)));
            triangle_primitives += 1;

            // Normals: used only when every triangle primitive has usable ones.
            any_normals_given |= normal_accessor.is_some();
            if matches!(normals, NormalsState::Usable) {
                let normal_ptr = format!("{prim_ptr}/attributes/NORMAL");
                match normal_accessor {
                    None => normals = NormalsState::Missing(prim_ptr.clone()),
                    Some(a) => {
                        // The count first: a mismatch reads nothing.
                        let declared = self.declared_count(a);
                        if declared != vertex_count as u64 {
                            return Err(self.ctx.error(
                                normal_ptr,
                                format!(
                                    "NORMAL has {declared} elements but POSITION has \
                                     {vertex_count}"
                                ),
                            ));
                        }
                        let given = self.read_vec3(a, &normal_ptr)?;
                        let unit: Option<Vec<Vec3>> = given
                            .iter()
                            .map(|n| {
                                // Keep normals that are unit to f32 precision as they are
                                // (renormalising moves them by an ulp, and a saved file
                                // would then not read back bit for bit).
                                let n = Vec3::from_array(*n);
                                if (n.length_squared() - 1.0).abs() < 1e-6 {
                                    Some(n)
                                } else {
                                    n.try_normalize()
                                }
                            })
                            .collect();
                        match unit {
                            Some(unit) => given_normals.extend(unit),
                            None => normals = NormalsState::Bad(normal_ptr),
                        }
                    }
                }
            }
        }

        let normals = match normals {
            NormalsState::Usable if triangle_primitives > 0 => given_normals,
            NormalsState::Usable => Vec::new(),
            NormalsState::Missing(pointer) => {
                // Only worth a warning when some normals were given and are not used.
                if any_normals_given {
                    self.ctx.warn(
                        &pointer,
                        "primitive has no normals, so normals were computed for the whole mesh",
                    );
                }
                crate::compute_vertex_normals(&positions, &indices)
            }
            NormalsState::Bad(pointer) => {
                self.ctx.warn(
                    &pointer,
                    "non-finite or zero-length normals; normals were computed for the whole \
                     mesh",
                );
                crate::compute_vertex_normals(&positions, &indices)
            }
        };

        Ok(ImportedMesh {
            name,
            positions,
            indices,
            normals: Some(normals),
            color: color.unwrap_or([1.0; 4]),
        })
    }

    /// The base colour factor of a material (glTF's default material is white).
    fn base_color(&mut self, material: Option<usize>) -> Result<[f32; 4], ImportError> {
        let Some(k) = material else {
            return Ok([1.0; 4]);
        };
        let pointer = format!("/materials/{k}/pbrMetallicRoughness/baseColorFactor");
        let Some(material) = self.root.materials.get(k) else {
            return Err(self
                .ctx
                .error(format!("/materials/{k}"), "material index out of range"));
        };
        let factor = material.pbr_metallic_roughness.base_color_factor.0;
        if !factor.iter().all(|c| c.is_finite()) {
            return Err(self.ctx.error(pointer, format!("{factor:?} is not finite")));
        }
        let clamped = factor.map(|c| c.clamp(0.0, 1.0));
        if clamped != factor {
            self.ctx.warn(
                &pointer,
                format!("{factor:?} is outside [0, 1]; clamped to {clamped:?}"),
            );
        }
        Ok(clamped)
    }

    /// The `count` an accessor declares (0 for an index out of range, which reading it
    /// reports).
    fn declared_count(&self, accessor: usize) -> u64 {
        self.root.accessors.get(accessor).map_or(0, |a| a.count.0)
    }

    fn read_vec3(&mut self, accessor: usize, used_at: &str) -> Result<Vec<[f32; 3]>, ImportError> {
        let f32_at = |e: &[u8], k: usize| {
            let mut word = [0u8; 4];
            if let Some(bytes) = e.get(4 * k..4 * k + 4) {
                word.copy_from_slice(bytes);
            }
            f32::from_le_bytes(word)
        };
        self.read_accessor(accessor, used_at, Want::Vec3, |_, e| {
            [f32_at(e, 0), f32_at(e, 1), f32_at(e, 2)]
        })
    }

    fn read_indices(&mut self, accessor: usize, used_at: &str) -> Result<Vec<u32>, ImportError> {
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
            Want::Vec3 => ty == Type::Vec3 && component == ComponentType::F32,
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
                Want::Vec3 => "FLOAT VEC3",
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

    /// Loads buffer `b` once, from the GLB BIN chunk, a `data:` URI or a file beside the
    /// glTF file, and cuts it to its declared `byteLength` (data shorter than declared is
    /// an error).
    fn load_buffer(&mut self, b: usize) -> Result<(), ImportError> {
        if self.buffers.get(b).is_some_and(Option::is_some) {
            return Ok(());
        }
        let pointer = format!("/buffers/{b}");
        let Some(buffer) = self.root.buffers.get(b) else {
            return Err(self.ctx.error(pointer, "buffer index out of range"));
        };
        let declared = buffer.byte_length.0;
        // The limit, and `usize` (4 GiB does not fit a 32-bit address space).
        let declared = match usize::try_from(declared) {
            Ok(bytes) if declared <= MAX_BUFFER_BYTES => bytes,
            _ => {
                return Err(self.ctx.error(
                    format!("{pointer}/byteLength"),
                    format!("byteLength {declared} exceeds the limit of {MAX_BUFFER_BYTES} bytes"),
                ));
            }
        };
        let uri_ptr = format!("{pointer}/uri");
        let (data, source): (Cow<'a, [u8]>, String) = match &buffer.uri {
            None => match self.bin {
                // The GLB-stored buffer is the first one, without a uri.
                Some((bin, offset)) if b == 0 => (
                    Cow::Borrowed(bin),
                    format!("the GLB BIN chunk at byte {offset}"),
                ),
                _ => {
                    return Err(self.ctx.error(
                        pointer,
                        "buffer has no uri and is not the GLB BIN chunk (only buffer 0 of a \
                         .glb with a BIN chunk may omit its uri)",
                    ));
                }
            },
            Some(uri)
                if uri
                    .get(..5)
                    .is_some_and(|s| s.eq_ignore_ascii_case("data:")) =>
            {
                let data = decode_data_uri(uri.get(5..).unwrap_or(""))
                    .map_err(|why| self.ctx.error(uri_ptr.as_str(), why))?;
                (Cow::Owned(data), "its data: URI".to_owned())
            }
            Some(uri) => {
                let Some(base) = self.base_dir else {
                    return Err(self.ctx.error(
                        uri_ptr,
                        format!(
                            "external buffer {uri:?} refused: no base folder was given for \
                             this import"
                        ),
                    ));
                };
                let file = resolve_relative(base, uri)
                    .map_err(|why| self.ctx.error(uri_ptr.as_str(), why))?;
                let data = read_prefix(&file, declared).map_err(|why| {
                    self.ctx.error(
                        uri_ptr.as_str(),
                        format!("cannot read {}: {why}", file.display()),
                    )
                })?;
                (Cow::Owned(data), file.display().to_string())
            }
        };
        if data.len() < declared {
            return Err(self.ctx.error(
                format!("{pointer}/byteLength"),
                format!(
                    "byteLength is {declared} but {source} holds only {} bytes",
                    data.len()
                ),
            ));
        }
        let data = match data {
            Cow::Borrowed(d) => Cow::Borrowed(&d[..declared]),
            Cow::Owned(mut d) => {
                d.truncate(declared);
                Cow::Owned(d)
            }
        };
        if let Some(slot) = self.buffers.get_mut(b) {
            *slot = Some(data);
        }
        Ok(())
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

/// Appends the triangles of a primitive's vertex list, offset by `base`.
///
/// The orders are the glTF specification's (3.7.2.1): strip triangle i is
/// (v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]), so every triangle keeps the strip's winding;
/// fan triangle i is (v[i + 1], v[i + 2], v[0]).
fn append_triangles(mode: Mode, local: &[u32], base: u32, out: &mut Vec<u32>) {
    match mode {
        Mode::Triangles => {
            for tri in local.chunks_exact(3) {
                out.extend(tri.iter().map(|&i| base + i));
            }
        }
        Mode::TriangleStrip => {
            for i in 0..local.len().saturating_sub(2) {
                let odd = i % 2;
                out.extend([local[i], local[i + 1 + odd], local[i + 2 - odd]].map(|v| base + v));
            }
        }
        Mode::TriangleFan => {
            for i in 0..local.len().saturating_sub(2) {
                out.extend([local[i + 1], local[i + 2], local[0]].map(|v| base + v));
            }
        }
        _ => {}
    }
}

/// A node's local transform, converted exactly from f32 for TRS, decomposed for matrices.
fn node_transform(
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
fn node_visible(ctx: &mut Ctx, index: usize, node: &json::Node) -> bool {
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

/// Decodes the part of a `data:` URI after `data:`; only base64 data is supported.
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some((header, payload)) = rest.split_once(',') else {
        return Err("data: URI has no ',' before its data".to_owned());
    };
    if !header.to_ascii_lowercase().ends_with(";base64") {
        return Err(format!(
            "data: URI with media type {header:?} is not base64; only base64 data URIs are \
             supported"
        ));
    }
    decode_base64(payload)
}

/// Standard base64 (RFC 4648 section 4), padding optional.
fn decode_base64(text: &str) -> Result<Vec<u8>, String> {
    let bytes = text.as_bytes();
    let unpadded = bytes
        .strip_suffix(b"==")
        .or_else(|| bytes.strip_suffix(b"="))
        .unwrap_or(bytes);
    if unpadded.len() % 4 == 1 {
        return Err(format!(
            "base64 data of {} characters has an impossible length",
            bytes.len()
        ));
    }
    let mut out = Vec::with_capacity(unpadded.len() / 4 * 3 + 2);
    let mut bits: u32 = 0;
    let mut bit_count = 0;
    for (k, &c) in unpadded.iter().enumerate() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                return Err(format!(
                    "base64 character {k} is {:?}, not in the base64 alphabet",
                    char::from(c)
                ));
            }
        };
        bits = (bits << 6) | u32::from(value);
        bit_count += 6;
        if bit_count >= 8 {
            bit_count -= 8;
            out.push((bits >> bit_count) as u8);
            bits &= (1 << bit_count) - 1;
        }
    }
    Ok(out)
}

/// Resolves a relative buffer URI inside `base`, refusing anything that could leave it:
/// URI schemes (`file:`, `http:`, drive letters), absolute paths, and `..` past the top.
fn resolve_relative(base: &Path, uri: &str) -> Result<PathBuf, String> {
    let before_path = uri.find(['/', '?', '#']).unwrap_or(uri.len());
    if uri[..before_path].contains(':') {
        return Err(format!(
            "buffer URI {uri:?} refused: only data: URIs and relative paths are supported"
        ));
    }
    let decoded = percent_decode(uri).ok_or_else(|| {
        format!("buffer URI {uri:?} has invalid percent-encoding or is not UTF-8")
    })?;
    if decoded.contains('\0') {
        return Err(format!("buffer URI {uri:?} contains a NUL character"));
    }
    if decoded.starts_with(['/', '\\']) {
        return Err(format!(
            "buffer URI {uri:?} refused: absolute paths may not be read"
        ));
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in decoded.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(format!(
                        "buffer URI {uri:?} refused: it leads out of the folder of the glTF file"
                    ));
                }
            }
            _ if part.contains(':') => {
                return Err(format!("buffer URI {uri:?} refused: ':' in a path segment"));
            }
            part => parts.push(part),
        }
    }
    if parts.is_empty() {
        return Err(format!("buffer URI {uri:?} names no file"));
    }
    let mut path = base.to_path_buf();
    path.extend(parts);
    Ok(path)
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Reads the first `length` bytes of a file (no more, whatever its size).
fn read_prefix(path: &Path, length: usize) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let size = file.metadata()?.len();
    let mut data = Vec::with_capacity(length.min(size as usize));
    file.take(length as u64).read_to_end(&mut data)?;
    Ok(data)
}
