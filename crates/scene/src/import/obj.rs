//! Guarded Wavefront OBJ import.
//!
//! tobj 4.0.5 does the parsing, but it is not safe on hostile input and it is wrong on
//! some valid input (DESIGN.md, "Known pitfalls"; `../shared/data/bad-obj/README.md`).
//! So the import runs in four steps, each of which exists because of one of tobj's
//! failings:
//!
//! 1. **Decode**: tobj fails a whole file on one non-UTF-8 byte, so text that is not
//!    UTF-8 is decoded as Latin-1 (every byte is one char). A NUL byte or a UTF-16 byte
//!    order mark is an error: such files are binary or UTF-16, not OBJ.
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
//!    keeps hostile polygons linear (`EAR_WORK_PER_VERTEX`); normals are taken from the
//!    file when every vertex has a finite one and computed (area-weighted) otherwise.

use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::ops::Range;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use glam::{DQuat, DVec2, DVec3, Vec3};

use super::{ImportError, ImportWarning, ImportedMesh, ImportedNode, ImportedScene};
use crate::panic_message;

/// Colour of meshes without a material or without a `Kd` in their material.
pub const DEFAULT_COLOR: [f32; 4] = [0.8, 0.8, 0.8, 1.0];

/// Normal given to a vertex that no triangle with a non-zero area uses (so there is no
/// direction to give it); a defined value instead of NaN.
pub const FALLBACK_NORMAL: Vec3 = riss_math::FALLBACK_NORMAL;

/// At most this many warnings are kept one by one; the rest are counted in one summary
/// warning, so that a file with a million `l` lines does not make a million messages.
const MAX_WARNINGS: usize = 100;

/// Material libraries larger than this are not read (a real one is a few KiB).
const MAX_MTL_BYTES: u64 = 64 << 20;

/// The most elements one OBJ file may have (2^28, as [`super::gltf::MAX_ELEMENTS`]): `v`,
/// `vt` and `vn` lines each, and triangle indices after triangulation (3 per triangle,
/// `3 * (n - 2)` for an n-gon, summed over every face). The scan refuses a file at the
/// line that crosses a limit, before tobj or the triangulation allocate anything. Since
/// an n-gon with n >= 3 has at most `3 * (n - 2)` corners, the limit on triangle indices
/// also bounds the vertices that tobj's single index makes (at most one per corner).
pub const MAX_ELEMENTS: usize = 1 << 28;

/// Polygons with more vertices than this use a grid to find the vertices that could lie
/// inside a candidate ear; smaller ones scan the remaining vertices.
const EAR_GRID_MIN_VERTICES: usize = 64;

/// The work ear clipping may do on an n-gon: this many ear candidates and blocking-vertex
/// tests (and grid cells) per vertex, plus [`EAR_WORK_BASE`]. Ear clipping is quadratic in
/// the worst case: a polygon that winds over itself many times (`f 1 2 3 1 2 3 ...`, a
/// repeated pentagram), where every ear test meets O(n) vertices at the same few points,
/// took 1.5 s for 30 000 corners in 60 KB, and the time grows with the square of the
/// length. Past the budget the rest of the polygon is fan-triangulated (always n - 2
/// triangles) with the warning degenerate polygons get, so import time stays linear in
/// the file's size. Measured work per vertex: a 20 000-gon circle 39, a random
/// star-shaped 20 000-gon 377, a 2 000-tooth comb 587 (all within the budget); a
/// 10 000-vertex comb (2 088) and a 20 000-vertex spiral band (12 171) are fanned.
const EAR_WORK_PER_VERTEX: usize = 512;

/// See [`EAR_WORK_PER_VERTEX`]: about 20 ms of work that every polygon may take, so that
/// polygons of up to a few thousand vertices always get the exact algorithm.
const EAR_WORK_BASE: usize = 1 << 20;

/// The tobj options the rest of this module relies on: one index for all attributes (so
/// normals line up with positions) and faces with their arity (we triangulate). A
/// function with `..Default::default()`, so that it builds whichever tobj features
/// (which add fields) another crate turns on.
#[allow(clippy::needless_update)]
fn tobj_options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        single_index: true,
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
/// Errors ([`ImportError::Parse`], naming the file and the 1-based line): a NUL byte or
/// UTF-16 text; a malformed `v`/`vt`/`vn`; a non-finite position (NaN, infinity, or a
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
// Step 1: bytes to text

/// Turns file bytes into text: UTF-8 when valid (borrowed, no copy), else Latin-1, so
/// that names such as `Terraindæk` from 3ds Max survive. A leading UTF-8 byte order mark
/// is skipped (it would otherwise hide the first keyword). `kind` names the format in
/// messages.
fn decode_text<'a>(
    path: &Path,
    bytes: &'a [u8],
    kind: &str,
    warnings: &mut Warnings,
) -> Result<Cow<'a, str>, ImportError> {
    if bytes.starts_with(&[0xFE, 0xFF]) || bytes.starts_with(&[0xFF, 0xFE]) {
        return Err(parse_error(
            path,
            1,
            format!(
                "the file is UTF-16 (it starts with a UTF-16 byte order mark); \
                 {kind} files must be ASCII or UTF-8"
            ),
        ));
    }
    // `contains` on bytes is a memchr, so the common case costs little.
    if bytes.contains(&0) {
        let offset = bytes.iter().position(|&b| b == 0).unwrap_or(0);
        return Err(parse_error(
            path,
            line_of_offset(bytes, offset),
            format!(
                "NUL byte: this is a binary or UTF-16 file, not {kind} text \
                 (byte offset {offset})"
            ),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(text) => Ok(Cow::Borrowed(text)),
        Err(error) => {
            let line = line_of_offset(bytes, error.valid_up_to());
            warnings.warn_in(Some(path), Some(line), || {
                "the file is not UTF-8; read as Latin-1 (ISO 8859-1)".to_owned()
            });
            Ok(Cow::Owned(bytes.iter().map(|&b| char::from(b)).collect()))
        }
    }
}

/// 1-based line of a byte offset, counting line ends as [`Lines`] does (LF, CRLF, lone CR).
fn line_of_offset(bytes: &[u8], offset: usize) -> usize {
    let head = &bytes[..offset.min(bytes.len())];
    let mut line = 1;
    for (i, &b) in head.iter().enumerate() {
        if b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')) {
            line += 1;
        }
    }
    line
}

// ---------------------------------------------------------------------------------------
// Lines and text edits

/// One line of text, without its line end.
struct Line<'a> {
    /// 1-based line number.
    number: usize,
    /// Byte offset of the line in the whole text.
    start: usize,
    text: &'a str,
    /// Byte offset of a lone CR that ended this line (tobj would not split there).
    lone_cr: Option<usize>,
    /// Offset in `text` of the first `#`.
    hash: Option<usize>,
    /// Whether `text` is ASCII, so that [`Words`] can split it byte by byte.
    ascii: bool,
}

impl<'a> Line<'a> {
    /// The words of `text[..end]`, split as `str::split_whitespace` (which tobj uses)
    /// splits them.
    fn words(&self, end: usize) -> Words<'a> {
        let text = &self.text[..end];
        if self.ascii {
            Words::Ascii { text, pos: 0 }
        } else {
            Words::Unicode(text.split_whitespace())
        }
    }
}

