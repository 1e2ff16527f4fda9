//! The PLY body: every element in header order, read from an ASCII or a binary source.
//! Vertex positions, normals and colours and face index lists are kept; every other
//! element and property is skipped by its declared type (a skipped list by its length).

use glam::Vec3;

use super::header::{Element, Encoding, Header, PropertyKind, Scalar};
use super::{BodyOffset, Fail, MAX_ELEMENTS, PlyLocation};

/// What the importer does with one property of an element, with its type.
#[derive(Debug, Clone, Copy)]
enum Step {
    /// Passes over the value or list.
    Skip(PropertyKind),
    /// Component 0, 1 or 2 of the position.
    Position(usize, Scalar),
    /// Component 0, 1 or 2 of the normal.
    Normal(usize, Scalar),
    /// Channel 0..4 (red, green, blue, alpha), and the factor that maps the stored value
    /// to [0, 1] (1/255 for `uchar`).
    Color(usize, Scalar, f64),
    /// The face's vertex index list.
    Indices { count: Scalar, item: Scalar },
}

/// The steps that skip every property of `element`.
fn skip_all(element: &Element) -> Vec<Step> {
    element
        .properties
        .iter()
        .map(|p| Step::Skip(p.kind))
        .collect()
}

/// Names of the colour channels, in channel order, with the spelling of Stanford scans.
const COLOR_NAMES: [[&str; 2]; 4] = [
    ["red", "diffuse_red"],
    ["green", "diffuse_green"],
    ["blue", "diffuse_blue"],
    ["alpha", "diffuse_alpha"],
];

/// The kept content of a body.
#[derive(Debug, Default)]
pub(super) struct Body {
    pub positions: Vec<Vec3>,
    /// The file's normals (possibly not finite), when the vertex has `nx`, `ny`, `nz`.
    pub normals: Option<Vec<Vec3>>,
    /// Sum of the vertex colours (sRGB-decoded red, green, blue; alpha) and how many
    /// vertices had a finite one, when the vertex has `red`, `green`, `blue`.
    pub color_sum: Option<([f64; 4], u64)>,
    /// Why the file's colours were not used (an unusual channel type).
    pub color_note: Option<String>,
    /// Vertex indices of the kept faces (3 or more corners each), in file order.
    pub corners: Vec<u32>,
    /// Corner count of each kept face.
    pub arities: Vec<u32>,
    /// Whether every kept face is a triangle (then `corners` is the triangle list).
    pub all_triangles: bool,
    /// Faces with fewer than 3 corners, dropped.
    pub dropped_faces: u64,
    /// Whether the file has a `face` element with entries.
    pub has_faces: bool,
    /// Names of skipped elements that hold geometry riss does not read (`tristrips`).
    pub skipped_geometry: Vec<String>,
    /// Bytes (binary) or non-blank lines (ASCII) after the last element.
    pub trailing: Option<String>,
}

fn at_header(line: usize, message: impl Into<String>) -> Fail {
    Fail {
        location: PlyLocation::HeaderLine(line),
        message: message.into(),
    }
}

/// The factor that maps a colour channel of type `ty` to [0, 1], if riss knows one.
fn color_scale(ty: Scalar) -> Option<f64> {
    match ty {
        Scalar::U8 => Some(1.0 / 255.0),
        Scalar::U16 => Some(1.0 / 65535.0),
        Scalar::F32 | Scalar::F64 => Some(1.0),
        _ => None,
    }
}

