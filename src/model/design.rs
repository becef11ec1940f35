//! The design vector (eq. 16) and the assembly configuration (eq. 11).

use std::fmt;
use std::str::FromStr;

/// Number of design variables in `x = [a, b, c, d, e, beta]` (eq. 16).
pub const N_VARS: usize = 6;

/// Names of the design variables in the order of eq. 16, as they appear in CSV and manifests.
pub const VARIABLE_NAMES: [&str; N_VARS] = ["a", "b", "c", "d", "e", "beta"];

/// Index of `beta` (degrees) in the design vector.
pub const BETA: usize = 5;

/// A design `x = [a, b, c, d, e, beta]` (eq. 16): lengths in cm, `beta` in degrees.
///
/// - `a`: steering arm `A1C1` and `A2C2`;
/// - `b`: tie rods `C1D1` and `D2C2`;
/// - `c`: bellcrank arms `BD1` and `BD2`;
/// - `d`: bellcrank base `D1D2`;
/// - `e`: pivot parameter (its meaning depends on [`crate::model::Pivot`]);
/// - `beta`: steering-arm angle parameter of eq. 4.
pub type Design = [f64; N_VARS];

/// Index of a design variable by its name in eq. 16.
pub fn variable_index(name: &str) -> Option<usize> {
    VARIABLE_NAMES.iter().position(|&n| n == name)
}

/// The assembly configuration `t = (t1, t2, t3)`, each `-1` or `+1` (eq. 11): on which side of its
/// base each of the three triangulations (eqs. 5–8) closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Configuration([i8; 3]);

impl Configuration {
    /// The paper's best configuration, `(-1, -1, -1)`.
    pub const PAPER: Configuration = Configuration([-1, -1, -1]);

    /// A configuration from three signs; `None` unless every entry is `-1` or `+1`.
    pub fn new(t: [i64; 3]) -> Option<Configuration> {
        let mut signs = [0i8; 3];
        for (slot, &value) in signs.iter_mut().zip(&t) {
            *slot = match value {
                -1 => -1,
                1 => 1,
                _ => return None,
            };
        }
        Some(Configuration(signs))
    }

    /// All eight configurations, in the order of the rows of the configuration matrix (eq. 11):
    /// `t1` slowest, `-1` before `+1`.
    pub fn all() -> [Configuration; 8] {
        let mut all = [Configuration::PAPER; 8];
        for (i, slot) in all.iter_mut().enumerate() {
            let sign = |bit: usize| if i & (1 << bit) == 0 { -1 } else { 1 };
            *slot = Configuration([sign(2), sign(1), sign(0)]);
        }
        all
    }

    /// The three signs as integers.
    pub fn signs(self) -> [i8; 3] {
        self.0
    }

    /// The three signs as floating-point factors for the `h` of eqs. 5–8.
    pub fn factors(self) -> [f64; 3] {
        self.0.map(f64::from)
    }
}

impl fmt::Display for Configuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
    }
}

impl FromStr for Configuration {
    type Err = String;

    /// Parses `t1,t2,t3`, each `-1`, `1` or `+1`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(format!(
                "expected three entries t1,t2,t3, got {} in {s:?}",
                parts.len()
            ));
        }
        let mut t = [0i64; 3];
        for (slot, part) in t.iter_mut().zip(&parts) {
            *slot = match *part {
                "-1" => -1,
                "1" | "+1" => 1,
                other => return Err(format!("configuration entry {other:?} is not -1 or +1")),
            };
        }
        Ok(Configuration::new(t).expect("entries checked above"))
    }
}

/// Parses `a,b,c,d,e,beta` into a design: exactly six finite numbers.
pub fn parse_design(s: &str) -> Result<Design, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N_VARS {
        return Err(format!(
            "expected six numbers a,b,c,d,e,beta, got {} in {s:?}",
            parts.len()
        ));
    }
    let mut x = [0.0; N_VARS];
    for ((slot, part), name) in x.iter_mut().zip(&parts).zip(VARIABLE_NAMES) {
        let value: f64 = part
            .parse()
            .map_err(|_| format!("{name} = {part:?} is not a number"))?;
        if !value.is_finite() {
            return Err(format!("{name} = {part} is not finite"));
        }
        *slot = value;
    }
    Ok(x)
}
