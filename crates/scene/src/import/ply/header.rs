//! The PLY header: the `ply` magic line, `format`, `element` and `property` declarations,
//! `comment` and `obj_info` lines, up to `end_header`.
//!
//! Lines end with `\n` or `\r\n`. The body starts right after the line end of
//! `end_header` and nothing more is skipped: a binary body may begin with a byte that
//! looks like white space (`cube_binary_starts_with_nl.ply` starts with `0x0a`).

use super::{Fail, PlyLocation};

/// A PLY scalar type (each has two spellings: `uchar` and `uint8`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(word: &str) -> Option<Self> {
        Some(match word {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes in a binary body.
    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The name PLY writers use most (`uchar`, not `uint8`).
    pub(super) fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }
}

/// What a property holds: one scalar, or a list of scalars preceded by its length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum PropertyKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
pub(super) struct Property {
    pub name: String,
    pub kind: PropertyKind,
    /// 1-based header line of the declaration.
    pub line: usize,
}

#[derive(Debug, Clone)]
pub(super) struct Element {
    pub name: String,
    /// The declared number of entries; checked against the body before anything is
    /// allocated for it.
    pub count: u64,
    pub properties: Vec<Property>,
    /// 1-based header line of the declaration.
    pub line: usize,
}

impl Element {
    pub(super) fn property(&self, name: &str) -> Option<(usize, &Property)> {
        self.properties
            .iter()
            .enumerate()
            .find(|(_, p)| p.name == name)
    }

    /// The fewest bytes one entry can take: every scalar at its size (binary) or one
    /// character (ASCII), every list its length alone (an empty list).
    pub(super) fn min_entry_bytes(&self, encoding: Encoding) -> usize {
        self.properties
            .iter()
            .map(|p| match (encoding, p.kind) {
                (Encoding::Ascii, _) => 1,
                (_, PropertyKind::Scalar(s)) => s.size(),
                (_, PropertyKind::List { count, .. }) => count.size(),
            })
            .sum()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

#[derive(Debug)]
pub(super) struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// Byte offset of the body in the file.
    pub body_start: usize,
    /// Number of header lines (the body's first line is the next one).
    pub lines: usize,
    /// Lines that are not PLY keywords, read as comments: (line, text). Old Blender
    /// exporters write their credit line without `comment`.
    pub unknown_lines: Vec<(usize, String)>,
}

fn at_line(line: usize, message: impl Into<String>) -> Fail {
    Fail {
        location: PlyLocation::HeaderLine(line),
        message: message.into(),
    }
}

/// Splits off the next line (without its `\n` or `\r\n`); returns it and the offset of
/// the line after it, or `None` at the end of the bytes.
fn next_line(bytes: &[u8], start: usize) -> Option<(&[u8], usize)> {
    let rest = bytes.get(start..).filter(|rest| !rest.is_empty())?;
    let (line, next) = match rest.iter().position(|&b| b == b'\n') {
        Some(end) => (&rest[..end], start + end + 1),
        None => (rest, bytes.len()),
    };
    Some((line.strip_suffix(b"\r").unwrap_or(line), next))
}

/// Shows a header line in a message: lossy UTF-8, at most 60 characters.
fn shown(line: &[u8]) -> String {
    let text = String::from_utf8_lossy(line);
    let mut shown: String = text.chars().take(60).collect();
    if text.chars().count() > 60 {
        shown.push_str("...");
    }
    shown
}

/// Parses the header of `bytes`.
pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, Fail> {
    let Some((magic, mut next)) = next_line(bytes, 0) else {
        return Err(at_line(1, "the file is empty"));
    };
    if magic.trim_ascii_end() != b"ply" {
        return Err(at_line(
            1,
            format!(
                "not a PLY file: the first line is `{}`, not `ply`",
                shown(magic)
            ),
        ));
    }
    let mut number = 1;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut unknown_lines = Vec::new();
    loop {
        let Some((line, after)) = next_line(bytes, next) else {
            return Err(at_line(
                number,
                "the header ends without an `end_header` line",
            ));
        };
        number += 1;
        next = after;
        // Keywords and names are ASCII; a comment may hold anything.
        let words: Vec<&[u8]> = line
            .split(u8::is_ascii_whitespace)
            .filter(|w| !w.is_empty())
            .collect();
        let Some(&keyword) = words.first() else {
            continue;
        };
        let word = |i: usize| words.get(i).map(|w| String::from_utf8_lossy(w));
        match keyword {
            b"comment" | b"obj_info" => {}
            b"end_header" => {
                if words.len() > 1 {
                    return Err(at_line(number, "`end_header` takes no arguments"));
                }
                break;
            }
            b"format" => {
                if encoding.is_some() {
                    return Err(at_line(number, "a second `format` line"));
                }
                let (Some(kind), Some(version), None) = (word(1), word(2), word(3)) else {
                    return Err(at_line(
                        number,
                        format!(
                            "`{}`: expected `format ascii|binary_little_endian|binary_big_endian 1.0`",
                            shown(line)
                        ),
                    ));
                };
                encoding = Some(match &*kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::BinaryLittleEndian,
                    "binary_big_endian" => Encoding::BinaryBigEndian,
                    other => {
                        return Err(at_line(number, format!("unknown PLY format `{other}`")));
                    }
                });
                let major = version.split('.').next().unwrap_or_default();
                if major != "1" || version.parse::<f64>().is_err() {
                    return Err(at_line(
                        number,
                        format!("unsupported PLY version `{version}` (riss reads 1.0)"),
                    ));
                }
            }
            b"element" => {
                let (Some(name), Some(count), None) = (word(1), word(2), word(3)) else {
                    return Err(at_line(
                        number,
                        format!("`{}`: expected `element NAME COUNT`", shown(line)),
                    ));
                };
                let count: u64 = count.parse().map_err(|_| {
                    at_line(
                        number,
                        format!("element `{name}`: count `{count}` is not a whole number"),
                    )
                })?;
                if let Some(first) = elements.iter().find(|e| e.name == name) {
                    return Err(at_line(
                        number,
                        format!(
                            "element `{name}` is declared a second time (first on header line {})",
                            first.line
                        ),
                    ));
                }
                elements.push(Element {
                    name: name.into_owned(),
                    count,
                    properties: Vec::new(),
                    line: number,
                });
            }
            b"property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(at_line(number, "a `property` before any `element`"));
                };
                let (kind, name) = parse_property(&words, number, line)?;
                if element.properties.iter().any(|p| p.name == name) {
                    return Err(at_line(
                        number,
                        format!(
                            "property `{name}` of element `{}` is declared a second time",
                            element.name
                        ),
                    ));
                }
                element.properties.push(Property {
                    name,
                    kind,
                    line: number,
                });
            }
            _ => unknown_lines.push((number, shown(line))),
        }
    }
    let Some(encoding) = encoding else {
        return Err(at_line(2, "the header has no `format` line"));
    };
    Ok(Header {
        encoding,
        elements,
        body_start: next,
        lines: number,
        unknown_lines,
    })
}