/// Decides what to keep of the vertex element: positions (required), and normals and
/// colours when all their components are there as scalars.
fn vertex_steps(element: &Element, out: &mut Body) -> Result<Vec<Step>, Fail> {
    let mut steps = skip_all(element);
    let scalar = |name: &str| -> Result<Option<(usize, Scalar)>, Fail> {
        match element.property(name) {
            None => Ok(None),
            Some((i, p)) => match p.kind {
                PropertyKind::Scalar(s) => Ok(Some((i, s))),
                PropertyKind::List { .. } => Err(at_header(
                    p.line,
                    format!("vertex property `{name}` must be a number, not a list"),
                )),
            },
        }
    };
    for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
        let Some((i, ty)) = scalar(name)? else {
            return Err(at_header(
                element.line,
                format!("element `vertex` has no property `{name}`"),
            ));
        };
        steps[i] = Step::Position(axis, ty);
    }
    if let [Some(x), Some(y), Some(z)] = [scalar("nx")?, scalar("ny")?, scalar("nz")?] {
        for (axis, (i, ty)) in [x, y, z].into_iter().enumerate() {
            steps[i] = Step::Normal(axis, ty);
        }
        out.normals = Some(Vec::new());
    }
    let mut channels = [None; 4];
    for (channel, names) in COLOR_NAMES.iter().enumerate() {
        for name in names {
            if let Some(found) = scalar(name)? {
                channels[channel] = Some(found);
                break;
            }
        }
    }
    if channels[..3].iter().all(Option::is_some) {
        let unknown = channels
            .iter()
            .flatten()
            .find(|(_, ty)| color_scale(*ty).is_none());
        if let Some((_, ty)) = unknown {
            out.color_note = Some(format!(
                "vertex colours of type `{}` are not read (riss reads uchar, ushort, float \
                 and double colours)",
                ty.name()
            ));
        } else {
            for (channel, (i, ty)) in channels
                .into_iter()
                .enumerate()
                .filter_map(|(c, f)| Some((c, f?)))
            {
                steps[i] = Step::Color(channel, ty, color_scale(ty).unwrap_or(1.0));
            }
            out.color_sum = Some(([0.0; 4], 0));
        }
    }
    Ok(steps)
}

/// Decides what to keep of the face element: its `vertex_indices` (or `vertex_index`)
/// list of integers.
fn face_steps(element: &Element) -> Result<Vec<Step>, Fail> {
    let mut steps = skip_all(element);
    let found = element
        .property("vertex_indices")
        .or_else(|| element.property("vertex_index"));
    let Some((i, property)) = found else {
        return Err(at_header(
            element.line,
            "element `face` has no `vertex_indices` (or `vertex_index`) list",
        ));
    };
    match property.kind {
        PropertyKind::List { count, item } if item.is_integer() => {
            steps[i] = Step::Indices { count, item };
        }
        PropertyKind::List { item, .. } => {
            return Err(at_header(
                property.line,
                format!(
                    "face property `{}`: vertex indices must be integers, not `{}`",
                    property.name,
                    item.name()
                ),
            ));
        }
        PropertyKind::Scalar(_) => {
            return Err(at_header(
                property.line,
                format!("face property `{}` must be a list", property.name),
            ));
        }
    }
    Ok(steps)
}

/// Checks every declared count against what the body can hold, before anything is
/// allocated: the entries of all elements together need at least
/// `count * min_entry_bytes` bytes.
fn check_counts(header: &Header, body_len: usize) -> Result<(), Fail> {
    let mut needed: u128 = 0;
    for element in &header.elements {
        let min = element.min_entry_bytes(header.encoding) as u128;
        needed += u128::from(element.count) * min;
        if needed > body_len as u128 {
            return Err(at_header(
                element.line,
                format!(
                    "element `{}` declares {} entries of at least {min} byte(s) each: \
                     more than the {body_len} bytes after the header can hold",
                    element.name, element.count
                ),
            ));
        }
    }
    Ok(())
}

/// Reads the body (`bytes` is the whole file) as the header declares it.
pub(super) fn read_body(header: &Header, bytes: &[u8]) -> Result<Body, Fail> {
    let body = bytes.get(header.body_start..).unwrap_or_default();
    check_counts(header, body.len())?;
    match header.encoding {
        Encoding::Ascii => {
            let mut source = Ascii::new(body, header.lines);
            let mut out = read_elements(header, &mut source, body.len())?;
            out.trailing = source.trailing();
            Ok(out)
        }
        Encoding::BinaryLittleEndian | Encoding::BinaryBigEndian => {
            let big = header.encoding == Encoding::BinaryBigEndian;
            let mut source = Binary::new(body, header.body_start, big);
            let mut out = read_elements(header, &mut source, body.len())?;
            out.trailing = source.trailing();
            Ok(out)
        }
    }
}

