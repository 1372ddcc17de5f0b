//! Axis values: a list of RON values as written, or `Range(a, b, step)` expanded inclusively
//! with decimal arithmetic; each value's canonical text; setting a scene field by its path.

use super::text::{self, Span};

/// Most values one axis may expand to.
pub const MAX_AXIS_VALUES: usize = 100_000;

/// One value of an axis.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AxisValue {
    /// Canonical text: numbers in their shortest exact form (`1.0`, `0.8`, `3`), anything
    /// else as written without white space or comments (`Camera`, `Vfh(gain:2)`). It is put
    /// into the scene, written in the tables and hashed into the run id.
    pub text: String,
    /// Where the value (or the range that made it) is written in the sweep file.
    pub at: usize,
}

/// A number as written: an integer, or a decimal with its digits kept exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Num {
    Int(i128),
    /// `mantissa / 10^scale`, for a decimal without an exponent.
    Dec {
        mantissa: i128,
        scale: u32,
    },
    /// Anything with an exponent.
    Float(f64),
}

fn parse_num(s: &str) -> Option<Num> {
    let s = s.trim();
    let digits = s.strip_prefix(['-', '+']).unwrap_or(s);
    if digits.is_empty() || !digits.starts_with(|c: char| c.is_ascii_digit() || c == '.') {
        return None;
    }
    if digits.bytes().all(|c| c.is_ascii_digit() || c == b'_') {
        return s.replace('_', "").parse::<i128>().ok().map(Num::Int);
    }
    if s.contains(['e', 'E']) {
        return s
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Num::Float);
    }
    let (int, frac) = s.split_once('.')?;
    if frac.len() > 18 || !frac.bytes().all(|c| c.is_ascii_digit()) {
        return s.parse::<f64>().ok().map(Num::Float);
    }
    let mantissa = format!("{int}{frac}")
        .replace('_', "")
        .parse::<i128>()
        .ok()?;
    Some(Num::Dec {
        mantissa,
        scale: frac.len() as u32,
    })
}

/// The shortest text that reads back as the same f64, with a `.` so it stays a float.
fn float_text(v: f64) -> String {
    format!("{v:?}")
}

fn num_text(n: Num) -> String {
    match n {
        Num::Int(i) => i.to_string(),
        Num::Dec { mantissa, scale } => float_text(mantissa as f64 / 10f64.powi(scale as i32)),
        Num::Float(v) => float_text(v),
    }
}

/// The canonical text of one value as written.
pub fn canonical(raw: &str) -> String {
    match parse_num(raw) {
        Some(n) => num_text(n),
        None => text::compact(raw),
    }
}

/// The values of `Range(a, b, step)`: a, a + step, ... up to b inclusive (b is included when
/// it lies on the grid within a millionth of a step). Integers give integers; decimals are
/// stepped on a common decimal scale, so 0.8 + 0.2 + 0.2 is 1.2, not 1.2000000000000002.
pub fn range(a: &str, b: &str, step: &str) -> Result<Vec<String>, String> {
    let num = |s: &str, what: &str| {
        parse_num(s).ok_or_else(|| format!("Range {what} must be a number, got `{}`", s.trim()))
    };
    let (a, b, step) = (num(a, "start")?, num(b, "end")?, num(step, "step")?);
    let scale_of = |n: Num| match n {
        Num::Int(_) => Some(0),
        Num::Dec { scale, .. } => Some(scale),
        Num::Float(_) => None,
    };
    let as_f = |n: Num| match n {
        Num::Int(i) => i as f64,
        Num::Dec { mantissa, scale } => mantissa as f64 / 10f64.powi(scale as i32),
        Num::Float(v) => v,
    };
    if as_f(step) <= 0.0 {
        return Err(format!("Range step must be > 0, got {}", num_text(step)));
    }
    if as_f(b) < as_f(a) {
        return Err(format!(
            "Range end must be >= its start, got {} < {}",
            num_text(b),
            num_text(a)
        ));
    }
    let n = ((as_f(b) - as_f(a)) / as_f(step) + 1e-6).floor();
    if n + 1.0 > MAX_AXIS_VALUES as f64 {
        return Err(format!(
            "Range exceeds the limit: {} values, at most {MAX_AXIS_VALUES}",
            n + 1.0
        ));
    }
    let n = n as i128;
    let all_int = [a, b, step].iter().all(|x| matches!(x, Num::Int(_)));
    let scales = [a, b, step].map(scale_of);
    let out = match scales {
        [Some(sa), Some(sb), Some(ss)] => {
            let s = sa.max(sb).max(ss);
            let up = |n: Num| match n {
                Num::Int(i) => i * 10i128.pow(s),
                Num::Dec { mantissa, scale } => mantissa * 10i128.pow(s - scale),
                Num::Float(_) => 0,
            };
            let (a0, st) = (up(a), up(step));
            (0..=n)
                .map(|i| {
                    let m = a0 + i * st;
                    if all_int {
                        m.to_string()
                    } else {
                        num_text(Num::Dec {
                            mantissa: m,
                            scale: s,
                        })
                    }
                })
                .collect()
        }
        _ => (0..=n)
            .map(|i| {
                // Rounded to 12 significant digits: stepping by a float drifts in the last ones.
                let v = as_f(a) + i as f64 * as_f(step);
                let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
                float_text(r)
            })
            .collect(),
    };
    Ok(out)
}

