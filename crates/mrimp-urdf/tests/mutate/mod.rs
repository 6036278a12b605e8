//! Text mutations shared by the robustness tests (`crates/mrimp-urdf/tests/robust.rs` and the
//! `mrimp` package's `tests/robust_*.rs`, which include this file by path).
#![allow(dead_code)]

use proptest::prelude::*;

/// Replacement values for a number: non-finite spellings, signs, zero, enormous and tiny.
pub const URDF_VALUES: [&str; 16] = [
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e309",
    "1e-320",
    "1e30",
    "123456789012345678901234567890",
    "",
];
/// The same for YAML (`.nan`, `.inf` are YAML's spellings).
pub const YAML_VALUES: [&str; 18] = [
    ".nan", ".NaN", ".inf", "-.inf", "+.inf", "nan", "inf", "-1", "0", "-0.0", "1e308", "-1e308",
    "1e309", "1e-320", "1e30", "~", "\"1.0\"", "[1, 2]",
];

#[derive(Clone, Debug)]
pub enum Mutation {
    /// Keep the first `fraction` of the bytes (on a char boundary).
    Truncate(f64),
    /// XOR one byte (at `fraction` of the length) with a mask.
    FlipByte(f64, u8),
    /// Replace the k-th number of the text (k taken modulo the count) by `VALUES[v]`.
    Number(usize, usize),
    /// Duplicate the line at `fraction` of the text.
    DuplicateLine(f64),
    /// Delete the line at `fraction` of the text.
    DeleteLine(f64),
    /// Insert an unknown element / key after the line at `fraction`.
    Unknown(f64),
}

pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Mutation::Truncate),
        (0.0..1.0f64, 1u8..=255).prop_map(|(f, m)| Mutation::FlipByte(f, m)),
        (any::<usize>(), any::<usize>()).prop_map(|(k, v)| Mutation::Number(k, v)),
        (0.0..1.0f64).prop_map(Mutation::DuplicateLine),
        (0.0..1.0f64).prop_map(Mutation::DeleteLine),
        (0.0..1.0f64).prop_map(Mutation::Unknown),
    ]
}

fn at(len: usize, fraction: f64) -> usize {
    ((len as f64 * fraction) as usize).min(len.saturating_sub(1))
}

/// Byte ranges of the numbers in `text`: maximal runs of `[0-9.eE+-]` that parse as f64
/// (numbers in comments included: replacing them is harmless).
pub fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let is_num = |c: u8| c.is_ascii_digit() || b"+-.eE".contains(&c);
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if is_num(b[i]) && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_') {
            let start = i;
            while i < b.len() && is_num(b[i]) {
                i += 1;
            }
            let end_ok = i == b.len() || !b[i].is_ascii_alphanumeric();
            if end_ok && text[start..i].parse::<f64>().is_ok() {
                out.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    out
}

fn line_bounds(text: &str, fraction: f64) -> (usize, usize) {
    let mut pos = at(text.len(), fraction);
    while !text.is_char_boundary(pos) {
        pos -= 1;
    }
    let start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    let end = text[pos..].find('\n').map_or(text.len(), |i| pos + i + 1);
    (start, end)
}

pub fn apply(text: &str, m: &Mutation, values: &[&str], unknown: &str) -> String {
    match *m {
        Mutation::Truncate(f) => {
            let mut cut = at(text.len(), f);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
        Mutation::FlipByte(f, mask) => {
            // an earlier truncation may have left nothing to flip
            if text.is_empty() {
                return String::new();
            }
            let mut bytes = text.as_bytes().to_vec();
            let i = at(bytes.len(), f);
            bytes[i] ^= mask;
            String::from_utf8_lossy(&bytes).into_owned()
        }
        Mutation::Number(k, v) => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_owned();
            }
            let (s, e) = nums[k % nums.len()];
            format!("{}{}{}", &text[..s], values[v % values.len()], &text[e..])
        }
        Mutation::DuplicateLine(f) => {
            let (s, e) = line_bounds(text, f);
            format!("{}{}", &text[..e], &text[s..])
        }
        Mutation::DeleteLine(f) => {
            let (s, e) = line_bounds(text, f);
            format!("{}{}", &text[..s], &text[e..])
        }
        Mutation::Unknown(f) => {
            let (_, e) = line_bounds(text, f);
            format!("{}{unknown}\n{}", &text[..e], &text[e..])
        }
    }
}
