//! Step 2: the validating scan. One linear pass over the lines, with running
//! `v`/`vt`/`vn` counts, rejects what tobj would reject (with the line, which tobj never
//! reports) or accept wrongly, and records the text edits ([`Fix`]) that make tobj read
//! the rest as intended.

use std::borrow::Cow;
use std::collections::HashSet;
use std::ops::Range;
use std::path::Path;

use super::lex::{Line, Lines};
use super::{Warnings, parse_error};
use crate::import::ImportError;

/// Replace the bytes `range` of the text with `with`, before tobj sees it.
#[derive(Debug)]
pub(super) struct Fix {
    /// The bytes replaced.
    pub(super) range: Range<usize>,
    /// What they are replaced with.
    pub(super) with: Cow<'static, str>,
}

impl Fix {
    /// Deletes the bytes `range`.
    pub(super) fn delete(range: Range<usize>) -> Self {
        Self {
            range,
            with: Cow::Borrowed(""),
        }
    }
}

/// Applies fixes sorted by start and not overlapping; no copy when there are none.
pub(super) fn apply_fixes<'a>(text: &'a str, fixes: &[Fix]) -> Cow<'a, str> {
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

/// What the scan learned about the file, and the edits tobj needs.
#[derive(Default)]
pub(super) struct Scan<'a> {
    /// The edits tobj needs, sorted by start.
    pub(super) fixes: Vec<Fix>,
    /// `v`, `vt`, `vn` lines seen so far (at the end: in the file).
    counts: [usize; 3],
    /// Triangle indices the faces so far make after triangulation (3 per triangle).
    triangle_indices: usize,
    /// Each material name used by `usemtl`, with the first line using it.
    pub(super) material_uses: Vec<(&'a str, usize)>,
    /// Line of each `mtllib` that tobj will act on, in order: the k-th call of the
    /// material loader is for the k-th entry.
    pub(super) mtllib_lines: Vec<usize>,
    /// First `vn` line with a NaN or infinite component.
    pub(super) first_non_finite_normal: Option<usize>,
    coloured_vertices: usize,
    uncoloured_vertices: usize,
    /// A `v` line with 6 values whose colour part is not 3 numbers.
    bad_colour: bool,
}

impl Scan<'_> {
    /// Whether the file has `vt` or `vn` lines (tobj must then use one index for all).
    pub(super) fn has_texcoords_or_normals(&self) -> bool {
        self.counts[1] > 0 || self.counts[2] > 0
    }

    /// Whether colours must be cut off every `v` line before tobj reads the text.
    pub(super) fn needs_colour_strip(&self) -> bool {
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
/// [`super::MAX_ELEMENTS`] (smaller in tests).
pub(super) fn scan<'a>(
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
pub(super) fn colour_strip_fixes(text: &str) -> Vec<Fix> {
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::import::obj::Warnings;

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
}