fn read_elements<S: Source>(
    header: &Header,
    source: &mut S,
    body_len: usize,
) -> Result<Body, Fail> {
    let mut out = Body {
        all_triangles: true,
        ..Body::default()
    };
    let vertex_count = match header.elements.iter().find(|e| e.name == "vertex") {
        Some(vertex) if vertex.count > MAX_ELEMENTS as u64 => {
            return Err(at_header(
                vertex.line,
                format!(
                    "{} vertices: more than riss reads from one file ({MAX_ELEMENTS})",
                    vertex.count
                ),
            ));
        }
        Some(vertex) => vertex.count as usize,
        None => 0,
    };
    for element in &header.elements {
        if element.count == 0 {
            continue;
        }
        let steps = match element.name.as_str() {
            "vertex" => vertex_steps(element, &mut out)?,
            "face" => {
                if header.elements.iter().all(|e| e.name != "vertex") {
                    return Err(at_header(
                        element.line,
                        "the file has faces but no `vertex` element",
                    ));
                }
                out.has_faces = true;
                face_steps(element)?
            }
            // Entries without properties take no bytes: nothing to read, and no loop over
            // a count the file may make as large as it likes.
            _ if element.properties.is_empty() => continue,
            _ => {
                if element.name == "tristrips" {
                    out.skipped_geometry.push(element.name.clone());
                }
                skip_all(element)
            }
        };
        // Counts passed `check_counts`, so these reservations are bounded by the file.
        match element.name.as_str() {
            "vertex" => {
                out.positions.reserve_exact(vertex_count);
                if let Some(normals) = &mut out.normals {
                    normals.reserve_exact(vertex_count);
                }
            }
            "face" => {
                let corners = element.count.saturating_mul(3);
                let corners = usize::try_from(corners).unwrap_or(usize::MAX);
                out.corners.reserve(corners.min(body_len / 2));
            }
            _ => {}
        }
        read_element(source, element, &steps, vertex_count, &mut out)?;
    }
    Ok(out)
}

