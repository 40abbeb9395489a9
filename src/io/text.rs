//! Byte-level helpers shared by the text readers: UTF-8 checking with a line
//! number, and a whitespace tokenizer that skips `#` comments and tracks lines.

use super::{Format, ParseError};

/// ASCII whitespace as the text formats use it (space, tab, CR, LF, VT, FF).
#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// The 1-based line containing byte `offset`.
pub(crate) fn line_of(bytes: &[u8], offset: usize) -> usize {
    1 + bytes.iter().take(offset).filter(|&&b| b == b'\n').count()
}

/// `bytes` as text, or an error at the line of the first invalid UTF-8 byte.
pub(crate) fn utf8(bytes: &[u8], format: Format) -> Result<&str, ParseError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        ParseError::at_line(format, line_of(bytes, at), format!("invalid UTF-8 at byte {at}"))
    })
}

/// The first token of the first line that is neither blank nor a `#`
/// comment, as raw bytes (for sniffing); `None` if there is none.
pub(crate) fn first_statement_token(bytes: &[u8]) -> Option<&[u8]> {
    let mut t = ByteTokens { b: bytes, pos: 0 };
    t.next()
}

/// A minimal comment-skipping tokenizer over raw bytes, for sniffing only.
struct ByteTokens<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> ByteTokens<'a> {
    fn next(&mut self) -> Option<&'a [u8]> {
        loop {
            while self.b.get(self.pos).is_some_and(|&c| is_space(c)) {
                self.pos += 1;
            }
            match self.b.get(self.pos) {
                None => return None,
                Some(b'#') => {
                    while self.b.get(self.pos).is_some_and(|&c| c != b'\n') {
                        self.pos += 1;
                    }
                }
                Some(_) => {
                    let start = self.pos;
                    while self.b.get(self.pos).is_some_and(|&c| !is_space(c) && c != b'#') {
                        self.pos += 1;
                    }
                    return self.b.get(start..self.pos);
                }
            }
        }
    }
}

/// Whitespace-separated tokens of a text, skipping `#`-to-end-of-line
/// comments, each with its 1-based line number.
pub(crate) struct Tokens<'a> {
    s: &'a str,
    pos: usize,
    line: usize,
    /// Line of the last token returned (0 before the first).
    last: usize,
}

impl<'a> Tokens<'a> {
    /// Tokens of `s` from its start.
    pub(crate) fn new(s: &'a str) -> Self {
        Tokens { s, pos: 0, line: 1, last: 0 }
    }

    /// Tokens of `s` from byte `pos`, which lies on 1-based `line`; an end
    /// of input before any token is reported on the line before.
    pub(crate) fn starting_at(s: &'a str, pos: usize, line: usize) -> Self {
        Tokens { s, pos, line, last: line.saturating_sub(1) }
    }

    /// The line the tokenizer is on: that of the last token returned, or
    /// once exhausted the last line holding a token (so a truncation is
    /// reported where the data stops, not on trailing blank lines).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// The next token and its line, or `None` at the end of input.
    pub(crate) fn next_token(&mut self) -> Option<(&'a str, usize)> {
        let b = self.s.as_bytes();
        loop {
            while let Some(&c) = b.get(self.pos) {
                if !is_space(c) {
                    break;
                }
                if c == b'\n' {
                    self.line += 1;
                }
                self.pos += 1;
            }
            match b.get(self.pos) {
                None => {
                    self.line = self.last.max(1);
                    return None;
                }
                Some(b'#') => self.skip_line(),
                Some(_) => {
                    let start = self.pos;
                    while b.get(self.pos).is_some_and(|&c| !is_space(c) && c != b'#') {
                        self.pos += 1;
                    }
                    self.last = self.line;
                    // Token boundaries are ASCII bytes, hence char boundaries.
                    return self.s.get(start..self.pos).map(|t| (t, self.line));
                }
            }
        }
    }

    /// Discards the rest of the current line (the line of the last token),
    /// so the next token comes from a later line.
    pub(crate) fn skip_line(&mut self) {
        let b = self.s.as_bytes();
        while b.get(self.pos).is_some_and(|&c| c != b'\n') {
            self.pos += 1;
        }
    }

    /// The next token, or an error naming `what` was expected at the line
    /// where the input ended.
    pub(crate) fn expect(&mut self, format: Format, what: &str) -> Result<(&'a str, usize), ParseError> {
        self.next_token()
            .ok_or_else(|| ParseError::at_line(format, self.line, format!("unexpected end of file, expected {what}")))
    }

    /// The next token parsed as a number (NaN and infinities included).
    pub(crate) fn expect_f64(&mut self, format: Format, what: &str) -> Result<f64, ParseError> {
        let (tok, line) = self.expect(format, what)?;
        parse_f64(tok)
            .ok_or_else(|| ParseError::at_line(format, line, format!("expected {what}, found {:?}", clip(tok))))
    }

    /// The next token parsed as an unsigned integer.
    pub(crate) fn expect_u64(&mut self, format: Format, what: &str) -> Result<(u64, usize), ParseError> {
        let (tok, line) = self.expect(format, what)?;
        tok.parse::<u64>().map(|v| (v, line)).map_err(|_| {
            ParseError::at_line(
                format,
                line,
                format!("expected {what} (a non-negative integer), found {:?}", clip(tok)),
            )
        })
    }

    /// Bytes left after the tokenizer's position.
    pub(crate) fn remaining(&self) -> usize {
        self.s.len().saturating_sub(self.pos)
    }

    /// Byte offset of the tokenizer in the text.
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }
}

/// A decimal number as the text formats write it; `inf` and `nan` are
/// accepted (rejected later, by the mesh builder, as non-finite).
#[inline]
pub(crate) fn parse_f64(tok: &str) -> Option<f64> {
    tok.parse::<f64>().ok()
}

/// At most 40 characters of a token, for error messages about garbage.
pub(crate) fn clip(tok: &str) -> &str {
    match tok.char_indices().nth(40) {
        Some((i, _)) => tok.get(..i).unwrap_or(tok),
        None => tok,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_track_lines_and_skip_comments() {
        let mut t = Tokens::new("a b # c d\r\n\n  e#f\ng");
        let got: Vec<_> = std::iter::from_fn(|| t.next_token()).collect();
        assert_eq!(got, vec![("a", 1), ("b", 1), ("e", 3), ("g", 4)]);
    }

    #[test]
    fn skip_line_drops_the_rest_of_the_line() {
        let mut t = Tokens::new("1 2 3\n4 5\n");
        assert_eq!(t.next_token(), Some(("1", 1)));
        t.skip_line();
        assert_eq!(t.next_token(), Some(("4", 2)));
    }

    #[test]
    fn utf8_error_has_line() {
        let e = utf8(b"ok\nok\n\xff\n", Format::Obj).unwrap_err();
        assert_eq!(e.line, Some(3));
    }

    #[test]
    fn first_token_skips_comments() {
        assert_eq!(first_statement_token(b"# x\n  # y\n\tOFF 1"), Some(&b"OFF"[..]));
        assert_eq!(first_statement_token(b"  \n# only\n"), None);
    }

    #[test]
    fn clip_is_char_safe() {
        let long = "é".repeat(100);
        assert_eq!(clip(&long).chars().count(), 40);
    }
}
