//! Byte-level garbage: a seed input torn, bit-flipped, spliced with
//! tokens that parsers trip on, or replaced by noise.

use proptest::prelude::*;
use proptest::sample::Index;

/// One edit of a byte string.
#[derive(Debug, Clone)]
pub enum Edit {
    Flip(Index, u8),
    Cut(Index),
    Insert(Index, Vec<u8>),
    Overwrite(Index, Vec<u8>),
    Delete(Index, Index),
    Repeat(Index, Index),
}

/// Tokens more likely than noise to reach deep into a parser.
const TOKENS: &[&[u8]] = &[
    b"nan",
    b"inf",
    b"-inf",
    b"1e999",
    b"-1",
    b"0",
    b"1e308",
    b"5e-324",
    b"18446744073709551616",
    b"-9223372036854775809",
    b"\"",
    b"'",
    b"[",
    b"]",
    b"{",
    b"}",
    b"=",
    b",",
    b".",
    b"\n",
    b"\r\n",
    b"\0",
    b"\xff\xfe",
    b"\\u0000",
    b"[[failure]]\n",
    b"[[robot]]\n",
    b"[grid]\n",
    b"null",
    b"true",
    b"{}",
    b"[]",
];

fn inserted() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::sample::select(TOKENS).prop_map(<[u8]>::to_vec),
        prop::collection::vec(any::<u8>(), 1..16),
    ]
}

pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Edit::Flip(i, b)),
        1 => any::<Index>().prop_map(Edit::Cut),
        3 => (any::<Index>(), inserted()).prop_map(|(i, b)| Edit::Insert(i, b)),
        2 => (any::<Index>(), inserted()).prop_map(|(i, b)| Edit::Overwrite(i, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Edit::Delete(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Edit::Repeat(a, b)),
    ]
}

/// `bytes` with `edits` applied in turn.
pub fn apply(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for edit in edits {
        let at = |i: &Index, out: &Vec<u8>| i.index(out.len() + 1);
        match edit {
            Edit::Flip(i, bit) if !out.is_empty() => {
                let i = i.index(out.len());
                out[i] ^= 1 << bit;
            }
            Edit::Flip(..) => {}
            Edit::Cut(i) => out.truncate(at(i, &out)),
            Edit::Insert(i, b) => {
                let i = at(i, &out);
                out.splice(i..i, b.iter().copied());
            }
            Edit::Overwrite(i, b) => {
                let i = at(i, &out);
                let end = (i + b.len()).min(out.len());
                out.splice(i..end, b.iter().copied());
            }
            Edit::Delete(a, b) | Edit::Repeat(a, b) => {
                let (a, b) = (at(a, &out), at(b, &out));
                let (from, to) = (a.min(b), a.max(b));
                // Short ranges: a whole file deleted is `Cut`'s job.
                let to = to.min(from + 64);
                if matches!(edit, Edit::Delete(..)) {
                    out.drain(from..to);
                } else {
                    let copy = out[from..to].to_vec();
                    out.splice(to..to, copy);
                }
            }
        }
    }
    out
}

/// A seed, mangled by one to eight edits, or (now and then) pure noise.
pub fn mangled(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        9 => (prop::sample::select(seeds), prop::collection::vec(edit(), 1..8))
            .prop_map(|(seed, edits)| apply(&seed, &edits)),
        1 => prop::collection::vec(any::<u8>(), 0..256),
    ]
}

/// The files of `dir` (not recursive) whose names end in `suffix`, read.
pub fn seeds_in(dir: &std::path::Path, suffix: &str) -> Vec<Vec<u8>> {
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("seed folder {}: {e}", dir.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}
