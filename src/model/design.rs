//! The design vector (eq. 16, widened to every mechanism of docs/model.md): its entries, their
//! names and the parsing of their values (the assembly configuration of eq. 11 is
//! [`super::configuration`]).
//!
//! A design is a point of the union of the mechanisms' variables, `[a, b, c, d, e, beta, r, h]`:
//! a shared name keeps its meaning across mechanisms (`a` steering arm, `b` tie rod, `beta` arm
//! angle), and each mechanism reads only its own entries ([`crate::model::Mechanism::variables`]),
//! the others staying 0. The six-bar's `x = [a, b, c, d, e, beta]` (eq. 16) is the first six, so
//! its designs, bounds and columns are what they always were.

/// Number of entries of the union design vector `[a, b, c, d, e, beta, r, h]`.
pub const N_VARS: usize = 8;

/// Names of the union design vector's entries, as they appear in CSV and manifests.
pub const VARIABLE_NAMES: [&str; N_VARS] = ["a", "b", "c", "d", "e", "beta", "r", "h"];

/// Every name a built dimension (docs/model.md#built-dimensions) may have: the union of the
/// mechanisms' built links and angles, as the union vector is of their variables, so that every
/// mechanism's `sensitivity_<dim>` and `tol_worst_<dim>` columns have a place in `runs.csv`.
pub const BUILT_DIMENSION_NAMES: [&str; 14] = [
    "a_L", "a_R", "b", "b_L", "b_R", "c_L", "c_R", "d", "B_x", "B_y", "r", "h", "beta_L", "beta_R",
];

/// Index of `beta` (degrees) in the design vector.
pub const BETA: usize = 5;

/// A design `[a, b, c, d, e, beta, r, h]`: lengths in cm, `beta` in degrees; a mechanism's
/// unused entries are 0.
///
/// - `a`: steering arms `A1C1` and `A2C2`;
/// - `b`: tie rods;
/// - `c`, `d`: the six-bar's bellcrank arms `BD1`, `BD2` and base `D1D2`;
/// - `e`: the six-bar's pivot parameter (its meaning depends on [`crate::model::Pivot`]);
/// - `beta`: steering-arm angle parameter of eq. 4;
/// - `r`, `h`: the rack and pinion's rack length `R1R2` and rack height (docs/model.md).
pub type Design = [f64; N_VARS];

/// Index of a design variable by its name.
pub fn variable_index(name: &str) -> Option<usize> {
    VARIABLE_NAMES.iter().position(|&n| n == name)
}

/// Most branch signs any mechanism has (the six-bar's three).
pub const MAX_SIGNS: usize = 3;

/// Parses comma-separated values of the named variables (in that order): finite numbers, as many
/// as there are names.
pub fn parse_values(s: &str, names: &[&str]) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != names.len() {
        return Err(format!(
            "expected {} numbers {}, got {} in {s:?}",
            names.len(),
            names.join(","),
            parts.len()
        ));
    }
    parts
        .iter()
        .zip(names)
        .map(|(part, name)| {
            let value: f64 = part
                .parse()
                .map_err(|_| format!("{name} = {part:?} is not a number"))?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(format!("{name} = {part} is not finite"))
            }
        })
        .collect()
}
