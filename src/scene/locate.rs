//! Where a scene file writes a value: byte offsets as line and column, and a dotted field path
//! (`robot.start.x`, `obstacles[2].size`) found in the text. The loader places parse errors
//! with it, the validator its range errors.

use crate::error::Location;

/// The line and column (1-based, columns in bytes) of byte `offset` in `bytes`.
pub(crate) fn byte_location(bytes: &[u8], offset: usize) -> Location {
    let before = &bytes[..offset.min(bytes.len())];
    let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
    let col = 1 + before.iter().rev().take_while(|&&b| b != b'\n').count();
    Location { line, col }
}

/// Finds where a dotted field path (`robot.start.x`, `obstacles[2].size`, `crowd.area[0][1]`) is written in the
/// text, by looking for each key in turn inside the value of the one before. Best effort:
/// `None` when a key is not written (the value is a default) or the path cannot be followed.
pub fn find_field(text: &str, field: &str) -> Option<Location> {
    // The window [lo, hi) holds the value the next key is looked for in.
    let (mut lo, mut hi) = (0usize, text.len());
    let mut found = None;
    for part in field.split('.') {
        // `key`, then any indices: `obstacles[2]`, `area[0][1]` (an element of an element)
        let mut pieces = part.split('[');
        let key = pieces.next().unwrap_or(part);
        let indices = pieces.map(|p| p.trim_end_matches(']').parse::<usize>().ok());
        let at = find_key(&text[lo..hi], key)? + lo;
        found = Some(at);
        let colon = text[at + key.len()..hi].find(':')? + at + key.len();
        (lo, hi) = (colon + 1, value_end(text, colon + 1, hi));
        for n in indices.flatten() {
            // Skip to the n-th element: of the list, or of the tuple when there is no list.
            let window = &text[lo..hi];
            let open = window.find('[').or_else(|| window.find('('))? + lo;
            let start = nth_element(&text[..hi], open + 1, n)?;
            found = Some(start);
            (lo, hi) = (start, value_end(text, start, hi));
        }
    }
    found.map(|off| byte_location(text.as_bytes(), off))
}

/// The end of the value that starts at `start`: the first `,` or closing bracket outside
/// brackets, strings and comments, or `hi`.
fn value_end(text: &str, start: usize, hi: usize) -> usize {
    let bytes = &text.as_bytes()[..hi];
    let mut depth = 0usize;
    let mut i = start;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' | b',' if depth == 0 => return i,
            b')' | b']' | b'}' => depth -= 1,
            _ => {}
        }
        i += 1;
    }
    hi
}

fn find_key(text: &str, key: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut from = 0;
    while let Some(i) = text[from..].find(key) {
        let at = from + i;
        let before_ok =
            at == 0 || !(bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_');
        let rest = text[at + key.len()..].trim_start();
        if before_ok && rest.starts_with(':') {
            return Some(at);
        }
        from = at + key.len();
    }
    None
}

fn nth_element(text: &str, start: usize, n: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0i32;
    let mut count = 0usize;
    let mut i = start;
    let mut elem_start = None;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'(' | b'[' | b'{' => {
                if depth == 0 && elem_start.is_none() {
                    elem_start = Some(i);
                }
                depth += 1;
            }
            b'"' => {
                if depth == 0 && elem_start.is_none() {
                    elem_start = Some(i);
                }
                // Skip the string: brackets and commas in it are text.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b')' | b']' | b'}' => {
                if depth == 0 {
                    // The end of the list: its last element, if that is the one asked for.
                    return if count == n { elem_start } else { None };
                }
                depth -= 1;
            }
            b',' if depth == 0 => {
                if count == n {
                    return elem_start;
                }
                count += 1;
                elem_start = None;
            }
            c if !c.is_ascii_whitespace() && depth == 0 && elem_start.is_none() => {
                elem_start = Some(i)
            }
            _ => {}
        }
        if count == n && elem_start.is_some() && depth > 0 {
            return elem_start;
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_and_indexed_fields() {
        let text = "(\n  name: \"a\",\n  robot: (\n    wheel_radius: -0.1,\n  ),\n  obstacles: [\n    Box(center: (1.0, 2.0)),\n    Box(center: (3.0, 4.0), size: (1.0, -1.0, 1.0)),\n  ],\n)";
        assert_eq!(
            find_field(text, "robot.wheel_radius"),
            Some(Location { line: 4, col: 5 })
        );
        assert_eq!(
            find_field(text, "obstacles[1].size"),
            Some(Location { line: 8, col: 29 })
        );
        assert_eq!(find_field(text, "robot.track"), None);
    }

    #[test]
    fn fields_are_looked_for_inside_their_parent() {
        // `robot` has no `start`: the person's must not be taken for it.
        let text = "(\n  robot: (mass: 9.0),\n  human: (\n    start: (x: 1.0),\n  ),\n  world: (floor: (size: (1.0, \"),\", 3.0))),\n)";
        assert_eq!(find_field(text, "robot.start"), None);
        assert_eq!(
            find_field(text, "human.start"),
            Some(Location { line: 4, col: 5 })
        );
        // Tuples are indexed too, past strings holding brackets and commas.
        assert_eq!(
            find_field(text, "world.floor.size[2]"),
            Some(Location { line: 6, col: 37 })
        );
    }
}