/// An axis's values from its RON text at `value` in `src`: a list `[v, ...]` or
/// `Range(a, b, step)`. Errors are `(offset, message)`.
pub fn parse_axis(src: &str, value: Span) -> Result<Vec<AxisValue>, (usize, String)> {
    let v = &src[value.start..value.end];
    let open = text::bracket_of(src, value);
    if let Some(rest) = v.strip_prefix("Range") {
        let bad = || {
            (
                value.start,
                "Range takes three numbers: Range(start, end, step)".to_string(),
            )
        };
        let open = open
            .filter(|_| rest.trim_start().starts_with('('))
            .ok_or_else(bad)?;
        let el = text::elements(src, open).ok_or_else(bad)?;
        let [a, b, s] = el.as_slice() else {
            return Err(bad());
        };
        let t = |s: &Span| &src[s.start..s.end];
        let values = range(t(a), t(b), t(s)).map_err(|m| (value.start, m))?;
        return Ok(values
            .into_iter()
            .map(|text| AxisValue {
                text,
                at: value.start,
            })
            .collect());
    }
    if !v.starts_with('[') {
        return Err((
            value.start,
            "an axis is a list of values `[a, b, ...]` or `Range(start, end, step)`".into(),
        ));
    }
    let el = text::elements(src, value.start)
        .ok_or_else(|| (value.start, "the list of values does not close".to_string()))?;
    if el.is_empty() {
        return Err((value.start, "an axis needs at least one value".into()));
    }
    if el.len() > MAX_AXIS_VALUES {
        return Err((
            value.start,
            format!(
                "exceeds the limit: {} values, at most {MAX_AXIS_VALUES}",
                el.len()
            ),
        ));
    }
    let mut out: Vec<AxisValue> = Vec::with_capacity(el.len());
    for s in el {
        let text = canonical(&src[s.start..s.end]);
        if out.iter().any(|o| o.text == text) {
            return Err((s.start, format!("the value {text} is listed twice")));
        }
        out.push(AxisValue { text, at: s.start });
    }
    Ok(out)
}

