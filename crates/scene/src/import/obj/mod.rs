//! Guarded Wavefront OBJ import.
//!
//! tobj 4.0.5 does the parsing, but it is not safe on hostile input and it is wrong on
//! some valid input (the hostile inputs are in the fuzz corpus; see docs/fuzzing.md).
//! So the import runs in four steps, each of which exists because of one of tobj's
//! failings:
//!
//! 1. **Decode**: tobj fails a whole file on one non-UTF-8 byte, so text that is not
//!    UTF-8 is decoded as Latin-1 (every byte is one char). Text with a UTF-16 byte order
//!    mark is decoded from UTF-16. A NUL byte elsewhere is an error: such files are
//!    binary, not OBJ.
//! 2. **Scan**: one linear pass over the lines, with running `v`/`vt`/`vn` counts, that
//!    rejects everything tobj would reject (with the line, which tobj never reports) and
//!    everything tobj would accept wrongly: face indices that are 0, out of range or
//!    before the start (tobj panics in debug builds on the last), non-finite positions,
//!    and more elements than [`MAX_ELEMENTS`] (so that nothing is allocated for them).
//!    It also records small text edits for what tobj misreads: inline `#` comments, lone
//!    CR line ends, 0-2 index faces and `l` lines (tobj turns them into zero-area
//!    triangles), indented or tab-separated `o`/`g`/`usemtl`/`mtllib`, colours on only
//!    some vertices. Most files need no edit, and then the text is not copied.
//! 3. **tobj** with `single_index: true, triangulate: false`, so that every vertex has
//!    its normal (when the file gives one) and faces keep their arity. Material libraries
//!    are read by our own loader, which refuses paths that leave the model's folder,
//!    reads bytes with the same Latin-1 fallback and removes the lines that would make
//!    tobj's MTL parser fail (or panic: `Kd 1 1` panics in its `parse_float3`). The call
//!    runs under `catch_unwind` as a last line of defence, and an error tobj still
//!    reports is mapped to a line by bisection over line prefixes.
//! 4. **Build**: polygons are triangulated by ear clipping in the plane of their Newell
//!    normal (tobj fans, which is wrong for concave polygons), within a work budget that
//!    keeps hostile polygons linear (`import/triangulate.rs`); normals are taken from the
//!    file when every vertex has a finite one and computed (area-weighted) otherwise.
//!
//! The steps live in their own modules: `decode` (bytes to text), `lex` (lines and
//! words), `scan` (the validating scan and its text fixes), `mtl` (the material loader)
//! and `build` (meshes and normals); this module runs tobj between them.

use std::cell::{Cell, RefCell};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::{ImportError, ImportWarning, ImportedScene};
use crate::panic_message;

mod build;
mod decode;
mod lex;
mod mtl;
mod scan;

use build::build_scene;
use decode::decode_text;
use mtl::{load_material_libraries, warn_unknown_materials};
use scan::{Scan, apply_fixes, colour_strip_fixes, scan};

/// Colour of meshes without a material or without a `Kd` in their material.
pub const DEFAULT_COLOR: [f32; 4] = [0.8, 0.8, 0.8, 1.0];

/// Normal given to a vertex that no triangle with a non-zero area uses (so there is no
/// direction to give it); a defined value instead of NaN.
pub const FALLBACK_NORMAL: Vec3 = riss_math::FALLBACK_NORMAL;

/// At most this many warnings are kept one by one; the rest are counted in one summary
/// warning, so that a file with a million `l` lines does not make a million messages.
const MAX_WARNINGS: usize = 100;

/// The most elements one OBJ file may have (2^28, as [`super::gltf::MAX_ELEMENTS`]): `v`,
/// `vt` and `vn` lines each, and triangle indices after triangulation (3 per triangle,
/// `3 * (n - 2)` for an n-gon, summed over every face). The scan refuses a file at the
/// line that crosses a limit, before tobj or the triangulation allocate anything. Since
/// an n-gon with n >= 3 has at most `3 * (n - 2)` corners, the limit on triangle indices
/// also bounds the vertices that tobj's single index makes (at most one per corner).
pub const MAX_ELEMENTS: usize = 1 << 28;

