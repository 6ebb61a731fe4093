//! Mutations of input files, after the faults a black-box campaign found
//! worth trying: truncations, byte flips, NaN / infinities / huge and tiny
//! numbers, whole columns scaled by 1e160 or 1e300, byte order marks, CRLF
//! line ends, wrong headers, reordered and duplicated rows, broken JSON and
//! CBOR structure, trailing bytes.

use super::rng::Rng;

/// What kind of file is mutated (some mutations only make sense for text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// CSV tables.
    Csv,
    /// JSON documents.
    Json,
    /// Binary (CBOR).
    Binary,
}

/// Numbers worth putting anywhere a number goes.
pub const NUMBERS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "1e-320",
    "5e-324",
    "0",
    "-0",
    "1e160",
    "1e300",
    "-1e300",
    "9007199254740993",
    "18446744073709551616",
    "1e999",
    "",
    "x",
    "0x10",
    "1,2",
    "--1",
    ".",
    "1e",
    "+",
    "1000",
];

/// Applies 1 to 4 random mutations to `input`.
pub fn mutate(input: &[u8], kind: Kind, rng: &mut Rng) -> Vec<u8> {
    let mut out = input.to_vec();
    let n = 1 + rng.below(4);
    for _ in 0..n {
        out = mutate_once(&out, kind, rng);
    }
    out
}

fn mutate_once(input: &[u8], kind: Kind, rng: &mut Rng) -> Vec<u8> {
    let text_ops = 13;
    let ops = if kind == Kind::Binary { 7 } else { text_ops };
    let mut out = input.to_vec();
    match rng.below(ops) {
        0 => out.truncate(rng.below(input.len() + 1)),
        1 => {
            if !out.is_empty() {
                let i = rng.below(out.len());
                out[i] ^= 1 << rng.below(8);
            }
        }
        2 => {
            if !out.is_empty() {
                let i = rng.below(out.len());
                out[i] = *rng.pick(&[
                    0u8, 0xff, 0x7f, 0x80, b'-', b'.', b'e', b',', b'\n', b'"', 0xf6, 0xfb, 0x1b,
                    0x9f,
                ]);
            }
        }
        3 => {
            // delete a range
            if !out.is_empty() {
                let a = rng.below(out.len());
                let b = (a + 1 + rng.below(64)).min(out.len());
                out.drain(a..b);
            }
        }
        4 => {
            // duplicate a range
            if !out.is_empty() {
                let a = rng.below(out.len());
                let b = (a + 1 + rng.below(256)).min(out.len());
                let piece = out[a..b].to_vec();
                let at = rng.below(out.len() + 1);
                out.splice(at..at, piece);
            }
        }
        5 => {
            // trailing bytes
            let tails: [&[u8]; 7] = [b"\x00", b" ", b"\n\n", b"x", b"{}", b"\xf6", b"\xa0"];
            let tail = *rng.pick(&tails);
            out.extend_from_slice(tail);
        }
        6 => {
            // byte order mark
            let mut v = vec![0xef, 0xbb, 0xbf];
            v.extend_from_slice(&out);
            out = v;
        }
        7 => out = replace_number(&out, rng),
        8 => out = scale_column(&out, kind, rng),
        9 => {
            // CRLF line ends
            let mut v = Vec::with_capacity(out.len() + out.len() / 16);
            for &b in &out {
                if b == b'\n' {
                    v.push(b'\r');
                }
                v.push(b);
            }
            out = v;
        }
        10 => out = mangle_lines(&out, rng),
        11 => out = mangle_header(&out, kind, rng),
        _ => out = mangle_structure(&out, kind, rng),
    }
    out
}