/// `property TYPE NAME` or `property list COUNT_TYPE ITEM_TYPE NAME`.
fn parse_property(
    words: &[&[u8]],
    number: usize,
    line: &[u8],
) -> Result<(PropertyKind, String), Fail> {
    let text = |i: usize| {
        words
            .get(i)
            .map(|w| String::from_utf8_lossy(w).into_owned())
    };
    let scalar = |word: &str| {
        Scalar::parse(word)
            .ok_or_else(|| at_line(number, format!("unknown property type `{word}`")))
    };
    let expected = || {
        at_line(
            number,
            format!(
                "`{}`: expected `property TYPE NAME` or `property list COUNT_TYPE TYPE NAME`",
                shown(line)
            ),
        )
    };
    match words.len() {
        3 if words[1] != b"list" => {
            let (Some(ty), Some(name)) = (text(1), text(2)) else {
                return Err(expected());
            };
            Ok((PropertyKind::Scalar(scalar(&ty)?), name))
        }
        5 if words[1] == b"list" => {
            let (Some(count), Some(item), Some(name)) = (text(2), text(3), text(4)) else {
                return Err(expected());
            };
            let count = scalar(&count)?;
            if !count.is_integer() {
                return Err(at_line(
                    number,
                    format!(
                        "list `{name}`: its length type `{}` must be an integer type",
                        count.name()
                    ),
                ));
            }
            Ok((
                PropertyKind::List {
                    count,
                    item: scalar(&item)?,
                },
                name,
            ))
        }
        _ => Err(expected()),
    }
}