/// Splits text into lines as `BufRead::lines` (which tobj uses) does, at LF with an
/// optional CR before it, except that a lone CR also ends a line: old Mac files would
/// otherwise be one long line to tobj. [`scan`] turns each lone CR into an LF.
struct Lines<'a> {
    text: &'a str,
    pos: usize,
    number: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            text,
            pos: 0,
            number: 0,
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        let bytes = self.text.as_bytes();
        let start = self.pos;
        if start >= bytes.len() {
            return None;
        }
        // One pass over the line finds its end, the first `#` and any non-ASCII byte:
        // this is the hot loop of the scan (OBJ lines are short, so a memchr per
        // question would cost more in calls than it saves).
        let mut end = start;
        let mut hash = None;
        let mut ascii = true;
        loop {
            while bytes
                .get(end)
                .is_some_and(|&b| !LINE_SPECIAL[usize::from(b)])
            {
                end += 1;
            }
            match bytes.get(end) {
                None | Some(b'\n' | b'\r') => break,
                Some(b'#') => {
                    hash.get_or_insert(end - start);
                }
                Some(_) => ascii = false,
            }
            end += 1;
        }
        let mut lone_cr = None;
        self.pos = match bytes.get(end) {
            None => end,
            Some(b'\r') if bytes.get(end + 1) == Some(&b'\n') => end + 2,
            // A CR as the last byte needs no edit: tobj reads it as white space.
            Some(b'\r') if end + 1 < bytes.len() => {
                lone_cr = Some(end);
                end + 1
            }
            Some(_) => end + 1,
        };
        self.number += 1;
        Some(Line {
            number: self.number,
            start,
            text: &self.text[start..end],
            lone_cr,
            hash,
            ascii,
        })
    }
}

/// The bytes [`Lines`] stops at: line ends, `#`, and non-ASCII.
const LINE_SPECIAL: [bool; 256] = {
    let mut table = [false; 256];
    table[b'\n' as usize] = true;
    table[b'\r' as usize] = true;
    table[b'#' as usize] = true;
    let mut b = 0x80;
    while b < 256 {
        table[b] = true;
        b += 1;
    }
    table
};

/// White space as `char::is_whitespace` has it in ASCII (which includes VT, unlike
/// `u8::is_ascii_whitespace`).
fn is_space(b: u8) -> bool {
    b == b' ' || (b'\t'..=b'\r').contains(&b)
}

/// Words of a line: byte-wise for ASCII lines (the fast path), else Unicode-aware.
enum Words<'a> {
    Ascii { text: &'a str, pos: usize },
    Unicode(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for Words<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        match self {
            Words::Ascii { text, pos } => {
                let bytes = text.as_bytes();
                while bytes.get(*pos).is_some_and(|&b| is_space(b)) {
                    *pos += 1;
                }
                if *pos >= bytes.len() {
                    return None;
                }
                let start = *pos;
                while bytes.get(*pos).is_some_and(|&b| !is_space(b)) {
                    *pos += 1;
                }
                Some(&text[start..*pos])
            }
            Words::Unicode(words) => words.next(),
        }
    }
}

/// Replace the bytes `range` of the text with `with`, before tobj sees it.
#[derive(Debug)]
struct Fix {
    range: Range<usize>,
    with: Cow<'static, str>,
}

impl Fix {
    fn delete(range: Range<usize>) -> Self {
        Self {
            range,
            with: Cow::Borrowed(""),
        }
    }
}

/// Applies fixes sorted by start and not overlapping; no copy when there are none.
fn apply_fixes<'a>(text: &'a str, fixes: &[Fix]) -> Cow<'a, str> {
    if fixes.is_empty() {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut pos = 0;
    for fix in fixes {
        // Overlap cannot happen by construction; skipping keeps a bug from panicking.
        if fix.range.start < pos || fix.range.end > text.len() {
            continue;
        }
        out.push_str(&text[pos..fix.range.start]);
        out.push_str(&fix.with);
        pos = fix.range.end;
    }
    out.push_str(&text[pos..]);
    Cow::Owned(out)
}

/// Byte offset of `inner` (a sub-slice) within `outer`.
fn offset_in(outer: &str, inner: &str) -> usize {
    inner.as_ptr() as usize - outer.as_ptr() as usize
}

// ---------------------------------------------------------------------------------------
// Step 2: the scan

/// What the scan learned about the file, and the edits tobj needs.
#[derive(Default)]
struct Scan<'a> {
    fixes: Vec<Fix>,
    /// `v`, `vt`, `vn` lines seen so far (at the end: in the file).
    counts: [usize; 3],
    /// Triangle indices the faces so far make after triangulation (3 per triangle).
    triangle_indices: usize,
    /// Each material name used by `usemtl`, with the first line using it.
    material_uses: Vec<(&'a str, usize)>,
    /// Line of each `mtllib` that tobj will act on, in order: the k-th call of the
    /// material loader is for the k-th entry.
    mtllib_lines: Vec<usize>,
    /// First `vn` line with a NaN or infinite component.
    first_non_finite_normal: Option<usize>,
    coloured_vertices: usize,
    uncoloured_vertices: usize,
    /// A `v` line with 6 values whose colour part is not 3 numbers.
    bad_colour: bool,
}

impl Scan<'_> {
    fn needs_colour_strip(&self) -> bool {
        // A colour that does not parse may have pushed part of itself in tobj.
        self.bad_colour || (self.coloured_vertices > 0 && self.uncoloured_vertices > 0)
    }
}

/// The kind of element a face index refers to, for messages.
const ELEMENT_NAMES: [(&str, &str); 3] = [
    ("vertex", "v"),
    ("texture coordinate", "vt"),
    ("normal", "vn"),
];

/// One pass over all lines: validates what tobj would reject or accept wrongly, and
/// records the edits that make tobj read the rest as intended. `limit` is
/// [`MAX_ELEMENTS`] (smaller in tests).
fn scan<'a>(
    text: &'a str,
    path: &Path,
    warnings: &mut Warnings,
    limit: usize,
) -> Result<Scan<'a>, ImportError> {
    let mut found = Scan::default();
    let mut seen_materials: HashSet<&'a str> = HashSet::new();
    for line in Lines::new(text) {
        scan_line(
            &line,
            path,
            &mut found,
            &mut seen_materials,
            warnings,
            limit,
        )?;
        if let Some(cr) = line.lone_cr {
            found.fixes.push(Fix {
                range: cr..cr + 1,
                with: Cow::Borrowed("\n"),
            });
        }
    }
    Ok(found)
}

