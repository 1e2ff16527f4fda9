//! The line lexer of the OBJ and MTL readers: lines split as tobj splits them (plus lone
//! CR line ends), and their words split as `str::split_whitespace` splits them, with a
//! byte-wise fast path for ASCII lines.

/// One line of text, without its line end.
pub(super) struct Line<'a> {
    /// 1-based line number.
    pub(super) number: usize,
    /// Byte offset of the line in the whole text.
    pub(super) start: usize,
    /// The line's text.
    pub(super) text: &'a str,
    /// Byte offset of a lone CR that ended this line (tobj would not split there).
    pub(super) lone_cr: Option<usize>,
    /// Offset in `text` of the first `#`.
    pub(super) hash: Option<usize>,
    /// Whether `text` is ASCII, so that [`Words`] can split it byte by byte.
    ascii: bool,
}

impl<'a> Line<'a> {
    /// The words of `text[..end]`, split as `str::split_whitespace` (which tobj uses)
    /// splits them.
    pub(super) fn words(&self, end: usize) -> Words<'a> {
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
/// otherwise be one long line to tobj. [`super::scan::scan`] turns each lone CR into an LF.
pub(super) struct Lines<'a> {
    text: &'a str,
    pos: usize,
    number: usize,
}

impl<'a> Lines<'a> {
    pub(super) fn new(text: &'a str) -> Self {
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
pub(super) enum Words<'a> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::obj::decode::line_of_offset;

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