/// The tobj options the rest of this module relies on: one index for all attributes (so
/// normals line up with positions) and faces with their arity (we triangulate). A file
/// without `vt` and `vn` lines (`single_index` false) is read with tobj's index per
/// attribute instead: with positions alone the two give the same vertices in the same
/// order, and the per-attribute one is faster (its map is keyed by the position index
/// alone). A function with `..Default::default()`, so that it builds whichever tobj
/// features (which add fields) another crate turns on.
#[allow(clippy::needless_update)]
fn tobj_options(single_index: bool) -> tobj::LoadOptions {
    tobj::LoadOptions {
        single_index,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
        ..Default::default()
    }
}

/// Imports an OBJ file and the material libraries (`mtllib`) it names from its folder.
///
/// The scene has one root node named after the file stem, and one child per OBJ object
/// or group (each `o`/`g` that has faces; faces after a `usemtl` that changes the material
/// start another child of the same name). Polygons are triangulated in file order. See
/// [`import_obj_bytes`] for what is checked.
pub fn import_obj(path: &Path) -> Result<ImportedScene, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let folder = super::folder_of(path);
    import_obj_bytes(path, &bytes, Some(folder))
}

/// Imports OBJ text from memory.
///
/// `path_for_messages` names the file in errors and warnings and gives the root node its
/// name (the file stem). Material libraries are read from `material_dir`; with `None`, no
/// file is opened at all (each `mtllib` gives a warning), which is what a fuzzer wants.
///
/// Errors ([`ImportError::Parse`], naming the file and the 1-based line): a NUL byte (or
/// invalid UTF-16 in a file with a UTF-16 byte order mark); a malformed `v`/`vt`/`vn`; a non-finite position (NaN, infinity, or a
/// number too large for `f32`); a face index that is not a number, is 0, or refers to an
/// element not defined before its line; more elements than [`MAX_ELEMENTS`] allows.
/// Warnings: faces with fewer than 3 vertices and `l`/`p` elements (dropped); normals
/// that are non-finite, of length 0 or given for only some vertices (computed instead; a
/// mesh without any gets computed ones silently); material libraries that are missing,
/// unreadable or outside the model's folder (not opened); unknown materials; bad MTL
/// lines (ignored); text that is not UTF-8 (read as Latin-1). Zero-area triangles of real
/// faces are kept, so that triangle indices stay in file order.
pub fn import_obj_bytes(
    path_for_messages: &Path,
    bytes: &[u8],
    material_dir: Option<&Path>,
) -> Result<ImportedScene, ImportError> {
    let path = path_for_messages;
    let mut warnings = Warnings::new(path);
    let text = decode_text(path, bytes, "OBJ", &mut warnings)?;
    let mut found = scan(&text, path, &mut warnings, MAX_ELEMENTS)?;
    if found.needs_colour_strip() {
        // Colours on some vertices only make tobj index colours out of step with
        // positions (or fail with FaceColorOutOfBounds); riss does not use them.
        found.fixes.extend(colour_strip_fixes(&text));
        found.fixes.sort_by_key(|fix| fix.range.start);
    }
    let fixed = apply_fixes(&text, &found.fixes);
    let (models, materials) = run_tobj(path, &fixed, material_dir, &found, &mut warnings)?;
    warn_unknown_materials(&found, &materials, &mut warnings);
    Ok(build_scene(path, models, &materials, &found, warnings))
}

// ---------------------------------------------------------------------------------------
// Warnings and errors

/// Collects warnings, keeping the first [`MAX_WARNINGS`] and counting the rest.
struct Warnings {
    path: PathBuf,
    list: Vec<ImportWarning>,
    suppressed: usize,
}