fn scan_line<'a>(
    line: &Line<'a>,
    path: &Path,
    found: &mut Scan<'a>,
    seen_materials: &mut HashSet<&'a str>,
    warnings: &mut Warnings,
    limit: usize,
) -> Result<(), ImportError> {
    let text = line.text;
    let mut words = line.words(text.len());
    // tobj matches keywords exactly (case-sensitive); anything else, `#` comments
    // included, it ignores, and so do we.
    let Some(keyword) = words.next() else {
        return Ok(());
    };
    let error = |message: String| parse_error(path, line.number, message);
    let line_end = line.start + text.len();
    match keyword {
        "v" | "vt" | "vn" | "f" => {
            // tobj reads `#` only as a whole first word, so `v 1 2 3 # x` would fail in
            // tobj: the data ends at the first `#`, and the comment is cut off.
            let data_len = line.hash.unwrap_or(text.len());
            if line.hash.is_some() {
                words = line.words(data_len);
                words.next();
            }
            let mut fix_at_end: Option<&'static str> = None;
            match keyword {
                "v" => scan_vertex(words, found).map_err(error)?,
                "vt" => fix_at_end = scan_texcoord(words, found).map_err(error)?,
                "vn" => scan_normal(words, found, line.number).map_err(error)?,
                _ => {
                    if let Some(arity) = scan_face(words, found, limit).map_err(error)? {
                        // tobj would make a zero-area triangle of it: drop the line.
                        found.fixes.push(Fix::delete(line.start..line_end));
                        warnings.warn(Some(line.number), || match arity {
                            0 => "empty face dropped".to_owned(),
                            1 => "face with 1 vertex dropped (a face needs 3 or more)".to_owned(),
                            n => format!("face with {n} vertices dropped (a face needs 3 or more)"),
                        });
                        return Ok(());
                    }
                }
            }
            if let Some(k) = (0..3).find(|&k| found.counts[k] > limit) {
                let (name, keyword) = ELEMENT_NAMES[k];
                return Err(error(format!(
                    "more than {limit} `{keyword}` lines: the file has more {name} elements \
                     than riss reads"
                )));
            }
            if line.hash.is_some() || fix_at_end.is_some() {
                found.fixes.push(Fix {
                    range: line.start + data_len..line_end,
                    with: Cow::Borrowed(fix_at_end.unwrap_or("")),
                });
            }
        }
        "l" => {
            // tobj reads `l` like `f`: a 2-point line becomes a zero-area triangle and a
            // polyline a polygon. riss imports surfaces only.
            found.fixes.push(Fix::delete(line.start..line_end));
            warnings.warn(Some(line.number), || {
                "line element (`l`) dropped: only faces are imported".to_owned()
            });
        }
        "p" => warnings.warn(Some(line.number), || {
            "point element (`p`) ignored: only faces are imported".to_owned()
        }),
        "o" | "g" | "usemtl" | "mtllib" => {
            let value = text.trim_start()[keyword.len()..].trim();
            // tobj takes `o`/`g` names from after the line's first char, and
            // `usemtl`/`mtllib` values from after the line's first space: both are
            // wrong for an indented line or a tab after the keyword.
            let tobj_reads_it = match keyword {
                "o" | "g" => text.starts_with(keyword),
                _ => text.starts_with(keyword) && text.as_bytes().get(keyword.len()) == Some(&b' '),
            };
            let is_library = keyword == "mtllib";
            if value.is_empty() && (keyword == "usemtl" || is_library) {
                // tobj fails the whole file on an empty `usemtl`.
                found.fixes.push(Fix::delete(line.start..line_end));
                warnings.warn(Some(line.number), || {
                    format!("`{keyword}` without a name ignored")
                });
                return Ok(());
            }
            if !tobj_reads_it {
                found.fixes.push(Fix {
                    range: line.start..line_end,
                    with: Cow::Owned(format!("{keyword} {value}")),
                });
            }
            if is_library {
                found.mtllib_lines.push(line.number);
            } else if keyword == "usemtl" && seen_materials.insert(value) {
                found.material_uses.push((value, line.number));
            }
        }
        _ => {}
    }
    Ok(())
}

/// Parses a float as tobj does (`f32::from_str`, which accepts `nan` and `inf`).
fn parse_float(word: &str) -> Result<f32, String> {
    word.parse::<f32>()
        .map_err(|_| format!("`{}` is not a number", shorten(word)))
}

/// Cuts a word for a message, so that a 1 MiB token does not make a 1 MiB error.
fn shorten(word: &str) -> Cow<'_, str> {
    const MAX: usize = 40;
    if word.len() <= MAX {
        return Cow::Borrowed(word);
    }
    let mut end = MAX;
    while !word.is_char_boundary(end) {
        end -= 1;
    }
    Cow::Owned(format!("{}...", &word[..end]))
}

/// Checks a `v` line as tobj reads it: `x y z`, `x y z w` or `x y z r g b`.
fn scan_vertex<'w>(
    mut words: impl Iterator<Item = &'w str>,
    found: &mut Scan<'_>,
) -> Result<(), String> {
    let mut xyz = [0.0f32; 3];
    for (k, value) in xyz.iter_mut().enumerate() {
        let word = words
            .next()
            .ok_or_else(|| format!("vertex has {k} coordinates; it needs 3 (x y z)"))?;
        *value = parse_float(word)?;
    }
    let mut extra = [""; 4];
    let mut extras = 0;
    for word in words.by_ref().take(4) {
        extra[extras] = word;
        extras += 1;
    }
    match extras {
        0 => found.uncoloured_vertices += 1,
        1 => {
            let w = parse_float(extra[0])?;
            if w == 0.0 {
                return Err("vertex weight w is 0".to_owned());
            }
            // tobj divides in f32; a tiny w can overflow, so check the divided value.
            for value in &mut xyz {
                *value /= w;
            }
            found.uncoloured_vertices += 1;
        }
        3 => {
            if extra[..3].iter().all(|word| word.parse::<f32>().is_ok()) {
                found.coloured_vertices += 1;
            } else {
                found.bad_colour = true;
            }
        }
        n => {
            return Err(format!(
                "vertex has {} values; expected 3 (x y z), 4 (x y z w) or 6 (x y z r g b)",
                3 + n
            ));
        }
    }
    if !xyz.iter().all(|value| value.is_finite()) {
        return Err(format!(
            "vertex position ({} {} {}) is not finite (NaN, infinite, or too large for \
             32-bit floats)",
            xyz[0], xyz[1], xyz[2]
        ));
    }
    found.counts[0] += 1;
    Ok(())
}

/// Checks a `vt` line. tobj needs 2 numbers; a 1D coordinate `vt u` is valid OBJ, so it
/// gets a ` 0` appended (the returned edit). Non-finite values pass: riss does not use
/// texture coordinates.
fn scan_texcoord<'w>(
    words: impl Iterator<Item = &'w str>,
    found: &mut Scan<'_>,
) -> Result<Option<&'static str>, String> {
    let mut numbers = 0;
    for word in words.take(2) {
        parse_float(word)?;
        numbers += 1;
    }
    found.counts[1] += 1;
    Ok(match numbers {
        0 => Some(" 0 0"),
        1 => Some(" 0"),
        _ => None,
    })
}

/// Checks a `vn` line: 3 numbers. A non-finite normal is not an error (positions are
/// what picking needs); it is remembered so that the mesh gets computed normals.
fn scan_normal<'w>(
    mut words: impl Iterator<Item = &'w str>,
    found: &mut Scan<'_>,
    line: usize,
) -> Result<(), String> {
    for k in 0..3 {
        let word = words
            .next()
            .ok_or_else(|| format!("normal has {k} components; it needs 3"))?;
        let value = parse_float(word)?;
        if !value.is_finite() && found.first_non_finite_normal.is_none() {
            found.first_non_finite_normal = Some(line);
        }
    }
    found.counts[2] += 1;
    Ok(())
}