/// Byte ranges of the number-like tokens of a text.
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let is_start = text[i].is_ascii_digit()
            || (matches!(text[i], b'-' | b'.') && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        if is_start {
            let a = i;
            i += 1;
            while i < text.len()
                && (text[i].is_ascii_digit() || matches!(text[i], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                i += 1;
            }
            spans.push((a, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn replace_number(input: &[u8], rng: &mut Rng) -> Vec<u8> {
    let spans = number_spans(input);
    if spans.is_empty() {
        return input.to_vec();
    }
    let (a, b) = *rng.pick(&spans);
    let mut out = input[..a].to_vec();
    out.extend_from_slice(rng.pick(NUMBERS).as_bytes());
    out.extend_from_slice(&input[b..]);
    out
}

/// Multiplies every number of one CSV column (or every number of a JSON
/// document) by a factor such as 1e160 or 1e300.
fn scale_column(input: &[u8], kind: Kind, rng: &mut Rng) -> Vec<u8> {
    let factor = *rng.pick(&[1e160, 1e300, -1.0, 1e-300, 1000.0, 1e150, 1e-160]);
    let text = String::from_utf8_lossy(input);
    let scale = |tok: &str| -> String {
        tok.trim()
            .parse::<f64>()
            .map_or_else(|_| tok.to_string(), |v| format!("{:?}", v * factor))
    };
    if kind == Kind::Csv {
        let cols = text.lines().next().map_or(1, |h| h.split(',').count());
        let col = rng.below(cols.max(1));
        let mut out = String::with_capacity(text.len() * 2);
        for (i, line) in text.split('\n').enumerate() {
            if i > 0 {
                out.push('\n');
            }
            if i == 0 {
                out.push_str(line);
                continue;
            }
            let fields: Vec<String> = line
                .split(',')
                .enumerate()
                .map(|(j, f)| if j == col { scale(f) } else { f.to_string() })
                .collect();
            out.push_str(&fields.join(","));
        }
        out.into_bytes()
    } else {
        let bytes = text.as_bytes();
        let mut out = Vec::with_capacity(bytes.len() * 2);
        let mut last = 0;
        for (a, b) in number_spans(bytes) {
            out.extend_from_slice(&bytes[last..a]);
            out.extend_from_slice(scale(&text[a..b]).as_bytes());
            last = b;
        }
        out.extend_from_slice(&bytes[last..]);
        out
    }
}

fn lines_of(input: &[u8]) -> Vec<Vec<u8>> {
    input.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect()
}

fn join_lines(lines: &[Vec<u8>]) -> Vec<u8> {
    lines.join(&b'\n')
}

/// Reorders, duplicates, removes or empties rows (never the header).
fn mangle_lines(input: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut lines = lines_of(input);
    if lines.len() < 3 {
        return input.to_vec();
    }
    let body = 1..lines.len();
    let i = body.start + rng.below(body.len());
    let j = body.start + rng.below(body.len());
    match rng.below(5) {
        0 => lines.swap(i, j),
        1 => {
            let l = lines[i].clone();
            lines.insert(j, l);
        }
        2 => {
            lines.remove(i);
        }
        3 => lines.insert(i, Vec::new()),
        _ => {
            // reverse the body
            lines[1..].reverse();
        }
    }
    join_lines(&lines)
}

/// Renames, drops, duplicates or swaps header names (CSV), or keys (JSON).
fn mangle_header(input: &[u8], kind: Kind, rng: &mut Rng) -> Vec<u8> {
    if kind == Kind::Json {
        let text = String::from_utf8_lossy(input).into_owned();
        let keys: Vec<(usize, usize)> = text
            .match_indices('"')
            .map(|(i, _)| i)
            .collect::<Vec<_>>()
            .chunks_exact(2)
            .map(|w| (w[0], w[1]))
            .collect();
        if keys.is_empty() {
            return input.to_vec();
        }
        let (a, b) = *rng.pick(&keys);
        let new = *rng.pick(&[
            "", "kind", "A", "Q_seq", "weights", "format", "x", "version", "terminal", "dt",
        ]);
        return format!("{}\"{new}\"{}", &text[..a], &text[b + 1..]).into_bytes();
    }
    let mut lines = lines_of(input);
    if lines.is_empty() {
        return input.to_vec();
    }
    let header = String::from_utf8_lossy(&lines[0]).into_owned();
    let mut names: Vec<String> = header.split(',').map(String::from).collect();
    let i = rng.below(names.len());
    match rng.below(4) {
        0 => {
            names[i] = rng
                .pick(&["", "t", "s", "demo", "time", "marker", "x", "X", " t "])
                .to_string()
        }
        1 => {
            names.remove(i);
        }
        2 => {
            let n = names[i].clone();
            names.push(n);
        }
        _ => {
            let j = rng.below(names.len());
            names.swap(i, j);
        }
    }
    lines[0] = names.join(",").into_bytes();
    join_lines(&lines)
}

/// Breaks JSON structure (brackets, braces, values) or CSV separators.
fn mangle_structure(input: &[u8], kind: Kind, rng: &mut Rng) -> Vec<u8> {
    let mut out = input.to_vec();
    if kind == Kind::Json {
        let targets: Vec<usize> = out
            .iter()
            .enumerate()
            .filter(|(_, b)| matches!(b, b'[' | b']' | b'{' | b'}' | b',' | b':'))
            .map(|(i, _)| i)
            .collect();
        if targets.is_empty() {
            return out;
        }
        let i = *rng.pick(&targets);
        match rng.below(4) {
            0 => {
                out.remove(i);
            }
            1 => out.insert(i, out[i]),
            2 => {
                let values: [&[u8]; 7] = [
                    b"null",
                    b"\"x\"",
                    b"[]",
                    b"{}",
                    b"[[1e308]]",
                    b"true",
                    b"-1",
                ];
                let v = *rng.pick(&values);
                out.splice(i + 1..i + 1, v.iter().copied().chain(*b","));
            }
            _ => {
                // nest deeper
                out.insert(i, b'[');
            }
        }
    } else {
        let sep: Vec<usize> = out
            .iter()
            .enumerate()
            .filter(|(_, b)| **b == b',')
            .map(|(i, _)| i)
            .collect();
        if sep.is_empty() {
            return out;
        }
        let i = *rng.pick(&sep);
        let seps: [&[u8]; 6] = [b";", b",,", b"\t", b" ", b"\",\"", b""];
        let with = *rng.pick(&seps);
        out.splice(i..=i, with.iter().copied());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_deterministic_and_change_the_input() {
        let input = b"t,s,v\n0,0.5,1\n1,1,2\n2,0,3\n";
        let a = mutate(input, Kind::Csv, &mut Rng::new(5));
        let b = mutate(input, Kind::Csv, &mut Rng::new(5));
        assert_eq!(a, b);
        let changed = (0..200)
            .filter(|&s| mutate(input, Kind::Csv, &mut Rng::new(s)) != input)
            .count();
        assert!(changed > 150, "{changed} of 200 changed");
    }

    #[test]
    fn column_scaling_scales_one_column() {
        let input = b"t,s\n1,2\n3,4";
        let mut seen_scaled = false;
        for s in 0..50 {
            let out = String::from_utf8(scale_column(input, Kind::Csv, &mut Rng::new(s))).unwrap();
            let lines: Vec<&str> = out.lines().collect();
            assert_eq!(lines[0], "t,s");
            assert_eq!(lines.len(), 3);
            seen_scaled |= out.contains("e160") || out.contains("e300");
        }
        assert!(seen_scaled);
    }

    #[test]
    fn number_tokens_are_found() {
        assert_eq!(number_spans(b"a,-1.5e3,x,.5"), vec![(2, 8), (11, 13)]);
    }
}
