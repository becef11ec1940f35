//! The assembly configuration (eq. 11): a mechanism and one branch sign `t = -1` or `+1` per
//! triangulation of its chain, saying on which side of its base each triangle closes (the
//! six-bar's `t = (t1, t2, t3)`), with the integer code the plan seeds runs by, and its parsing
//! and printing (`t1,t2,t3`).

use std::fmt;
use std::str::FromStr;

use super::design::MAX_SIGNS;
use super::mechanism::Mechanism;

/// The assembly configuration: the mechanism and one sign `-1` or `+1` per triangulation of its
/// chain (eq. 11 for the six-bar's `t = (t1, t2, t3)`; docs/model.md for the others), saying on which
/// side of its base each triangle closes. Unused trailing signs are stored as 0. Naming the
/// mechanism here makes a configuration the whole choice of branch: the objective, the linkage
/// and the CSV key need nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Configuration {
    mechanism: Mechanism,
    signs: [i8; MAX_SIGNS],
}

impl Configuration {
    /// The paper's best configuration of the six-bar, `(-1, -1, -1)`.
    pub const PAPER: Configuration = Configuration {
        mechanism: Mechanism::PAPER,
        signs: [-1, -1, -1],
    };

    /// A six-bar configuration from three signs; `None` unless every entry is `-1` or `+1`.
    pub fn new(t: [i64; 3]) -> Option<Configuration> {
        Configuration::of(Mechanism::PAPER, &t)
    }

    /// A configuration of `mechanism`; `None` unless there are as many signs as it has and every
    /// one is `-1` or `+1`.
    pub fn of(mechanism: Mechanism, t: &[i64]) -> Option<Configuration> {
        if t.len() != mechanism.sign_count() {
            return None;
        }
        let mut signs = [0i8; MAX_SIGNS];
        for (slot, &value) in signs.iter_mut().zip(t) {
            *slot = match value {
                -1 => -1,
                1 => 1,
                _ => return None,
            };
        }
        Some(Configuration { mechanism, signs })
    }

    /// All `2^k` configurations of a mechanism with `k` signs, in the order of the rows of the
    /// configuration matrix (eq. 11): `t1` slowest, `-1` before `+1`.
    pub fn all_of(mechanism: Mechanism) -> Vec<Configuration> {
        let k = mechanism.sign_count();
        (0..1usize << k)
            .map(|i| {
                let mut signs = [0i8; MAX_SIGNS];
                for (j, slot) in signs.iter_mut().take(k).enumerate() {
                    *slot = if i & (1 << (k - 1 - j)) == 0 { -1 } else { 1 };
                }
                Configuration { mechanism, signs }
            })
            .collect()
    }

    /// All eight six-bar configurations (see [`Configuration::all_of`]).
    pub fn all() -> [Configuration; 8] {
        Configuration::all_of(Mechanism::PAPER)
            .try_into()
            .expect("three signs make eight configurations")
    }

    /// The mechanism.
    pub fn mechanism(self) -> Mechanism {
        self.mechanism
    }

    /// The signs as integers, unused ones 0.
    pub fn signs(self) -> [i8; MAX_SIGNS] {
        self.signs
    }

    /// The used signs.
    pub fn used_signs(&self) -> &[i8] {
        &self.signs[..self.mechanism.sign_count()]
    }

    /// The signs as `(t1, t2, t3)` columns, unused ones `None` (empty in CSV).
    pub fn columns(self) -> [Option<i8>; MAX_SIGNS] {
        self.signs.map(|s| (s != 0).then_some(s))
    }

    /// The configuration of `mechanism` in CSV columns `t1, t2, t3` (unused ones empty); `None`
    /// unless exactly the mechanism's signs are given, each `-1` or `+1`.
    pub fn from_columns(
        mechanism: Mechanism,
        columns: [Option<i8>; MAX_SIGNS],
    ) -> Option<Configuration> {
        let used: Vec<i64> = columns.iter().map_while(|c| c.map(i64::from)).collect();
        if columns.iter().skip(used.len()).any(Option::is_some) {
            return None;
        }
        Configuration::of(mechanism, &used)
    }

    /// The signs as floating-point factors for the `h` of eqs. 5–8 (unused ones 0).
    pub fn factors(self) -> [f64; MAX_SIGNS] {
        self.signs.map(f64::from)
    }

    /// The configuration's code `sum_j 2^(k-j) [t_j > 0]` over its `k` signs (docs/model.md; the
    /// six-bar's `4 [t1 > 0] + 2 [t2 > 0] + [t3 > 0]`): its position in
    /// [`Configuration::all_of`].
    pub fn code(self) -> u64 {
        let k = self.mechanism.sign_count();
        self.used_signs()
            .iter()
            .enumerate()
            .map(|(j, &s)| u64::from(s > 0) << (k - 1 - j))
            .sum()
    }

    /// Parses `t1[,t2[,t3]]` for `mechanism`, each `-1`, `1` or `+1`.
    pub fn parse(mechanism: Mechanism, s: &str) -> Result<Configuration, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let k = mechanism.sign_count();
        if parts.len() != k {
            return Err(format!(
                "expected {k} entr{} {} for {}, got {} in {s:?}",
                if k == 1 { "y" } else { "ies" },
                ["t1", "t2", "t3"][..k].join(","),
                mechanism.name(),
                parts.len()
            ));
        }
        let mut t = Vec::with_capacity(k);
        for part in &parts {
            t.push(match *part {
                "-1" => -1,
                "1" | "+1" => 1,
                other => return Err(format!("configuration entry {other:?} is not -1 or +1")),
            });
        }
        Ok(Configuration::of(mechanism, &t).expect("entries checked above"))
    }
}

impl fmt::Display for Configuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let signs: Vec<String> = self.used_signs().iter().map(i8::to_string).collect();
        write!(f, "{}", signs.join(","))
    }
}

impl FromStr for Configuration {
    type Err = String;

    /// Parses a six-bar configuration `t1,t2,t3` (see [`Configuration::parse`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Configuration::parse(Mechanism::PAPER, s)
    }
}