/// Checks an `f` line's indices against the running counts, and the triangle indices of
/// all faces so far against `limit`. Returns the arity when the face has fewer than 3
/// vertices (to be dropped: tobj would make a zero-area triangle).
fn scan_face<'w>(
    words: impl Iterator<Item = &'w str>,
    found: &mut Scan<'_>,
    limit: usize,
) -> Result<Option<usize>, String> {
    let mut arity = 0usize;
    for word in words {
        check_face_vertex(word, &found.counts)?;
        arity += 1;
    }
    if arity < 3 {
        return Ok(Some(arity));
    }
    let before = found.triangle_indices;
    found.triangle_indices = before.saturating_add((arity - 2).saturating_mul(3));
    if found.triangle_indices > limit {
        return Err(format!(
            "the faces up to this one make {} triangle indices after triangulation (3 per \
             triangle, {} for this {arity}-gon), more than riss's limit of {limit}",
            found.triangle_indices,
            found.triangle_indices - before
        ));
    }
    Ok(None)
}

/// Checks one `v`, `v/vt`, `v//vn` or `v/vt/vn` word of a face. Negative indices count
/// back from the elements defined so far (as tobj resolves them); index 0 and anything
/// outside 1..=count is an error. tobj itself would silently drop a vt/vn index of 0 or
/// one before the start, and panic (debug) or fail on two or more before it.
fn check_face_vertex(word: &str, counts: &[usize; 3]) -> Result<(), String> {
    let bytes = word.as_bytes();
    let mut start = 0;
    for (k, &(name, keyword)) in ELEMENT_NAMES.iter().enumerate() {
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'/')
            .map_or(bytes.len(), |i| start + i);
        let part = &word[start..end];
        if part.is_empty() {
            if k == 0 {
                return Err(format!(
                    "face vertex `{}` has no vertex index",
                    shorten(word)
                ));
            }
        } else {
            let index = parse_index(part.as_bytes()).ok_or_else(|| {
                format!(
                    "face vertex `{}`: `{}` is not a valid {name} index",
                    shorten(word),
                    shorten(part)
                )
            })?;
            check_index(index, counts[k], name, keyword)
                .map_err(|why| format!("face vertex `{}`: {why}", shorten(word)))?;
        }
        if end == bytes.len() {
            return Ok(());
        }
        start = end + 1;
    }
    Err(format!(
        "face vertex `{}` has more than 3 indices (v/vt/vn)",
        shorten(word)
    ))
}

/// Parses an index as `isize::from_str` (which tobj uses) does on 64-bit targets: an
/// optional sign and decimal digits, `None` on anything else or on overflow. By hand,
/// because this runs for every index of every face.
fn parse_index(bytes: &[u8]) -> Option<i64> {
    let (negative, digits) = match bytes.first()? {
        b'-' => (true, &bytes[1..]),
        b'+' => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        let digit = i64::from(d - b'0');
        value = value.checked_mul(10)?;
        value = if negative {
            value.checked_sub(digit)?
        } else {
            value.checked_add(digit)?
        };
    }
    Some(value)
}

/// Checks a parsed index against the number of elements defined before its line.
fn check_index(index: i64, count: usize, name: &str, keyword: &str) -> Result<(), String> {
    let magnitude = index.unsigned_abs();
    if index == 0 {
        Err(format!(
            "{name} index 0 is invalid (OBJ indices start at 1)"
        ))
    } else if index > 0 && magnitude > count as u64 {
        Err(format!(
            "{name} index {index} is out of range (only {count} `{keyword}` defined before this line)"
        ))
    } else if index < 0 && magnitude > count as u64 {
        Err(format!(
            "relative {name} index {index} points before the first `{keyword}` \
             (only {count} defined before this line)"
        ))
    } else {
        Ok(())
    }
}

/// Edits that cut the colour off every `v x y z r g b` line (run only when colours are
/// given for some vertices only, see [`Scan::needs_colour_strip`]).
fn colour_strip_fixes(text: &str) -> Vec<Fix> {
    let mut fixes = Vec::new();
    for line in Lines::new(text) {
        let data_len = line.hash.unwrap_or(line.text.len());
        let words: Vec<&str> = line.words(data_len).take(8).collect();
        if words.len() == 7 && words[0] == "v" {
            let z_end = line.start + offset_in(line.text, words[3]) + words[3].len();
            fixes.push(Fix::delete(z_end..line.start + data_len));
        }
    }
    fixes
}

// ---------------------------------------------------------------------------------------
// Step 3: tobj and the material libraries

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
        tobj::load_obj_buf(&mut text.as_bytes(), &tobj_options(), loader)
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
            locate_tobj_failure(text),
            format!("cannot parse OBJ: {error}"),
        )),
        Err(payload) => Err(parse_error(
            path,
            locate_tobj_failure(text),
            format!("OBJ parser failed: {}", panic_message(payload.as_ref())),
        )),
    }
}

/// Finds the first line at which tobj fails, by bisection over line prefixes (tobj
/// reports no line). Only runs on the error path, which the scan should make unreachable.
fn locate_tobj_failure(text: &str) -> usize {
    let options = tobj_options();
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

/// Loads the libraries of one `mtllib` line. The loader never fails tobj's load: every
/// problem is a warning and gives no materials.
fn load_material_libraries(
    spec: &str,
    material_dir: Option<&Path>,
    line: Option<usize>,
    warnings: &mut Warnings,
) -> tobj::MTLLoadResult {
    let Some(dir) = material_dir else {
        warnings.warn(line, || {
            format!("material library `{spec}` not read (no folder to read materials from)")
        });
        return no_materials();
    };
    // `mtllib a.mtl b.mtl` names two files, but a file name may also contain spaces:
    // take the whole value as one name if that file exists.
    let whole_exists = spec.contains(char::is_whitespace)
        && sandboxed_path(dir, spec).is_ok_and(|file| file.is_file());
    let names: Vec<&str> = if whole_exists {
        vec![spec]
    } else {
        spec.split_whitespace().collect()
    };
    let mut all = Vec::new();
    for name in names {
        match sandboxed_path(dir, name) {
            Ok(file) => all.extend(read_material_file(&file, name, line, warnings)),
            Err(why) => warnings.warn(line, || {
                format!("material library `{name}` refused: {why}; the file was not opened")
            }),
        }
    }
    let mut result = no_materials();
    if let Ok((list, map)) = &mut result {
        for material in all {
            map.insert(material.name.clone(), list.len());
            list.push(material);
        }
    }
    result
}

/// Resolves an `mtllib` name inside `dir`, or says why it is refused. Backslashes are
/// taken as Windows separators; `.` and `..` are resolved lexically, and a path that is
/// absolute or climbs out of `dir` is refused, so a model cannot make riss read
/// `../../etc/passwd`.
fn sandboxed_path(dir: &Path, name: &str) -> Result<PathBuf, &'static str> {
    let name = name.replace('\\', "/");
    let bytes = name.as_bytes();
    if name.starts_with('/') {
        return Err("absolute path");
    }
    if bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':' {
        return Err("absolute Windows path");
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in name.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err("the path leaves the model's folder");
                }
            }
            part => parts.push(part),
        }
    }
    if parts.is_empty() {
        return Err("empty file name");
    }
    let mut file = dir.to_path_buf();
    file.extend(parts);
    Ok(file)
}