/// Reads every entry of one element.
fn read_element<S: Source>(
    source: &mut S,
    element: &Element,
    steps: &[Step],
    vertex_count: usize,
    out: &mut Body,
) -> Result<(), Fail> {
    let is_vertex = steps.iter().any(|s| matches!(s, Step::Position(..)));
    let mut triangle_indices: u64 = 0;
    for index in 0..element.count {
        let fail = |at: BodyOffset, message: String| Fail {
            location: PlyLocation::Element {
                element: element.name.clone(),
                index,
                at,
            },
            message,
        };
        if let Err(message) = source.start() {
            return Err(fail(source.offset(), message));
        }
        let at = source.offset();
        let mut position = [0.0f64; 3];
        let mut normal = [0.0f64; 3];
        let mut color = [0.0, 0.0, 0.0, 1.0f64];
        for (property, &step) in element.properties.iter().zip(steps) {
            let context =
                |message: String| fail(at, format!("property `{}`: {message}", property.name));
            match step {
                Step::Skip(PropertyKind::Scalar(ty)) => source.skip(ty).map_err(context)?,
                Step::Position(axis, ty) => position[axis] = source.scalar(ty).map_err(context)?,
                Step::Normal(axis, ty) => normal[axis] = source.scalar(ty).map_err(context)?,
                Step::Color(channel, ty, scale) => {
                    color[channel] = source.scalar(ty).map_err(context)? * scale;
                }
                Step::Skip(PropertyKind::List { count, item }) => {
                    let n = list_length(source, count, item).map_err(context)?;
                    source.skip_list(n, item).map_err(context)?;
                }
                Step::Indices { count, item } => {
                    let n = list_length(source, count, item).map_err(context)?;
                    let start = out.corners.len();
                    for _ in 0..n {
                        let v = source.integer(item).map_err(context)?;
                        match u32::try_from(v) {
                            Ok(v) if (v as usize) < vertex_count => out.corners.push(v),
                            _ => {
                                return Err(context(format!(
                                    "vertex index {v} is out of range (the file has \
                                     {vertex_count} vertices)"
                                )));
                            }
                        }
                    }
                    if n < 3 {
                        out.corners.truncate(start);
                        out.dropped_faces += 1;
                        continue;
                    }
                    triangle_indices += 3 * (n as u64 - 2);
                    if triangle_indices > MAX_ELEMENTS as u64 {
                        return Err(context(format!(
                            "the faces make more than {MAX_ELEMENTS} triangle indices, more \
                             than riss reads from one file"
                        )));
                    }
                    if n != 3 && out.all_triangles {
                        // Arities are kept from the first polygon on; the triangles
                        // before it get theirs now.
                        out.all_triangles = false;
                        out.arities = vec![3; start / 3];
                    }
                    if !out.all_triangles {
                        out.arities.push(n as u32);
                    }
                }
            }
        }
        if let Err(message) = source.finish() {
            return Err(fail(at, message));
        }
        if is_vertex {
            let p = Vec3::new(position[0] as f32, position[1] as f32, position[2] as f32);
            if !p.is_finite() {
                let narrowed = if position.iter().all(|c| c.is_finite()) {
                    " as a 32-bit float"
                } else {
                    ""
                };
                let [x, y, z] = position;
                return Err(fail(
                    at,
                    format!("position ({x}, {y}, {z}) is not finite{narrowed}"),
                ));
            }
            out.positions.push(p);
            if let Some(normals) = &mut out.normals {
                normals.push(Vec3::new(
                    normal[0] as f32,
                    normal[1] as f32,
                    normal[2] as f32,
                ));
            }
            if let Some((sum, counted)) = &mut out.color_sum
                && color.iter().all(|c| c.is_finite())
            {
                for (channel, value) in color.into_iter().enumerate() {
                    let value = value.clamp(0.0, 1.0);
                    sum[channel] += if channel < 3 {
                        linear_from_srgb(value)
                    } else {
                        value
                    };
                }
                *counted += 1;
            }
        }
    }
    Ok(())
}

/// Reads a list's length and checks it against what the rest of the data can hold, so
/// that no loop runs and nothing is reserved for values the file does not contain.
fn list_length<S: Source>(source: &mut S, count: Scalar, item: Scalar) -> Result<usize, String> {
    let n = source.integer(count)?;
    match usize::try_from(n) {
        Ok(n) if n <= source.room(item) => Ok(n),
        Ok(n) => Err(format!(
            "a list of {n} values, more than the rest of the {} can hold",
            source.unit()
        )),
        Err(_) => Err(format!("a list of negative length {n}")),
    }
}

/// The linear value of an sRGB-encoded channel in [0, 1].
fn linear_from_srgb(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

// ---------------------------------------------------------------------------------------
// Sources

/// Where values come from: an ASCII or a binary body. Errors are messages that the
/// element loop puts in context (element, entry, property).
trait Source {
    /// Moves to the next entry (ASCII: its line).
    fn start(&mut self) -> Result<(), String>;
    /// Where the current entry starts.
    fn offset(&self) -> BodyOffset;
    /// One value as a float.
    fn scalar(&mut self, ty: Scalar) -> Result<f64, String>;
    /// One value of an integer type.
    fn integer(&mut self, ty: Scalar) -> Result<i64, String>;
    /// Passes over one value.
    fn skip(&mut self, ty: Scalar) -> Result<(), String>;
    /// Passes over `n` values.
    fn skip_list(&mut self, n: usize, item: Scalar) -> Result<(), String>;
    /// The most values of type `item` that the rest of the entry's data can hold (binary:
    /// the rest of the file; ASCII: the rest of the line).
    fn room(&self, item: Scalar) -> usize;
    /// What `room` counts in, for messages.
    fn unit(&self) -> &'static str;
    /// Ends the entry (ASCII: checks that its line has no values left).
    fn finish(&mut self) -> Result<(), String>;
}

/// A binary body, little or big endian.
struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// File offset of `bytes[0]`, for messages.
    base: usize,
    entry: usize,
    big: bool,
}

