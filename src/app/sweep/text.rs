//! A small scanner over RON text: the fields of a struct or map, the elements of a list or
//! tuple, each as a byte span, skipping strings and comments. The sweep reads its axes' values
//! with it as written (enum variants, numbers), and sets a scene field by its path in the
//! scene's serialized text.

use crate::error::Location;

/// A byte range `[start, end)` in a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

/// One field of a struct `(a: 1, ...)` or entry of a map `{"a": 1, ...}`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// The key, unquoted.
    pub key: String,
    /// Where the key is written.
    pub key_at: usize,
    /// The value's text, trimmed.
    pub value: Span,
}

/// The 1-based line and column of byte `offset`.
pub fn location(text: &str, offset: usize) -> Location {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
    let col = 1 + before.iter().rev().take_while(|&&b| b != b'\n').count();
    Location { line, col }
}

/// Skips white space and comments (`// ...`, `/* ... */`) from `i`.
pub fn skip_blank(text: &str, mut i: usize) -> usize {
    let b = text.as_bytes();
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if b.get(i) == Some(&b'/') && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b.get(i) == Some(&b'/') && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i = (i + 2).min(b.len());
        } else if b.get(i) == Some(&b'#') && b.get(i + 1) == Some(&b'!') {
            // `#![enable(...)]`: an attribute line, as the serializer writes it.
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else {
            return i;
        }
    }
}

/// The end of a string literal that opens at `i` (the byte after its closing quote).
fn string_end(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() && b[i] != b'"' {
        i += if b[i] == b'\\' { 2 } else { 1 };
    }
    (i + 1).min(b.len())
}

/// The end of the value that starts at `start`: the first `,` or closing bracket outside
/// brackets, strings and comments. Trailing blanks are not part of the value.
pub fn value_end(text: &str, start: usize) -> usize {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = start;
    let mut last = start;
    while i < b.len() {
        match b[i] {
            b'"' => {
                i = string_end(b, i);
                last = i;
                continue;
            }
            b'/' if matches!(b.get(i + 1), Some(b'/') | Some(b'*')) => {
                i = skip_blank(text, i);
                continue;
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' | b',' if depth == 0 => return last,
            b')' | b']' | b'}' => depth -= 1,
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            _ => {}
        }
        i += 1;
        last = i;
    }
    last
}

/// The items between the bracket at `open` and its match, each a trimmed span, with the
/// index one past the closing bracket. `None` when the text ends first.
fn items(text: &str, open: usize) -> Option<(Vec<Span>, usize)> {
    let b = text.as_bytes();
    let close = match b.get(open)? {
        b'(' => b')',
        b'[' => b']',
        b'{' => b'}',
        _ => return None,
    };
    let mut out = Vec::new();
    let mut i = open + 1;
    loop {
        i = skip_blank(text, i);
        match b.get(i) {
            None => return None,
            Some(&c) if c == close => return Some((out, i + 1)),
            _ => {}
        }
        let end = value_end(text, i);
        if end == i {
            return None;
        }
        out.push(Span { start: i, end });
        i = skip_blank(text, end);
        match b.get(i) {
            Some(b',') => i += 1,
            Some(&c) if c == close => return Some((out, i + 1)),
            _ => return None,
        }
    }
}

/// The elements of the list or tuple whose bracket is at `open`.
pub fn elements(text: &str, open: usize) -> Option<Vec<Span>> {
    items(text, open).map(|(v, _)| v)
}

/// The fields of the struct or map whose bracket is at `open`; keys are identifiers or
/// strings.
pub fn fields(text: &str, open: usize) -> Option<Vec<Field>> {
    let (spans, _) = items(text, open)?;
    let mut out = Vec::with_capacity(spans.len());
    for s in spans {
        let item = &text[s.start..s.end];
        let (key, rest) = if item.starts_with('"') {
            let end = string_end(item.as_bytes(), 0);
            let key = ron::from_str::<String>(&item[..end]).ok()?;
            (key, end)
        } else {
            let end = item
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(item.len());
            (item[..end].to_string(), end)
        };
        let colon = skip_blank(item, rest);
        if item.as_bytes().get(colon) != Some(&b':') || key.is_empty() {
            return None;
        }
        let v = skip_blank(text, s.start + colon + 1);
        out.push(Field {
            key,
            key_at: s.start,
            value: Span {
                start: v,
                end: s.end,
            },
        });
    }
    Some(out)
}

/// Where a value's own bracket opens: at its start for `(..)`, `[..]`, `{..}`, after the
/// name for an enum variant or named struct `Name(..)`. `None` for a plain value.
pub fn bracket_of(text: &str, value: Span) -> Option<usize> {
    let v = &text[value.start..value.end];
    let name_end = v
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(v.len());
    let at = skip_blank(text, value.start + name_end);
    matches!(text.as_bytes().get(at), Some(b'(' | b'[' | b'{')).then_some(at)
}

/// The first struct bracket of a whole RON document (after attributes and comments).
pub fn root(text: &str) -> Option<usize> {
    let at = skip_blank(text, 0);
    matches!(text.as_bytes().get(at), Some(b'(')).then_some(at)
}

/// A value's text with comments dropped and white space outside strings removed: the same
/// value written two ways reads the same.
pub fn compact(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                let e = string_end(b, i);
                out.push_str(&text[i..e]);
                i = e;
            }
            b'/' if matches!(b.get(i + 1), Some(b'/') | Some(b'*')) => i = skip_blank(text, i),
            c if c.is_ascii_whitespace() => i += 1,
            _ => {
                let ch = text[i..].chars().next().unwrap_or(' ');
                out.push(ch);
                i += ch.len_utf8();
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_and_elements_skip_strings_and_comments() {
        let t = r#"( a: 1, // c, (
   "b.c": [1.0, Vfh(gain: 2, x: "),"), /* ] */ Camera ],
   d: (x: 1),
)"#;
        let f = fields(t, 0).expect("fields");
        let keys: Vec<&str> = f.iter().map(|f| f.key.as_str()).collect();
        assert_eq!(keys, ["a", "b.c", "d"]);
        assert_eq!(&t[f[0].value.start..f[0].value.end], "1");
        let open = bracket_of(t, f[1].value).expect("list");
        let el: Vec<&str> = elements(t, open)
            .expect("elements")
            .iter()
            .map(|s| &t[s.start..s.end])
            .collect();
        assert_eq!(el, ["1.0", r#"Vfh(gain: 2, x: "),")"#, "Camera"]);
        assert_eq!(compact(el[1]), r#"Vfh(gain:2,x:"),")"#);
        assert_eq!(location(t, f[1].key_at), Location { line: 2, col: 4 });
    }

    #[test]
    fn broken_text_gives_none() {
        assert!(fields("(a: 1", 0).is_none());
        assert!(fields("(a 1)", 0).is_none());
        assert!(elements("[1, 2", 0).is_none());
        assert_eq!(root("#![enable(implicit_some)]\n(a: 1)"), Some(26));
    }
}