/// Reads and parses one MTL file; every problem is a warning.
fn read_material_file(
    file: &Path,
    name: &str,
    obj_line: Option<usize>,
    warnings: &mut Warnings,
) -> Materials {
    // Only regular files of sane size: a FIFO would block and a huge file is not an MTL.
    match std::fs::metadata(file) {
        Err(error) => {
            warnings.warn(obj_line, || {
                format!(
                    "material library `{name}` not found ({}: {error})",
                    file.display()
                )
            });
            return Vec::new();
        }
        Ok(meta) if !meta.is_file() => {
            warnings.warn(obj_line, || {
                format!("material library `{name}` is not a regular file; not read")
            });
            return Vec::new();
        }
        Ok(meta) if meta.len() > MAX_MTL_BYTES => {
            warnings.warn(obj_line, || {
                format!(
                    "material library `{name}` is {} bytes; not read",
                    meta.len()
                )
            });
            return Vec::new();
        }
        Ok(_) => {}
    }
    let bytes = match std::fs::read(file) {
        Ok(bytes) => bytes,
        Err(error) => {
            warnings.warn(obj_line, || {
                format!("material library `{name}` cannot be read: {error}")
            });
            return Vec::new();
        }
    };
    let text = match decode_text(file, &bytes, "MTL", warnings) {
        Ok(text) => text,
        Err(error) => {
            warnings.warn(obj_line, || format!("material library not used: {error}"));
            return Vec::new();
        }
    };
    let text = apply_fixes(&text, &mtl_fixes(&text, file, warnings));
    let parsed = catch_unwind(|| tobj::load_mtl_buf(&mut text.as_bytes()));
    match parsed {
        Ok(Ok((materials, _))) => materials,
        Ok(Err(error)) => {
            warnings.warn_in(Some(file), None, || {
                format!("cannot parse material library ({error}); its materials are not used")
            });
            Vec::new()
        }
        Err(payload) => {
            warnings.warn_in(Some(file), None, || {
                format!(
                    "material parser failed ({}); its materials are not used",
                    panic_message(payload.as_ref())
                )
            });
            Vec::new()
        }
    }
}

/// Edits that delete the MTL lines tobj's parser would fail the whole file on (or panic
/// on: `Kd` with fewer than 3 numbers), each with a warning, and turn lone CRs into LFs.
fn mtl_fixes(text: &str, file: &Path, warnings: &mut Warnings) -> Vec<Fix> {
    let mut fixes = Vec::new();
    for line in Lines::new(text) {
        let trimmed = line.text.trim();
        let mut words = trimmed.split_whitespace();
        let problem = match words.next() {
            Some("newmtl") if trimmed[6..].trim().is_empty() => Some("material without a name"),
            Some("Ka" | "Kd" | "Ks" | "Ke") => {
                let numbers: Vec<Option<f32>> =
                    words.take(3).map(|word| word.parse().ok()).collect();
                if numbers.len() < 3 {
                    Some("colour needs 3 numbers")
                } else if numbers.contains(&None) {
                    Some("colour is not 3 numbers (spectral and xyz colours are not supported)")
                } else {
                    None
                }
            }
            Some("Ns" | "Ni" | "d") => match words.next().map(str::parse::<f32>) {
                Some(Ok(_)) => None,
                _ => Some("value is not a number"),
            },
            Some("illum") => match words.next().map(str::parse::<u8>) {
                Some(Ok(_)) => None,
                _ => Some("illumination model is not a number from 0 to 255"),
            },
            Some(
                key @ ("map_Ka" | "map_Kd" | "map_Ks" | "map_Ns" | "map_ns" | "map_NS" | "map_Bump"
                | "map_bump" | "bump" | "map_d"),
            ) => {
                // tobj takes the texture name from a fixed byte offset of the line.
                let skip = match key {
                    "map_Bump" | "map_bump" => 8,
                    "bump" => 4,
                    "map_d" => 5,
                    _ => 6,
                };
                match trimmed.get(skip..).map(str::trim) {
                    Some(name) if !name.is_empty() => None,
                    _ => Some("texture map without a file name"),
                }
            }
            _ => None,
        };
        if let Some(problem) = problem {
            warnings.warn_in(Some(file), Some(line.number), || {
                format!("{problem}; line ignored")
            });
            fixes.push(Fix::delete(line.start..line.start + line.text.len()));
        }
        if let Some(cr) = line.lone_cr {
            fixes.push(Fix {
                range: cr..cr + 1,
                with: Cow::Borrowed("\n"),
            });
        }
    }
    fixes
}

/// Warns about each `usemtl` name that no loaded library defines.
fn warn_unknown_materials(found: &Scan<'_>, materials: &Materials, warnings: &mut Warnings) {
    let names: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    for &(name, line) in &found.material_uses {
        if !names.contains(name) {
            warnings.warn(Some(line), || {
                format!(
                    "material `{name}` is not defined in any material library; default colour used"
                )
            });
        }
    }
}

// ---------------------------------------------------------------------------------------
// Step 4: meshes and the scene

fn build_scene(
    path: &Path,
    models: Models,
    materials: &Materials,
    found: &Scan<'_>,
    mut warnings: Warnings,
) -> ImportedScene {
    let root_name = path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "obj".to_owned());
    let mut nodes = vec![ImportedNode {
        name: root_name,
        parent: None,
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
        mesh: None,
        visible: true,
    }];
    let mut meshes = Vec::new();
    let mut clipper = EarClipper::default();
    for model in models {
        let Some(mesh) = build_mesh(model, materials, found, &mut warnings, &mut clipper) else {
            continue;
        };
        nodes.push(ImportedNode {
            name: mesh.name.clone(),
            parent: Some(0),
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            mesh: Some(meshes.len()),
            visible: true,
        });
        meshes.push(mesh);
    }
    if meshes.is_empty() {
        warnings.warn(None, || {
            "the file has no faces; the scene is empty".to_owned()
        });
    }
    ImportedScene {
        nodes,
        meshes,
        warnings: warnings.finish(),
    }
}

