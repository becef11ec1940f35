//! The registry of mechanisms: the built-in three, one line each, and those a program registers
//! at run time ([`register`]). Every list of mechanism names, help text and error message is built
//! from here, and a handle's place here is its order. One file per built-in mechanism of
//! docs/model.md: its variables, bounds, joints, links, built dimensions, adjustable tie rod, the
//! chain from `C1` to `C2` (in lanes and with derivatives) and its reference chain. What they
//! share lives in [`super::kinematics`], [`super::tangent`] and [`super::mechanism`].

use std::sync::RwLock;

use super::design::{BUILT_DIMENSION_NAMES, MAX_SIGNS, N_VARS};
use super::kinematics::{MAX_JOINTS, MAX_ROWS};
use super::mechanism::{Mechanism, MechanismModel};

pub mod four_bar;
pub mod rack_pinion;
pub mod six_bar;

/// The built-in mechanisms, one line each, in the order of their handles; the first is the
/// paper's and the default.
const BUILT_IN: [&dyn MechanismModel; 3] = [
    &six_bar::SixBar,
    &four_bar::FourBar,
    &rack_pinion::RackPinion,
];

/// The mechanisms registered at run time, after the built-in ones.
static REGISTERED: RwLock<Vec<&'static dyn MechanismModel>> = RwLock::new(Vec::new());

/// Registers a mechanism defined outside the crate: from now on manifests, `evaluate`, the
/// report and every list of names know it. Refused (nothing registered) when its name is taken
/// or not `[a-z0-9_]+`, or its declaration breaks a limit of the shared model ([`MAX_SIGNS`]
/// signs, [`MAX_ROWS`] rows, [`MAX_JOINTS`] joints, variables of the union vector, one bound
/// each, built dimensions named from [`BUILT_DIMENSION_NAMES`] and ending with the arm angles).
pub fn register(model: impl MechanismModel) -> Result<Mechanism, String> {
    check(&model)?;
    let model: &'static dyn MechanismModel = Box::leak(Box::new(model));
    let mut registered = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    if Mechanism::from_name_in(&registered, model.spec().name).is_some() {
        return Err(format!(
            "a mechanism named {:?} is registered already",
            model.spec().name
        ));
    }
    registered.push(model);
    Ok(Mechanism::at(model, BUILT_IN.len() + registered.len() - 1))
}

/// The declaration checks of [`register`].
fn check(model: &dyn MechanismModel) -> Result<(), String> {
    let spec = model.spec();
    let name = spec.name;
    let fail = |what: String| Err(format!("mechanism {name:?}: {what}"));
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    {
        return fail("a name is lower-case letters, digits and _".into());
    }
    if spec.signs > MAX_SIGNS {
        return fail(format!("{} signs, at most {MAX_SIGNS}", spec.signs));
    }
    if spec.row_scales.len() > MAX_ROWS {
        return fail(format!(
            "{} assembly rows, at most {MAX_ROWS}",
            spec.row_scales.len()
        ));
    }
    if spec.joints.len() > MAX_JOINTS {
        return fail(format!(
            "{} joints, at most {MAX_JOINTS}",
            spec.joints.len()
        ));
    }
    let variables = spec.variables;
    let mut seen = [false; N_VARS];
    for &i in variables {
        if i >= N_VARS || std::mem::replace(&mut seen[i], true) {
            return fail(format!(
                "variable index {i} is not a distinct index below {N_VARS}"
            ));
        }
    }
    if let Some(i) = spec.row_scales.iter().find(|i| !variables.contains(i)) {
        return fail(format!(
            "assembly row scale {i} is not one of its variables (a link whose square scales the row)"
        ));
    }
    let (lower, upper) = (spec.lower, spec.upper);
    if lower.len() != variables.len() || upper.len() != variables.len() {
        return fail("one default bound per variable on each side".into());
    }
    let built = spec.built_dimensions;
    if !built.ends_with(&["beta_L", "beta_R"]) {
        return fail("the built dimensions end with beta_L, beta_R".into());
    }
    if let Some(name) = built.iter().find(|n| !BUILT_DIMENSION_NAMES.contains(n)) {
        return fail(format!(
            "built dimension {name:?} is none of {}",
            BUILT_DIMENSION_NAMES.join(", ")
        ));
    }
    Ok(())
}

impl Mechanism {
    /// The paper's central-bellcrank six-bar, the default mechanism.
    pub const PAPER: Mechanism = Mechanism::at(BUILT_IN[0], 0);

    /// Every registered mechanism, in the order of their names.
    pub fn all() -> Vec<Mechanism> {
        let registered = REGISTERED.read().unwrap_or_else(|e| e.into_inner());
        let mut all: Vec<Mechanism> = BUILT_IN
            .iter()
            .chain(registered.iter())
            .enumerate()
            .map(|(index, &model)| Mechanism::at(model, index))
            .collect();
        all.sort_by_key(|m| m.name());
        all
    }

    /// The names of every registered mechanism, in order.
    pub fn names() -> Vec<&'static str> {
        Mechanism::all().into_iter().map(Mechanism::name).collect()
    }

    /// The names joined for a message: `four_bar, rack_pinion or six_bar`.
    pub fn names_text() -> String {
        let names = Mechanism::names();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => names.join(""),
        }
    }

    /// "has no bellcrank pivot (only six_bar has one)", for a mechanism without the pivot that
    /// a manifest's pivot setting names.
    pub fn no_pivot_message(self) -> String {
        let with: Vec<&str> = Mechanism::all()
            .into_iter()
            .filter(|m| m.uses_pivot())
            .map(Mechanism::name)
            .collect();
        format!(
            "the {} has no bellcrank pivot (only {} {})",
            self.name(),
            with.join(", "),
            if with.len() == 1 {
                "has one"
            } else {
                "have one"
            }
        )
    }

    /// "`name` is not a mechanism; expected four_bar, rack_pinion or six_bar".
    pub fn unknown_message(name: &str) -> String {
        format!(
            "{name:?} is not a mechanism; expected {}",
            Mechanism::names_text()
        )
    }

    /// The registered mechanism of a name.
    pub fn from_name(name: &str) -> Option<Mechanism> {
        let registered = REGISTERED.read().unwrap_or_else(|e| e.into_inner());
        Mechanism::from_name_in(&registered, name)
    }

    /// [`Mechanism::from_name`] over a view of the run-time registrations.
    fn from_name_in(registered: &[&'static dyn MechanismModel], name: &str) -> Option<Mechanism> {
        BUILT_IN
            .iter()
            .chain(registered.iter())
            .position(|m| m.spec().name == name)
            .map(|index| {
                let model = BUILT_IN
                    .get(index)
                    .copied()
                    .unwrap_or_else(|| registered[index - BUILT_IN.len()]);
                Mechanism::at(model, index)
            })
    }

    /// The registered mechanism of a name; panics when there is none (for tests and examples
    /// that name a mechanism they know is there).
    pub fn named(name: &str) -> Mechanism {
        Mechanism::from_name(name)
            .unwrap_or_else(|| panic!("no mechanism named {name:?} is registered"))
    }
}

impl Default for Mechanism {
    /// The paper's six-bar.
    fn default() -> Mechanism {
        Mechanism::PAPER
    }
}
