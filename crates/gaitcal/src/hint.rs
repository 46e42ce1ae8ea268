//! The options a message points to, which each front end names in its own words.
//!
//! The core's messages and warnings name no front end's flag. Where one says which option
//! fixes a problem, it writes that [`Hint`]'s marker (`⟨rate⟩`, `⟨map acc_x=COLUMN:g⟩`: the
//! key, then what to give), and each front end renders the markers with [`render`] in its
//! own vocabulary: the command line as `--rate HZ` and `--map acc_x=COLUMN:g`, Python as
//! `rate_hz=` and `map=["acc_x=COLUMN:g"]`, as polars renders one error per front end. A Rust
//! caller who prints an error as it is reads the marker's key, which [`Hint::key`] lists.

use std::borrow::Cow;
use std::fmt;

/// An option that a message says to set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Hint {
    /// The sampling rate (Hz), in place of the time column.
    Rate,
    /// A column map entry (`QUANTITY=COLUMN[:UNIT[:SCALE]]`).
    Map,
    /// A named input format.
    Format,
    /// The sensitivity bracket searched.
    Bracket,
    /// How many trials must converge at a rate.
    MinConverged,
    /// The gyroscope axes a sensitivity scales.
    Axes,
    /// A whole recording's known climb (m).
    TotalHeight,
    /// A whole recording's known walked distance (m).
    TotalDistance,
    /// A targets file of windows with known displacements.
    Targets,
    /// The samples a chunk of a streamed recording holds.
    ChunkSamples,
    /// The optional low-pass cut-off (Hz).
    Cutoff,
    /// The report printed (or returned) rather than written to a file.
    Json,
    /// Reading a recording in chunks rather than whole.
    Stream,
}

impl Hint {
    /// Every hint.
    pub const ALL: [Hint; 13] = [
        Hint::Rate,
        Hint::Map,
        Hint::Format,
        Hint::Bracket,
        Hint::MinConverged,
        Hint::Axes,
        Hint::TotalHeight,
        Hint::TotalDistance,
        Hint::Targets,
        Hint::ChunkSamples,
        Hint::Cutoff,
        Hint::Json,
        Hint::Stream,
    ];

    /// The hint's key in a marker.
    pub fn key(self) -> &'static str {
        match self {
            Hint::Rate => "rate",
            Hint::Map => "map",
            Hint::Format => "format",
            Hint::Bracket => "bracket",
            Hint::MinConverged => "min_converged",
            Hint::Axes => "axes",
            Hint::TotalHeight => "total_height",
            Hint::TotalDistance => "total_distance",
            Hint::Targets => "targets",
            Hint::ChunkSamples => "chunk_samples",
            Hint::Cutoff => "cutoff",
            Hint::Json => "json",
            Hint::Stream => "stream",
        }
    }

    /// The marker of this hint with what to give (`⟨map acc_x=COLUMN:g⟩`).
    pub fn with(self, value: impl fmt::Display) -> String {
        format!("{OPEN}{} {value}{CLOSE}", self.key())
    }

    fn of_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|h| h.key() == key)
    }
}

/// The marker of this hint alone (`⟨rate⟩`).
impl fmt::Display for Hint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{OPEN}{}{CLOSE}", self.key())
    }
}

const OPEN: char = '⟨';
const CLOSE: char = '⟩';

/// `text` with each marker replaced by `name(hint, value)` (the value given with it, if any);
/// a bracket that opens no known marker is left as it is.
pub fn render(text: &str, name: impl Fn(Hint, Option<&str>) -> String) -> Cow<'_, str> {
    if !text.contains(OPEN) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(OPEN) {
        out.push_str(&rest[..i]);
        let after = &rest[i + OPEN.len_utf8()..];
        let parsed = after.find(CLOSE).and_then(|j| {
            let inner = &after[..j];
            let (key, value) = match inner.split_once(' ') {
                Some((k, v)) => (k, Some(v)),
                None => (inner, None),
            };
            Hint::of_key(key).map(|h| (name(h, value), j))
        });
        match parsed {
            Some((named, j)) => {
                out.push_str(&named);
                rest = &after[j + CLOSE.len_utf8()..];
            }
            None => {
                out.push(OPEN);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    Cow::Owned(out)
}

/// Whether `text` holds a marker.
pub fn has_marker(text: &str) -> bool {
    render(text, |_, _| String::new()) != text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_are_rendered_and_other_text_kept() {
        let text = format!(
            "give {} or {} (⟨nonsense⟩ ⟨)",
            Hint::Rate,
            Hint::Map.with("time=COLUMN:s:0.001")
        );
        let cli = render(&text, |h, v| match v {
            Some(v) => format!("--{} {v}", h.key().replace('_', "-")),
            None => format!("--{}", h.key().replace('_', "-")),
        });
        assert_eq!(
            cli,
            "give --rate or --map time=COLUMN:s:0.001 (⟨nonsense⟩ ⟨)"
        );
        assert!(has_marker(&text) && !has_marker(&cli));
        for h in Hint::ALL {
            assert_eq!(render(&h.to_string(), |g, _| g.key().into()), h.key());
        }
    }
}