/// Turns one tobj model into a mesh, or `None` when it has no triangles.
fn build_mesh(
    model: tobj::Model,
    materials: &Materials,
    found: &Scan<'_>,
    warnings: &mut Warnings,
    clipper: &mut EarClipper,
) -> Option<ImportedMesh> {
    let tobj::Model { mesh, name } = model;
    let positions: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let vertex_count = positions.len();
    let mut indices = Vec::with_capacity(mesh.indices.len());
    let mut fallbacks = 0usize;
    if mesh.face_arities.is_empty() {
        // tobj leaves the arities empty when every face is a triangle.
        let whole = mesh.indices.len() - mesh.indices.len() % 3;
        indices.extend_from_slice(&mesh.indices[..whole]);
    } else {
        let mut start = 0;
        for &arity in &mesh.face_arities {
            let end = start + arity as usize;
            let Some(face) = mesh.indices.get(start..end) else {
                break;
            };
            start = end;
            if face.iter().any(|&i| i as usize >= vertex_count) {
                continue;
            }
            if triangulate_face(&positions, face, &mut indices, clipper) == Triangulated::Fan {
                fallbacks += 1;
            }
        }
    }
    // tobj only makes in-range indices; this keeps the documented guarantee regardless.
    if indices.iter().any(|&i| i as usize >= vertex_count) {
        let mut kept = Vec::with_capacity(indices.len());
        for tri in indices.chunks_exact(3) {
            if tri.iter().all(|&i| (i as usize) < vertex_count) {
                kept.extend_from_slice(tri);
            }
        }
        indices = kept;
    }
    if indices.is_empty() {
        return None;
    }
    if fallbacks > 0 {
        warnings.warn(None, || {
            format!(
                "{fallbacks} degenerate polygon(s) in `{name}` could not be ear-clipped; \
                 fan-triangulated instead"
            )
        });
    }
    let normals = match file_normals(&mesh.normals, vertex_count) {
        FileNormals::Usable(mut normals, zero) => {
            if zero > 0 {
                // A `vn 0 0 0` (the spider has one) gives no direction; those vertices
                // get computed normals, the others keep the file's.
                warnings.warn(None, || {
                    format!(
                        "{zero} vertex normal(s) of `{name}` have length 0; \
                         computed normals used for them"
                    )
                });
                let computed = crate::compute_vertex_normals(&positions, &indices);
                for (normal, computed) in normals.iter_mut().zip(computed) {
                    if *normal == Vec3::ZERO {
                        *normal = computed;
                    }
                }
            }
            normals
        }
        problem => {
            match problem {
                FileNormals::Partial => warnings.warn(None, || {
                    format!(
                        "some vertices of `{name}` have no normal in the file; \
                         all its normals are computed instead"
                    )
                }),
                FileNormals::NonFinite => warnings.warn(found.first_non_finite_normal, || {
                    format!(
                        "`{name}` uses a normal that is NaN or infinite; \
                         its normals are computed instead"
                    )
                }),
                FileNormals::Usable(..) | FileNormals::Absent => {}
            }
            crate::compute_vertex_normals(&positions, &indices)
        }
    };
    let color = mesh_color(mesh.material_id, materials, warnings);
    Some(ImportedMesh {
        name,
        positions,
        indices,
        normals: Some(normals),
        color,
    })
}

/// What the file's normals are good for.
enum FileNormals {
    /// Every vertex has a finite normal: normalised, with the number of zero-length ones
    /// (left as zero, to be replaced).
    Usable(Vec<Vec3>, usize),
    /// The mesh has no normals from the file.
    Absent,
    /// Only some vertices have one: tobj's single index then gives fewer normals than
    /// positions, so they cannot be matched to vertices.
    Partial,
    /// Some normal is NaN or infinite.
    NonFinite,
}

fn file_normals(flat: &[f32], vertex_count: usize) -> FileNormals {
    if flat.is_empty() {
        return FileNormals::Absent;
    }
    if flat.len() != vertex_count * 3 {
        return FileNormals::Partial;
    }
    let mut normals = Vec::with_capacity(vertex_count);
    let mut zero = 0;
    for n in flat.chunks_exact(3) {
        let n = DVec3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]));
        if !n.is_finite() {
            return FileNormals::NonFinite;
        }
        match n.try_normalize() {
            Some(unit) => normals.push(unit.as_vec3()),
            None => {
                zero += 1;
                normals.push(Vec3::ZERO);
            }
        }
    }
    FileNormals::Usable(normals, zero)
}

/// The material's diffuse colour `Kd`, clamped to [0, 1], or [`DEFAULT_COLOR`].
fn mesh_color(material: Option<usize>, materials: &Materials, warnings: &mut Warnings) -> [f32; 4] {
    let Some(material) = material.and_then(|id| materials.get(id)) else {
        return DEFAULT_COLOR;
    };
    let Some(kd) = material.diffuse else {
        return DEFAULT_COLOR;
    };
    if !kd.iter().all(|c| c.is_finite()) {
        warnings.warn(None, || {
            format!(
                "material `{}` has a non-finite Kd; default colour used",
                material.name
            )
        });
        return DEFAULT_COLOR;
    }
    [
        kd[0].clamp(0.0, 1.0),
        kd[1].clamp(0.0, 1.0),
        kd[2].clamp(0.0, 1.0),
        1.0,
    ]
}

// ---------------------------------------------------------------------------------------
// Triangulation

/// How a polygon was triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Triangulated {
    /// Correctly (triangles as is, quads by their valid diagonal, n-gons by ear clipping
    /// or, when strictly convex, the equivalent fan).
    Exact,
    /// Degenerate polygon: fan over the vertices ear clipping could not reduce.
    Fan,
}

/// Appends the triangles of one face (arity >= 3) to `out`, keeping its winding. Always
/// `arity - 2` triangles, so that triangle indices are predictable.
fn triangulate_face(
    positions: &[Vec3],
    face: &[u32],
    out: &mut Vec<u32>,
    clipper: &mut EarClipper,
) -> Triangulated {
    match face.len() {
        0..=2 => Triangulated::Exact,
        3 => {
            out.extend_from_slice(face);
            Triangulated::Exact
        }
        4 => {
            triangulate_quad(positions, face, out);
            Triangulated::Exact
        }
        _ => clipper.triangulate(positions, face, out),
    }
}

/// Splits a quad along 0-2 (the usual split) unless that diagonal lies outside a concave
/// quad, then along 1-3. "Outside" means one of the two triangles faces against the
/// quad's Newell normal.
fn triangulate_quad(positions: &[Vec3], face: &[u32], out: &mut Vec<u32>) {
    let [a, b, c, d] =
        [face[0], face[1], face[2], face[3]].map(|i| positions[i as usize].as_dvec3());
    let normal = (c - a).cross(d - b);
    let facing = |p: DVec3, q: DVec3, r: DVec3| (q - p).cross(r - p).dot(normal);
    let split_13 = (facing(a, b, c) < 0.0 || facing(a, c, d) < 0.0)
        && facing(a, b, d) >= 0.0
        && facing(b, c, d) >= 0.0;
    if split_13 {
        out.extend_from_slice(&[face[0], face[1], face[3], face[1], face[2], face[3]]);
    } else {
        out.extend_from_slice(&[face[0], face[1], face[2], face[0], face[2], face[3]]);
    }
}

/// Twice the signed area of the 2D triangle (a, b, c): > 0 when counter-clockwise.
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Ear clipping for polygons with 5 or more vertices, with buffers kept between faces.
/// Its work is bounded by [`EAR_WORK_PER_VERTEX`], so that hostile polygons cannot make
/// it quadratic.
///
/// The polygon is projected along the dominant axis of its Newell normal (the best-fit
/// plane's normal), oriented so that it winds counter-clockwise. Dropping a coordinate
/// keeps f32 inputs exact in f64, so orientation signs are reliable. An ear is a strictly
/// convex vertex whose triangle contains no other remaining non-convex vertex (closed
/// test, skipping points at the ear's own corners, which a polygon with a bridge to a
/// hole has twice). After clipping, the search skips one vertex (as earcut does), which
/// gives fewer slivers.
#[derive(Default)]
struct EarClipper {
    points: Vec<DVec2>,
    prev: Vec<usize>,
    next: Vec<usize>,
    convex: Vec<bool>,
    alive: Vec<bool>,
    grid: PointGrid,
}

