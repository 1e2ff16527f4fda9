//! ASCII STL: `solid NAME`, facets of `facet normal nx ny nz`, `outer loop`, three
//! `vertex x y z`, `endloop`, `endfacet`, then `endsolid [NAME]`; several solids may follow
//! one another.
//!
//! The reader works on words (split at ASCII white space) with their line numbers, so
//! that statements split or joined across lines differently from the usual layout still
//! read, and every error names a line. Keywords are matched in any case (some writers use
//! upper case). The words after `solid` up to the end of the line are the name; the
//! facet normal's words are skipped unread (normals are recomputed). Bytes that are not
//! UTF-8 only matter inside a number (which then is not one) or a name (decoded lossily).

use std::path::Path;

use glam::Vec3;

use super::{MAX_TRIANGLES, Solid, clean_name};
use crate::import::{ImportError, ImportWarning};

/// Words of the text with their 1-based line numbers.
struct Words<'a> {
    bytes: &'a [u8],
    at: usize,
    line: usize,
    /// The line of the last word returned, where errors at the end of the file point.
    last_line: usize,
}

impl<'a> Words<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        Self {
            bytes,
            at: 0,
            line: 1,
            last_line: 1,
        }
    }

    /// The next word and its line, or `None` at the end of the text.
    fn next(&mut self) -> Option<(&'a [u8], usize)> {
        while let Some(&b) = self.bytes.get(self.at) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.at += 1;
        }
        if self.at == self.bytes.len() {
            return None;
        }
        let start = self.at;
        while self
            .bytes
            .get(self.at)
            .is_some_and(|b| !b.is_ascii_whitespace())
        {
            self.at += 1;
        }
        self.last_line = self.line;
        Some((&self.bytes[start..self.at], self.line))
    }

    /// The rest of the current line (the line ending not included).
    fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.at;
        while self.bytes.get(self.at).is_some_and(|&b| b != b'\n') {
            self.at += 1;
        }
        &self.bytes[start..self.at]
    }
}

/// A word as errors show it: lossily decoded, at most 40 characters.
fn shown(word: &[u8]) -> String {
    let text = String::from_utf8_lossy(word);
    match text.char_indices().nth(40) {
        Some((cut, _)) => format!("{}...", &text[..cut]),
        None => text.into_owned(),
    }
}

/// Reads every solid of an ASCII STL file.
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<Vec<Solid>, ImportError> {
    let error = |line: usize, message: String| ImportError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Text has no NUL bytes; without this check a binary file that starts with `solid`
    // and has no line break would read as one long solid name.
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        return Err(error(line, "a NUL byte: not an ASCII STL".to_owned()));
    }
    let mut words = Words::new(bytes);
    let mut solids = Vec::new();
    let mut facets = 0usize;
    while let Some((word, line)) = words.next() {
        if !word.eq_ignore_ascii_case(b"solid") {
            let expected = if solids.is_empty() {
                "`solid`"
            } else {
                "`solid` or the end of the file"
            };
            return Err(error(
                line,
                format!("expected {expected}, found `{}`", shown(word)),
            ));
        }
        let mut solid = Solid {
            name: clean_name(words.rest_of_line()),
            corners: Vec::new(),
            warnings: Vec::new(),
        };
        loop {
            let Some((word, line)) = words.next() else {
                solid.warnings.push(ImportWarning {
                    path: path.to_path_buf(),
                    line: Some(words.last_line),
                    message: format!(
                        "the file ends without `endsolid` for solid `{}`; its facets are kept",
                        solid.name
                    ),
                });
                solids.push(solid);
                return Ok(solids);
            };
            if word.eq_ignore_ascii_case(b"endsolid") {
                words.rest_of_line();
                break;
            }
            if !word.eq_ignore_ascii_case(b"facet") {
                return Err(error(
                    line,
                    format!("expected `facet` or `endsolid`, found `{}`", shown(word)),
                ));
            }
            if facets == MAX_TRIANGLES {
                return Err(error(
                    line,
                    format!("more than {MAX_TRIANGLES} facets; riss reads at most that many"),
                ));
            }
            facets += 1;
            read_facet(&mut words, line, &mut solid.corners).map_err(|(l, m)| error(l, m))?;
        }
        solids.push(solid);
    }
    if solids.is_empty() {
        return Err(error(words.last_line, "no `solid` in the file".to_owned()));
    }
    Ok(solids)
}

/// An error inside a facet: the line and what is wrong.
type FacetError = (usize, String);

/// Reads one facet after its `facet` word (at `facet_line`), adding its three corners.
fn read_facet<'a>(
    words: &mut Words<'a>,
    facet_line: usize,
    corners: &mut Vec<Vec3>,
) -> Result<(), FacetError> {
    let next = |expected: &str, words: &mut Words<'a>| match words.next() {
        Some(word) => Ok(word),
        None => Err((
            words.last_line,
            format!("the file ends inside the facet of line {facet_line} (expected {expected})"),
        )),
    };
    // `normal nx ny nz` (skipped), then `outer loop`. Up to four words may come before
    // `outer`, so that a malformed normal is no reason to refuse the facet.
    let mut skipped = 0;
    loop {
        let (word, line) = next("`outer loop`", words)?;
        if word.eq_ignore_ascii_case(b"outer") {
            break;
        }
        skipped += 1;
        if skipped > 4 {
            return Err((
                line,
                format!("expected `outer loop`, found `{}`", shown(word)),
            ));
        }
    }
    let (word, line) = next("`loop`", words)?;
    if !word.eq_ignore_ascii_case(b"loop") {
        return Err((line, format!("expected `loop`, found `{}`", shown(word))));
    }
    for corner in 0..3 {
        let (word, line) = next("`vertex`", words)?;
        if !word.eq_ignore_ascii_case(b"vertex") {
            let what = if word.eq_ignore_ascii_case(b"endloop") {
                format!("the facet of line {facet_line} has {corner} vertices; a facet needs 3")
            } else {
                format!("expected `vertex`, found `{}`", shown(word))
            };
            return Err((line, what));
        }
        let mut point = [0.0f32; 3];
        for value in &mut point {
            let (word, line) = next("a coordinate", words)?;
            *value = std::str::from_utf8(word)
                .ok()
                .and_then(|text| text.parse::<f32>().ok())
                .ok_or_else(|| {
                    (
                        line,
                        format!("expected a coordinate, found `{}`", shown(word)),
                    )
                })?;
            if !value.is_finite() {
                return Err((
                    line,
                    format!(
                        "vertex coordinate `{}` is not finite (NaN, infinite or too large \
                         for f32)",
                        shown(word)
                    ),
                ));
            }
        }
        corners.push(Vec3::from_array(point));
    }
    let (word, line) = next("`endloop`", words)?;
    if word.eq_ignore_ascii_case(b"vertex") {
        return Err((
            line,
            format!("the facet of line {facet_line} has more than 3 vertices"),
        ));
    }
    if !word.eq_ignore_ascii_case(b"endloop") {
        return Err((line, format!("expected `endloop`, found `{}`", shown(word))));
    }
    let (word, line) = next("`endfacet`", words)?;
    if !word.eq_ignore_ascii_case(b"endfacet") {
        return Err((
            line,
            format!("expected `endfacet`, found `{}`", shown(word)),
        ));
    }
    Ok(())
}