impl<'a> Binary<'a> {
    fn new(bytes: &'a [u8], base: usize, big: bool) -> Self {
        Self {
            bytes,
            pos: 0,
            base,
            entry: 0,
            big,
        }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let chunk = self
            .bytes
            .get(self.pos..)
            .and_then(|rest| rest.first_chunk::<N>())
            .ok_or_else(|| "the file ends inside it".to_owned())?;
        self.pos += N;
        Ok(*chunk)
    }

    fn trailing(&self) -> Option<String> {
        let left = self.bytes.len().saturating_sub(self.pos);
        (left > 0).then(|| format!("{left} byte(s) after the last element"))
    }
}

/// Reads a number of type `$t` from `$n` bytes in the body's byte order.
macro_rules! number {
    ($self:ident, $t:ty, $n:literal) => {{
        let bytes = $self.take::<$n>()?;
        if $self.big {
            <$t>::from_be_bytes(bytes)
        } else {
            <$t>::from_le_bytes(bytes)
        }
    }};
}

impl Source for Binary<'_> {
    fn start(&mut self) -> Result<(), String> {
        self.entry = self.pos;
        if self.pos >= self.bytes.len() {
            return Err("the file ends before it".to_owned());
        }
        Ok(())
    }

    fn offset(&self) -> BodyOffset {
        BodyOffset::Byte((self.base + self.entry) as u64)
    }

    fn scalar(&mut self, ty: Scalar) -> Result<f64, String> {
        Ok(match ty {
            Scalar::F32 => f64::from(number!(self, f32, 4)),
            Scalar::F64 => number!(self, f64, 8),
            _ => self.integer(ty)? as f64,
        })
    }

    fn integer(&mut self, ty: Scalar) -> Result<i64, String> {
        Ok(match ty {
            Scalar::I8 => i64::from(number!(self, i8, 1)),
            Scalar::U8 => i64::from(number!(self, u8, 1)),
            Scalar::I16 => i64::from(number!(self, i16, 2)),
            Scalar::U16 => i64::from(number!(self, u16, 2)),
            Scalar::I32 => i64::from(number!(self, i32, 4)),
            Scalar::U32 => i64::from(number!(self, u32, 4)),
            Scalar::F32 | Scalar::F64 => {
                return Err(format!("`{}` is not an integer type", ty.name()));
            }
        })
    }

    fn skip(&mut self, ty: Scalar) -> Result<(), String> {
        self.skip_list(1, ty)
    }

    fn skip_list(&mut self, n: usize, item: Scalar) -> Result<(), String> {
        let end = n
            .checked_mul(item.size())
            .and_then(|len| self.pos.checked_add(len))
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| "the file ends inside it".to_owned())?;
        self.pos = end;
        Ok(())
    }

    fn room(&self, item: Scalar) -> usize {
        self.bytes.len().saturating_sub(self.pos) / item.size()
    }

    fn unit(&self) -> &'static str {
        "file"
    }

    fn finish(&mut self) -> Result<(), String> {
        Ok(())
    }
}

/// An ASCII body: one entry per line, values separated by white space; blank lines are
/// passed over.
struct Ascii<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// 1-based file line of the current entry.
    line: usize,
    /// What is left of the current entry's line.
    rest: &'a [u8],
}

impl<'a> Ascii<'a> {
    /// `header_lines`: the body's first line is the one after.
    fn new(bytes: &'a [u8], header_lines: usize) -> Self {
        Self {
            bytes,
            pos: 0,
            line: header_lines,
            rest: &[],
        }
    }