impl EarClipper {
    fn triangulate(
        &mut self,
        positions: &[Vec3],
        face: &[u32],
        out: &mut Vec<u32>,
    ) -> Triangulated {
        let n = face.len();
        if !self.project(positions, face) {
            fan(face, out);
            return Triangulated::Fan;
        }
        if self.is_strictly_convex() {
            // Ear clipping from vertex 1 gives this fan too; skip the work.
            fan(face, out);
            return Triangulated::Exact;
        }
        self.prev.clear();
        self.prev.extend((0..n).map(|i| (i + n - 1) % n));
        self.next.clear();
        self.next.extend((0..n).map(|i| (i + 1) % n));
        self.alive.clear();
        self.alive.resize(n, true);
        self.convex.clear();
        for i in 0..n {
            let convex = self.is_convex_vertex(i);
            self.convex.push(convex);
        }
        let use_grid = n > EAR_GRID_MIN_VERTICES;
        if use_grid {
            self.grid.build(&self.points, &self.convex);
        }

        let budget = EAR_WORK_PER_VERTEX
            .saturating_mul(n)
            .saturating_add(EAR_WORK_BASE);
        let mut work = 0usize;
        let mut remaining = n;
        let mut ear = 1 % n;
        let mut stop = ear;
        while remaining > 3 {
            if work > budget {
                // Far more work than any simple polygon needs: the polygon overlaps itself
                // everywhere. Fan the rest so that the time stays linear.
                self.fan_remaining(ear, face, out);
                return Triangulated::Fan;
            }
            work += 1;
            let (a, c) = (self.prev[ear], self.next[ear]);
            if self.is_ear(a, ear, c, use_grid, &mut work) {
                out.extend_from_slice(&[face[a], face[ear], face[c]]);
                self.next[a] = c;
                self.prev[c] = a;
                self.alive[ear] = false;
                remaining -= 1;
                self.update_convexity(a, use_grid);
                self.update_convexity(c, use_grid);
                ear = self.next[c];
                stop = ear;
                continue;
            }
            ear = c;
            if ear == stop {
                // A whole round without an ear: the rest is degenerate (collinear,
                // self-intersecting). Fan it so that the triangle count stays n - 2.
                self.fan_remaining(ear, face, out);
                return Triangulated::Fan;
            }
        }
        out.extend_from_slice(&[face[self.prev[ear]], face[ear], face[self.next[ear]]]);
        Triangulated::Exact
    }

    /// Fills `points` with the polygon projected to 2D, counter-clockwise. `false` when
    /// the polygon has no area (Newell normal zero or not finite).
    fn project(&mut self, positions: &[Vec3], face: &[u32]) -> bool {
        let point = |i: u32| positions[i as usize].as_dvec3();
        let origin = point(face[0]);
        let mut normal = DVec3::ZERO;
        let mut previous = DVec3::ZERO;
        for &i in face.iter().skip(1).chain(std::iter::once(&face[0])) {
            let current = point(i) - origin;
            normal += previous.cross(current);
            previous = current;
        }
        if !normal.is_finite() || normal == DVec3::ZERO {
            return false;
        }
        let abs = normal.abs();
        // (u, v, w) cyclic, so that counter-clockwise in (u, v) means normal[w] > 0.
        let (u, v, w) = if abs.x >= abs.y && abs.x >= abs.z {
            (1, 2, 0)
        } else if abs.y >= abs.z {
            (2, 0, 1)
        } else {
            (0, 1, 2)
        };
        let flip = normal[w] < 0.0;
        self.points.clear();
        self.points.extend(face.iter().map(|&i| {
            let p = positions[i as usize].as_dvec3();
            if flip {
                DVec2::new(p[v], p[u])
            } else {
                DVec2::new(p[u], p[v])
            }
        }));
        true
    }

    /// All turns strictly left and the boundary winds once (the x direction of the edges
    /// changes sign at most twice; a pentagram turns left everywhere but winds twice).
    fn is_strictly_convex(&self) -> bool {
        let points = &self.points;
        let n = points.len();
        let mut first_sign = 0.0;
        let mut last_sign = 0.0;
        let mut changes = 0;
        for i in 0..n {
            let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
            if orient(a, b, c) <= 0.0 {
                return false;
            }
            let dx = b.x - a.x;
            if dx != 0.0 {
                let sign = dx.signum();
                if last_sign != 0.0 && sign != last_sign {
                    changes += 1;
                }
                if first_sign == 0.0 {
                    first_sign = sign;
                }
                last_sign = sign;
            }
        }
        if last_sign != first_sign {
            changes += 1;
        }
        changes <= 2
    }

    fn is_convex_vertex(&self, i: usize) -> bool {
        orient(
            self.points[self.prev[i]],
            self.points[i],
            self.points[self.next[i]],
        ) > 0.0
    }

    fn update_convexity(&mut self, i: usize, use_grid: bool) {
        let convex = self.is_convex_vertex(i);
        // Clipping an ear of a simple polygon only makes its neighbours more convex; a
        // degenerate polygon can do the opposite, and then the grid must know the vertex.
        if use_grid && self.convex[i] && !convex {
            self.grid.insert(i, self.points[i]);
        }
        self.convex[i] = convex;
    }

    /// Fans the polygon that is left (linked through `next`) from `first`: n - 2 triangles
    /// in all, whatever was clipped before.
    fn fan_remaining(&self, first: usize, face: &[u32], out: &mut Vec<u32>) {
        let mut v = self.next[first];
        while self.next[v] != first {
            out.extend_from_slice(&[face[first], face[v], face[self.next[v]]]);
            v = self.next[v];
        }
    }

    /// Whether (a, b, c) is an ear; adds the vertices it tested to `work`.
    fn is_ear(&self, a: usize, b: usize, c: usize, use_grid: bool, work: &mut usize) -> bool {
        let (pa, pb, pc) = (self.points[a], self.points[b], self.points[c]);
        if orient(pa, pb, pc) <= 0.0 {
            return false;
        }
        let min = pa.min(pb).min(pc);
        let max = pa.max(pb).max(pc);
        let mut blocks = |p: usize| {
            *work += 1;
            if !self.alive[p] || self.convex[p] || p == a || p == b || p == c {
                return false;
            }
            let q = self.points[p];
            if q.x < min.x || q.x > max.x || q.y < min.y || q.y > max.y {
                return false;
            }
            if q == pa || q == pb || q == pc {
                return false;
            }
            orient(pa, pb, q) >= 0.0 && orient(pb, pc, q) >= 0.0 && orient(pc, pa, q) >= 0.0
        };
        if use_grid {
            let mut cells = 0;
            let blocked = self.grid.any_in(min, max, &mut cells, blocks);
            *work += cells;
            !blocked
        } else {
            let mut p = self.next[c];
            while p != a {
                if blocks(p) {
                    return false;
                }
                p = self.next[p];
            }
            true
        }
    }
}

/// A uniform grid over the polygon's bounding box holding the vertices that may block
/// ears (non-convex ones), so that the ear test of a big polygon looks at few of them.
#[derive(Default)]
struct PointGrid {
    min: DVec2,
    cells_per_unit: DVec2,
    side: usize,
    cells: Vec<Vec<usize>>,
}