/// Sets the field at `path` (`human.speed`, `obstacles[2].center`, `human.motion.turn_every`)
/// in `scene`, RON text as the serializer writes it (every field present), to `value`.
pub fn set_path(scene: &str, path: &str, value: &str) -> Result<String, String> {
    let mut open = text::root(scene).ok_or("the scene's text has no root struct")?;
    let mut target: Option<Span> = None;
    let mut walked = String::new();
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => {
                let i = i
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| format!("`{part}`: an index is written `name[N]`"))?;
                (k, Some(i))
            }
            None => (part, None),
        };
        if let Some(t) = target {
            let v = &scene[t.start..t.end];
            if v == "None" {
                return Err(format!(
                    "{walked} is not set in the base scene: set it there so that {path} has a place"
                ));
            }
            open = text::bracket_of(scene, t)
                .filter(|&o| scene.as_bytes()[o] == b'(')
                .ok_or_else(|| format!("{walked} holds `{v}`, which has no field `{key}`"))?;
        }
        let fields = text::fields(scene, open)
            .ok_or_else(|| format!("{walked} has no fields (it holds a plain value)"))?;
        let f = fields.iter().find(|f| f.key == key).ok_or_else(|| {
            let names: Vec<&str> = fields.iter().map(|f| f.key.as_str()).collect();
            let at = if walked.is_empty() {
                "the scene".to_string()
            } else {
                walked.clone()
            };
            format!(
                "{at} has no field `{key}`; its fields are {}",
                names.join(", ")
            )
        })?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(key);
        target = Some(f.value);
        if let Some(i) = index {
            let t = f.value;
            let o = text::bracket_of(scene, t).ok_or_else(|| format!("{walked} is not a list"))?;
            let el = text::elements(scene, o).ok_or_else(|| format!("{walked} is not a list"))?;
            let e = el.get(i).ok_or_else(|| {
                format!(
                    "{walked}[{i}] is out of range: it has {} elements",
                    el.len()
                )
            })?;
            walked.push_str(&format!("[{i}]"));
            target = Some(*e);
        }
    }
    let t = target.ok_or("an empty field path")?;
    Ok(format!("{}{}{}", &scene[..t.start], value, &scene[t.end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_step_in_decimals_and_include_the_end() {
        assert_eq!(
            range("0.8", "1.6", "0.2").unwrap(),
            ["0.8", "1.0", "1.2", "1.4", "1.6"]
        );
        assert_eq!(
            range("1.0", "2.2", "0.3").unwrap(),
            ["1.0", "1.3", "1.6", "1.9", "2.2"]
        );
        assert_eq!(range("0", "10", "5").unwrap(), ["0", "5", "10"]);
        assert_eq!(range("0", "1", "0.25").unwrap().len(), 5);
        // An end off the grid is not reached.
        assert_eq!(
            range("0.0", "1.0", "0.3").unwrap(),
            ["0.0", "0.3", "0.6", "0.9"]
        );
        assert_eq!(
            range("1e-1", "3e-1", "1e-1").unwrap(),
            ["0.1", "0.2", "0.3"]
        );
        assert!(range("1", "0", "1").unwrap_err().contains(">= its start"));
        assert!(range("0", "1", "0").unwrap_err().contains("> 0"));
        assert!(range("0", "1", "x").unwrap_err().contains("number"));
        assert!(range("0", "1e9", "1").unwrap_err().contains("limit"));
    }

    #[test]
    fn values_are_canonical() {
        assert_eq!(canonical("1.00"), "1.0");
        assert_eq!(canonical(" 1.4 "), "1.4");
        assert_eq!(canonical("7"), "7");
        assert_eq!(canonical("-0.5"), "-0.5");
        assert_eq!(canonical("Vfh( gain: 2 )"), "Vfh(gain:2)");
        assert_eq!(canonical("Camera"), "Camera");
    }

    #[test]
    fn paths_are_set_inside_their_parent() {
        let s = "(name:\"a\",robot:(start:(x:0.0,y:0.0)),human:(start:(x:1.0,y:2.0),speed:1.0,motion:RandomWalk(turn_every:4.0)),floor:(size:(1.0,2.0)),obstacles:[Box(center:(1.0,1.0)),Box(center:(2.0,2.0))],expect:None)";
        let t = set_path(s, "human.start.x", "5.0").unwrap();
        assert!(t.contains("human:(start:(x:5.0,y:2.0)"), "{t}");
        assert!(t.contains("robot:(start:(x:0.0,"), "{t}");
        let t = set_path(s, "human.motion.turn_every", "2.0").unwrap();
        assert!(t.contains("RandomWalk(turn_every:2.0)"), "{t}");
        let t = set_path(s, "obstacles[1].center", "(3.0,3.0)").unwrap();
        assert!(t.contains("Box(center:(3.0,3.0))]"), "{t}");
        let t = set_path(s, "floor.size[1]", "9.0").unwrap();
        assert!(t.contains("size:(1.0,9.0)"), "{t}");
        assert!(
            set_path(s, "human.sped", "1")
                .unwrap_err()
                .contains("human has no field `sped`; its fields are start, speed, motion")
        );
        assert!(
            set_path(s, "expect.max_collisions", "1")
                .unwrap_err()
                .contains("expect is not set")
        );
        assert!(
            set_path(s, "obstacles[5].center", "1")
                .unwrap_err()
                .contains("out of range")
        );
        assert!(set_path(s, "name.x", "1").unwrap_err().contains("no field"));
    }

    #[test]
    fn axes_parse_lists_and_ranges() {
        let src = "[1.0, 1.40, Camera]";
        let v = parse_axis(
            src,
            Span {
                start: 0,
                end: src.len(),
            },
        )
        .unwrap();
        let t: Vec<&str> = v.iter().map(|v| v.text.as_str()).collect();
        assert_eq!(t, ["1.0", "1.4", "Camera"]);
        assert_eq!(v[2].at, 12);
        let src = "Range(0.8, 1.6, 0.2)";
        let v = parse_axis(
            src,
            Span {
                start: 0,
                end: src.len(),
            },
        )
        .unwrap();
        assert_eq!(v.len(), 5);
        for bad in ["[]", "[1.0, 1.00]", "Range(1, 2)", "1.0", "Ranger(1,2,3)"] {
            assert!(
                parse_axis(
                    bad,
                    Span {
                        start: 0,
                        end: bad.len()
                    }
                )
                .is_err(),
                "{bad}"
            );
        }
    }
}