    /// The next line with a value, or `None` at the end.
    fn next_line(&mut self) -> Option<&'a [u8]> {
        while self.pos < self.bytes.len() {
            let rest = &self.bytes[self.pos..];
            let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
            self.pos += (end + 1).min(rest.len());
            self.line += 1;
            let line = &rest[..end];
            if !line.trim_ascii().is_empty() {
                return Some(line);
            }
        }
        None
    }

    fn token(&mut self) -> Result<&'a [u8], String> {
        let rest = self.rest.trim_ascii_start();
        if rest.is_empty() {
            self.rest = rest;
            return Err("the line ends before it".to_owned());
        }
        let end = rest
            .iter()
            .position(u8::is_ascii_whitespace)
            .unwrap_or(rest.len());
        self.rest = &rest[end..];
        Ok(&rest[..end])
    }

    fn trailing(&mut self) -> Option<String> {
        let first = self.line + 1;
        let mut lines = 0usize;
        while self.next_line().is_some() {
            lines += 1;
        }
        (lines > 0).then(|| format!("{lines} line(s) after the last element (from line {first})"))
    }
}

/// Shows a token in a message: lossy UTF-8, at most 40 characters.
fn shown(token: &[u8]) -> String {
    let text = String::from_utf8_lossy(token);
    let mut shown: String = text.chars().take(40).collect();
    if text.chars().count() > 40 {
        shown.push_str("...");
    }
    shown
}

/// The range of an integer type.
fn integer_range(ty: Scalar) -> (i64, i64) {
    match ty {
        Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
        Scalar::U8 => (0, u8::MAX.into()),
        Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
        Scalar::U16 => (0, u16::MAX.into()),
        Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
        Scalar::U32 => (0, u32::MAX.into()),
        Scalar::F32 | Scalar::F64 => (i64::MIN, i64::MAX),
    }
}

impl Source for Ascii<'_> {
    fn start(&mut self) -> Result<(), String> {
        match self.next_line() {
            Some(line) => {
                self.rest = line;
                Ok(())
            }
            None => {
                self.line += 1;
                Err("the file ends before it".to_owned())
            }
        }
    }

    fn offset(&self) -> BodyOffset {
        BodyOffset::Line(self.line)
    }

    fn scalar(&mut self, ty: Scalar) -> Result<f64, String> {
        if ty.is_integer() {
            return Ok(self.integer(ty)? as f64);
        }
        let token = self.token()?;
        std::str::from_utf8(token)
            .ok()
            .and_then(|t| t.parse::<f64>().ok())
            .ok_or_else(|| format!("`{}` is not a number", shown(token)))
    }

    fn integer(&mut self, ty: Scalar) -> Result<i64, String> {
        let token = self.token()?;
        let value = std::str::from_utf8(token)
            .ok()
            .and_then(|t| t.parse::<i64>().ok())
            .ok_or_else(|| format!("`{}` is not a whole number", shown(token)))?;
        let (min, max) = integer_range(ty);
        if value < min || value > max {
            return Err(format!("{value} is out of range for `{}`", ty.name()));
        }
        Ok(value)
    }

    fn skip(&mut self, _ty: Scalar) -> Result<(), String> {
        self.token().map(|_| ())
    }

    fn skip_list(&mut self, n: usize, _item: Scalar) -> Result<(), String> {
        for _ in 0..n {
            self.token()?;
        }
        Ok(())
    }

    fn room(&self, _item: Scalar) -> usize {
        // Each value takes a character and a separator (the last one none).
        self.rest.len().div_ceil(2)
    }

    fn unit(&self) -> &'static str {
        "line"
    }

    fn finish(&mut self) -> Result<(), String> {
        let rest = self.rest.trim_ascii();
        if rest.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "the line has more values than the header declares (`{}`)",
                shown(rest)
            ))
        }
    }
}