impl PointGrid {
    fn build(&mut self, points: &[DVec2], convex: &[bool]) {
        let candidates = convex.iter().filter(|&&c| !c).count();
        let side = ((candidates as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let (mut min, mut max) = (points[0], points[0]);
        for &p in points {
            min = min.min(p);
            max = max.max(p);
        }
        let extent = max - min;
        let scale = |e: f64| if e > 0.0 { side as f64 / e } else { 0.0 };
        self.min = min;
        self.cells_per_unit = DVec2::new(scale(extent.x), scale(extent.y));
        self.side = side;
        for cell in &mut self.cells {
            cell.clear();
        }
        self.cells.resize_with(side * side, Vec::new);
        for (i, &p) in points.iter().enumerate() {
            if !convex[i] {
                self.insert(i, p);
            }
        }
    }

    fn cell(&self, p: DVec2) -> (usize, usize) {
        let rel = (p - self.min) * self.cells_per_unit;
        let clamp = |x: f64| (x.max(0.0) as usize).min(self.side - 1);
        (clamp(rel.x), clamp(rel.y))
    }

    fn insert(&mut self, i: usize, p: DVec2) {
        let (x, y) = self.cell(p);
        self.cells[y * self.side + x].push(i);
    }

    /// Whether `test` holds for a point in a cell that overlaps the box; counts the cells
    /// looked at in `cells`.
    fn any_in(
        &self,
        min: DVec2,
        max: DVec2,
        cells: &mut usize,
        mut test: impl FnMut(usize) -> bool,
    ) -> bool {
        let (x0, y0) = self.cell(min);
        let (x1, y1) = self.cell(max);
        for y in y0..=y1 {
            for x in x0..=x1 {
                *cells += 1;
                if self.cells[y * self.side + x].iter().any(|&i| test(i)) {
                    return true;
                }
            }
        }
        false
    }
}

/// Fan from the first vertex: (0, i, i + 1).
fn fan(face: &[u32], out: &mut Vec<u32>) {
    for i in 1..face.len() - 1 {
        out.extend_from_slice(&[face[0], face[i], face[i + 1]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_area_2d(points: &[DVec2], tri: &[u32]) -> f64 {
        orient(
            points[tri[0] as usize],
            points[tri[1] as usize],
            points[tri[2] as usize],
        ) / 2.0
    }

    fn clip(points2: &[[f32; 2]]) -> (Vec<u32>, Triangulated) {
        let positions: Vec<Vec3> = points2.iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect();
        let face: Vec<u32> = (0..positions.len() as u32).collect();
        let mut out = Vec::new();
        let mut clipper = EarClipper::default();
        let how = triangulate_face(&positions, &face, &mut out, &mut clipper);
        (out, how)
    }

    #[test]
    fn concave_polygon_triangles_cover_it_exactly() {
        // An L shape: vertex 3 is reflex, a fan from 0 would leave the polygon.
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let (tris, how) = clip(&l);
        assert_eq!(how, Triangulated::Exact);
        assert_eq!(tris.len(), 12);
        let points: Vec<DVec2> = l
            .iter()
            .map(|p| DVec2::new(p[0].into(), p[1].into()))
            .collect();
        let total: f64 = tris.chunks(3).map(|t| tri_area_2d(&points, t)).sum();
        assert!((total - 3.0).abs() < 1e-12);
        assert!(tris.chunks(3).all(|t| tri_area_2d(&points, t) > 0.0));
    }

    #[test]
    fn convex_quad_uses_the_usual_split_and_concave_quad_the_other() {
        let (tris, _) = clip(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(tris, [0, 1, 2, 0, 2, 3]);
        // Dart: vertex 1 is reflex, so the 0-2 diagonal lies outside.
        let (tris, _) = clip(&[[0.0, 0.0], [1.0, 0.8], [2.0, 0.0], [1.0, 2.0]]);
        assert_eq!(tris, [0, 1, 3, 1, 2, 3]);
    }

    #[test]
    fn collinear_polygon_falls_back_to_a_fan() {
        let (tris, how) = clip(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]]);
        assert_eq!(how, Triangulated::Fan);
        assert_eq!(tris.len(), 9);
    }

    /// The line and message of the scan's error, or `None` when the scan passes.
    fn scan_error(text: &str, limit: usize) -> Option<(usize, String)> {
        let path = Path::new("limit.obj");
        let mut warnings = Warnings::new(path);
        match scan(text, path, &mut warnings, limit) {
            Ok(_) => None,
            Err(ImportError::Parse { line, message, .. }) => Some((line, message)),
            Err(other) => panic!("{other}"),
        }
    }

    #[test]
    fn element_limits_are_checked_at_the_line_that_crosses_them() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\nf 1 2 3\nvt 0 0\nvn 0 0 1\n";
        // A quad makes 2 triangles (6 indices) and a triangle 1 (3): 9 in all.
        assert_eq!(scan_error(text, 9), None);
        let (line, message) = scan_error(text, 8).unwrap();
        assert_eq!(line, 6, "{message}");
        assert!(message.contains("9 triangle indices"), "{message}");
        assert!(message.contains("limit of 8"), "{message}");
        let (line, message) = scan_error(text, 5).unwrap();
        assert_eq!(line, 5, "{message}");
        assert!(message.contains("4-gon"), "{message}");
        // Four `v` lines cross a limit of 3 at the fourth.
        let (line, message) = scan_error(text, 3).unwrap();
        assert_eq!(line, 4, "{message}");
        assert!(message.contains("`v`"), "{message}");
        // `vt` and `vn` lines count too.
        let (line, message) = scan_error("vt 0 0\nvt 1 1\n", 1).unwrap();
        assert_eq!(line, 2, "{message}");
        assert!(message.contains("`vt`"), "{message}");
        let (line, message) = scan_error("vn 0 0 1\nvn 0 1 0\n", 1).unwrap();
        assert_eq!(line, 2, "{message}");
        assert!(message.contains("`vn`"), "{message}");
        // Dropped faces (fewer than 3 vertices) make no triangles.
        assert_eq!(scan_error("v 0 0 0\nf 1 1\nf 1\n", 1), None);
    }

    #[test]
    fn sandbox_refuses_escapes() {
        let dir = Path::new("/models/a");
        assert_eq!(
            sandboxed_path(dir, "x.mtl").unwrap(),
            Path::new("/models/a/x.mtl")
        );
        assert_eq!(
            sandboxed_path(dir, "sub\\x.mtl").unwrap(),
            Path::new("/models/a/sub/x.mtl")
        );
        assert_eq!(
            sandboxed_path(dir, "./sub/../x.mtl").unwrap(),
            Path::new("/models/a/x.mtl")
        );
        assert!(sandboxed_path(dir, "../x.mtl").is_err());
        assert!(sandboxed_path(dir, "sub/../../x.mtl").is_err());
        assert!(sandboxed_path(dir, "..\\..\\etc\\passwd").is_err());
        assert!(sandboxed_path(dir, "/etc/passwd").is_err());
        assert!(sandboxed_path(dir, "C:\\models\\x.mtl").is_err());
        assert!(sandboxed_path(dir, ".").is_err());
    }

    #[test]
    fn lines_split_like_tobj_plus_lone_cr() {
        let lines: Vec<(usize, &str, Option<usize>)> = Lines::new("a\r\nb\rc\n\nd\r")
            .map(|l| (l.number, l.text, l.lone_cr))
            .collect();
        assert_eq!(
            lines,
            [
                (1, "a", None),
                (2, "b", Some(4)),
                (3, "c", None),
                (4, "", None),
                (5, "d", None)
            ]
        );
        assert_eq!(line_of_offset(b"a\r\nb\rc\n\nd", 9), 5);
    }
}
