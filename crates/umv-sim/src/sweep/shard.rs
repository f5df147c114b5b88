//! Shards of a sweep: the runs i ≡ I (mod M), for spreading a sweep over machines.

use std::str::FromStr;

/// Shard I of M: the runs i with i ≡ I (mod M). `0/1` is the whole sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, in 0..M.
    pub index: usize,
    /// M ≥ 1.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// The run indices of this shard among `runs` runs.
    pub fn runs(&self, runs: usize) -> impl Iterator<Item = usize> + use<> {
        (self.index..runs).step_by(self.count.max(1))
    }

    /// The suffix of this shard's output files: empty for the whole sweep,
    /// `-shard-I-of-M` otherwise.
    pub fn suffix(&self) -> String {
        if self.count == 1 {
            String::new()
        } else {
            format!("-shard-{}-of-{}", self.index, self.count)
        }
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/M` with 0 ≤ I < M.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (index, count) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}`: expected I/M, e.g. 3/10"))?;
        let parse = |part: &str| {
            part.trim()
                .parse::<usize>()
                .map_err(|err| format!("`{text}`: {err}"))
        };
        let (index, count) = (parse(index)?, parse(count)?);
        if count == 0 || index >= count {
            return Err(format!("`{text}`: needs 0 ≤ I < M"));
        }
        Ok(Self { index, count })
    }
}
