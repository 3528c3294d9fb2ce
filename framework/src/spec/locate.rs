//! Finding where a value sits in a spec's text, to point at it in an error.
//!
//! RON's parser reports positions for syntax and type errors, but a spec that parses and is
//! then found wrong (a negative mass, an unknown neighbour) needs its place found again. The
//! [`Locator`] finds a sequence of tokens in order (`"quadrotor"`, then `mass`), which is
//! enough to point at the field in a readable spec; when it cannot, the error still names the
//! field.

use crate::error::Location;

/// Finds tokens in a spec's text.
pub struct Locator<'a> {
    source: &'a str,
}

impl<'a> Locator<'a> {
    /// A locator over a spec's text.
    pub fn new(source: &'a str) -> Self {
        Locator { source }
    }

    /// The place of the last of `tokens`, each searched after the previous one (outside
    /// comments). Tokens that are bare words match whole words only.
    pub fn find(&self, tokens: &[&str]) -> Option<Location> {
        let mut from = 0;
        let mut at = None;
        for token in tokens {
            let found = self.find_from(token, from)?;
            at = Some(found);
            from = found + token.len();
        }
        at.map(|offset| self.location(offset))
    }

    fn find_from(&self, token: &str, from: usize) -> Option<usize> {
        let bytes = self.source.as_bytes();
        let word = token.chars().all(|c| c.is_alphanumeric() || c == '_');
        let mut start = from;
        while let Some(rel) = self.source.get(start..)?.find(token) {
            let pos = start + rel;
            let before_ok = !word || pos == 0 || !is_ident(bytes[pos - 1]);
            let end = pos + token.len();
            let after_ok = !word || end >= bytes.len() || !is_ident(bytes[end]);
            if before_ok && after_ok && !self.in_comment(pos) {
                return Some(pos);
            }
            start = pos + 1;
        }
        None
    }

    fn in_comment(&self, pos: usize) -> bool {
        let line_start = self.source[..pos].rfind('\n').map(|p| p + 1).unwrap_or(0);
        self.source[line_start..pos].contains("//")
    }

    /// The 1-based line and column of a byte offset; columns count characters, as RON's do.
    pub fn location(&self, offset: usize) -> Location {
        let mut offset = offset.min(self.source.len());
        while !self.source.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.source[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        Location { line, column: before[line_start..].chars().count() + 1 }
    }

    /// The byte offset of a 1-based line and column (in characters).
    pub fn offset(&self, location: &Location) -> usize {
        let mut offset = 0;
        for (k, line) in self.source.split_inclusive('\n').enumerate() {
            if k + 1 == location.line {
                let within = line.char_indices().nth(location.column.saturating_sub(1)).map_or(line.len(), |(b, _)| b);
                return offset + within;
            }
            offset += line.len();
        }
        self.source.len()
    }
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_field_after_its_owner_and_skips_comments() {
        let text = "// mass: 3\n(\n  \"a\": (mass: 1.0),\n  \"b\": (mass: -1.0, massive: 2),\n)";
        let l = Locator::new(text);
        assert_eq!(l.find(&["\"b\"", "mass"]), Some(Location { line: 4, column: 9 }));
        assert_eq!(l.find(&["mass"]), Some(Location { line: 3, column: 9 }));
        assert_eq!(l.find(&["\"c\""]), None);
        assert_eq!(l.offset(&Location { line: 4, column: 9 }), text.find("mass: -1").unwrap());
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        let text = "(\n  d: \"Päpér\", bogus: 1)";
        let l = Locator::new(text);
        let at = l.find(&["bogus"]).unwrap();
        assert_eq!(at, Location { line: 2, column: 15 });
        assert_eq!(&text[l.offset(&at)..l.offset(&at) + 5], "bogus");
    }
}