impl Warnings {
    fn new(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            list: Vec::new(),
            suppressed: 0,
        }
    }

    /// Adds a warning about the OBJ file. The message is built only if it is kept.
    fn warn(&mut self, line: Option<usize>, message: impl FnOnce() -> String) {
        self.warn_in(None, line, message);
    }

    /// Adds a warning about `path` (an MTL file), or the OBJ file when `None`.
    fn warn_in(
        &mut self,
        path: Option<&Path>,
        line: Option<usize>,
        message: impl FnOnce() -> String,
    ) {
        if self.list.len() >= MAX_WARNINGS {
            self.suppressed += 1;
            return;
        }
        self.list.push(ImportWarning {
            path: path.unwrap_or(&self.path).to_path_buf(),
            line,
            message: message(),
        });
    }

    fn finish(mut self) -> Vec<ImportWarning> {
        if self.suppressed > 0 {
            self.list.push(ImportWarning {
                path: self.path.clone(),
                line: None,
                message: format!("{} more warnings not shown", self.suppressed),
            });
        }
        self.list
    }
}

fn parse_error(path: &Path, line: usize, message: impl Into<String>) -> ImportError {
    ImportError::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

// ---------------------------------------------------------------------------------------
// Step 3: tobj

type Models = Vec<tobj::Model>;
type Materials = Vec<tobj::Material>;

/// An empty material result (tobj's map type is private to tobj's `ahash` feature, so we
/// let tobj make it).
fn no_materials() -> tobj::MTLLoadResult {
    tobj::load_mtl_buf(&mut &b""[..])
}

/// Runs tobj on the fixed text, with our material loader, under `catch_unwind`.
fn run_tobj(
    path: &Path,
    text: &str,
    material_dir: Option<&Path>,
    found: &Scan<'_>,
    warnings: &mut Warnings,
) -> Result<(Models, Materials), ImportError> {
    let calls = Cell::new(0usize);
    let warnings_cell = RefCell::new(&mut *warnings);
    let loader = |spec: &Path| {
        let call = calls.get();
        calls.set(call + 1);
        let line = found.mtllib_lines.get(call).copied();
        let mut warnings = warnings_cell.borrow_mut();
        load_material_libraries(&spec.to_string_lossy(), material_dir, line, &mut warnings)
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        tobj::load_obj_buf(
            &mut text.as_bytes(),
            &tobj_options(found.has_texcoords_or_normals()),
            loader,
        )
    }));
    match result {
        Ok(Ok((models, materials))) => {
            let materials = materials.unwrap_or_else(|error| {
                warnings.warn(None, || format!("materials not loaded: {error}"));
                Vec::new()
            });
            Ok((models, materials))
        }
        Ok(Err(error)) => Err(parse_error(
            path,
            locate_tobj_failure(text, found.has_texcoords_or_normals()),
            format!("cannot parse OBJ: {error}"),
        )),
        Err(payload) => Err(parse_error(
            path,
            locate_tobj_failure(text, found.has_texcoords_or_normals()),
            format!("OBJ parser failed: {}", panic_message(payload.as_ref())),
        )),
    }
}

/// Finds the first line at which tobj fails, by bisection over line prefixes (tobj
/// reports no line). Only runs on the error path, which the scan should make unreachable.
fn locate_tobj_failure(text: &str, single_index: bool) -> usize {
    let options = tobj_options(single_index);
    let fails = |end: usize| {
        let prefix = &text.as_bytes()[..end];
        !matches!(
            catch_unwind(|| tobj::load_obj_buf(&mut &prefix[..], &options, |_| no_materials())),
            Ok(Ok(_))
        )
    };
    let mut ends: Vec<usize> = text.match_indices('\n').map(|(i, _)| i + 1).collect();
    if ends.last() != Some(&text.len()) {
        ends.push(text.len());
    }
    // Smallest number of lines whose prefix fails; the whole text is known to fail.
    let (mut lo, mut hi) = (1, ends.len().max(1));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if fails(ends[mid - 1]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}
