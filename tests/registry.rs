//! The checks every registered mechanism must pass, run over the registry itself, with the
//! centre lever of `examples/centre_lever` registered beside the built-in three: so a mechanism
//! is tested the moment it is registered. The fast chain against its reference chain, the exact
//! Jacobians against central differences, the built lengths kept at every pose, the built
//! dimensions read and set back exactly, and the adjustable tie rod that aligns the wheels.

mod common;

#[path = "../examples/centre_lever/mechanism.rs"]
mod centre_lever;

use std::sync::Once;

use common::*;
use nalgebra::Vector2;
use steerbench::model::design::{Design, MAX_SIGNS};
use steerbench::model::kinematics::wrap_deg;
use steerbench::model::kinematics::{LANES, MAX_ROWS, Poses};
use steerbench::model::mechanism::{MechanismModel, MechanismSpec};
use steerbench::model::mechanisms::register;
use steerbench::model::tangent::{PARAMS, Seeds, TangentPoint, TangentPose};
use steerbench::model::tolerance::{self, Adjust};
use steerbench::model::{
    Configuration, Linkage, Mechanism, Objective, ObjectiveSettings, Turns, Vehicle, reference,
};

/// Registers the centre lever once for every test of this binary.
fn registry() -> Vec<Mechanism> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        register(centre_lever::CentreLever).expect("the centre lever registers");
    });
    Mechanism::all()
}

#[test]
fn the_registry_knows_the_outside_mechanism_and_refuses_bad_declarations() {
    let names: Vec<&str> = registry().into_iter().map(Mechanism::name).collect();
    assert_eq!(
        names,
        ["centre_lever", "four_bar", "rack_pinion", "six_bar"]
    );
    let lever = Mechanism::named("centre_lever");
    assert!(lever > Mechanism::PAPER && lever.uses_pivot());
    assert_eq!(lever.variable_names(), ["a", "b", "c", "e", "beta"]);
    assert_eq!(Configuration::all_of(lever).len(), 4);
    let again = register(centre_lever::CentreLever).unwrap_err();
    assert!(again.contains("registered already"), "{again}");
    // The handle is written and read by name, as runs.csv does.
    let text = serde_json::to_string(&lever).unwrap();
    assert_eq!(text, "\"centre_lever\"");
    assert_eq!(serde_json::from_str::<Mechanism>(&text).unwrap(), lever);
    let unknown = serde_json::from_str::<Mechanism>("\"double_butterfly\"").unwrap_err();
    assert!(
        unknown.to_string().contains("centre_lever, four_bar"),
        "{unknown}"
    );
}

/// The centre lever declared with a row scale that is not one of its variables (`d`, index 3,
/// which it does not have: its square would be 0 and the QP's rows 1e12 times too large).
struct UnscaledLever;

impl MechanismModel for UnscaledLever {
    fn spec(&self) -> &'static MechanismSpec {
        static SPEC: std::sync::OnceLock<MechanismSpec> = std::sync::OnceLock::new();
        SPEC.get_or_init(|| MechanismSpec {
            name: "unscaled_lever",
            row_scales: &[1, 3],
            ..*centre_lever::CentreLever.spec()
        })
    }
    fn built_values(&self, linkage: &Linkage) -> Vec<f64> {
        centre_lever::CentreLever.built_values(linkage)
    }
    fn build(&self, linkage: &mut Linkage, values: &[f64]) {
        centre_lever::CentreLever.build(linkage, values)
    }
    fn chain_lanes(&self, linkage: &Linkage, c1x: [f64; LANES], c1y: [f64; LANES]) -> Poses<LANES> {
        centre_lever::CentreLever.chain_lanes(linkage, c1x, c1y)
    }
    fn chain_one(&self, linkage: &Linkage, c1x: [f64; 1], c1y: [f64; 1]) -> Poses<1> {
        centre_lever::CentreLever.chain_one(linkage, c1x, c1y)
    }
    fn chain_tangent(
        &self,
        linkage: &Linkage,
        seeds: &Seeds<PARAMS>,
        c1: TangentPoint<PARAMS>,
    ) -> TangentPose<PARAMS> {
        centre_lever::CentreLever.chain_tangent(linkage, seeds, c1)
    }
    fn reference_chain(
        &self,
        vehicle: &Vehicle,
        x: &Design,
        t: [f64; MAX_SIGNS],
        c1: Vector2<f64>,
    ) -> (Vector2<f64>, [f64; MAX_ROWS]) {
        centre_lever::CentreLever.reference_chain(vehicle, x, t, c1)
    }
}

#[test]
fn a_row_scale_must_be_one_of_the_mechanisms_variables() {
    let refused = register(UnscaledLever).unwrap_err();
    assert!(
        refused.contains("\"unscaled_lever\": assembly row scale 3 is not one of its variables"),
        "{refused}"
    );
    assert!(
        !Mechanism::all()
            .iter()
            .any(|m| m.name() == "unscaled_lever")
    );
    // Each built-in mechanism scales its rows by its tie rods (and the six-bar's middle row by
    // its centre link `d`, eq. 15).
    assert_eq!(Mechanism::named("six_bar").row_scales(), [1, 3, 1]);
    assert_eq!(Mechanism::named("four_bar").row_scales(), [1]);
    assert_eq!(Mechanism::named("rack_pinion").row_scales(), [1, 1]);
}

#[test]
fn every_fast_chain_matches_its_reference_chain() {
    let mut rng = rng(31);
    let vehicle = Vehicle::default();
    for mechanism in registry() {
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(vehicle, &ObjectiveSettings::default(), configuration);
            for k in 0..200 {
                let x = random_mechanism_design(&mut rng, mechanism, 0.5);
                assert_objective_matches_reference(&objective, &x);
                let linkage = Linkage::new(&vehicle, &x, configuration);
                let inner = -35.0 + 75.0 * k as f64 / 199.0;
                let (s, c) = inner.to_radians().sin_cos();
                let pose = linkage.pose(s, c);
                let (slow, rows) = reference::outer_deg(&vehicle, &x, configuration, inner);
                assert!(
                    wrap_deg(linkage.outer_deg(&pose) - slow).abs() < 1e-9,
                    "{mechanism} ({configuration}) at {inner}"
                );
                for (fast, slow) in pose.constraints.iter().zip(rows) {
                    assert!((fast - slow).abs() <= 1e-9 * slow.abs().max(1.0));
                }
            }
        }
    }
}

#[test]
fn every_jacobian_matches_central_differences() {
    let mut rng = rng(32);
    let vehicle = Vehicle::default();
    let settings = ObjectiveSettings {
        turns: Turns::Both,
        min_transmission_deg: Some(35.0),
        ..ObjectiveSettings::default()
    };
    for mechanism in registry() {
        let mut checked = 0;
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(vehicle, &settings, configuration);
            for _ in 0..8 {
                if let Some(x) = random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                    && !near_a_kink(&objective, &x)
                {
                    check_derivatives(&objective, &x);
                    checked += 1;
                }
            }
        }
        assert!(checked >= 4, "{mechanism}: {checked} designs checked");
    }
}

#[test]
fn every_linkage_keeps_its_built_lengths_and_aligns_by_its_tie_rod() {
    let mut rng = rng(33);
    let vehicle = Vehicle::default();
    for mechanism in registry() {
        let (mut found, mut aligned_designs) = (0, 0);
        for configuration in Configuration::all_of(mechanism) {
            let objective = Objective::new(vehicle, &ObjectiveSettings::default(), configuration);
            for _ in 0..3 {
                let Some(x) = random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                else {
                    continue;
                };
                found += 1;
                let linkage = Linkage::new(&vehicle, &x, configuration);
                for j in 0..=40 {
                    let inner = vehicle.max_inner_deg * (j as f64 / 20.0 - 1.0);
                    let (s, c) = inner.to_radians().sin_cos();
                    let pose = linkage.pose(s, c);
                    if !pose.closes() {
                        // The sampler's margin covers left turns; a right turn may not close.
                        continue;
                    }
                    for joint in mechanism.joints() {
                        let at = pose.node(&linkage, joint.at);
                        let rod = (pose.node(&linkage, joint.tie_rod_end) - at).norm();
                        let link = (pose.node(&linkage, joint.link_end) - at).norm();
                        assert!((rod - linkage.length(joint.tie_rod)).abs() < 1e-9);
                        assert!((link - linkage.length(joint.link)).abs() < 1e-9);
                    }
                }
                // The built dimensions read off a design and set back give the same poses, bit
                // for bit.
                let nominal = tolerance::nominal(&objective, &x);
                assert_eq!(nominal.len(), mechanism.built_dimensions().len());
                let rebuilt = tolerance::built(&objective, &nominal, Adjust::None);
                for inner in [0.0_f64, 10.0, 25.0, 40.0] {
                    let (s, c) = inner.to_radians().sin_cos();
                    assert_eq!(
                        rebuilt.pose(s, c),
                        linkage.pose(s, c),
                        "{mechanism} ({configuration}) rebuilt at {inner}"
                    );
                }
                // Re-set, the adjustable tie rod puts C2 where the wheels point straight ahead
                // together, or, where the configuration's branch is the other root of that
                // triangle, at the target's mirror image across the base `fixed end -> A2`.
                let aligned = tolerance::built(&objective, &nominal, Adjust::Toe);
                let pose = aligned.pose(0.0, 1.0);
                let straight = aligned.outer_deg(&pose);
                let a2 = aligned.right_kingpin;
                let target = a2
                    + aligned.arm_right
                        * Vector2::new(aligned.cos_beta_right, aligned.sin_beta_right);
                let fixed = pose.node(&aligned, mechanism.adjustable_tie_rod().fixed_end);
                let base = (a2 - fixed).normalize();
                let offset = target - fixed;
                let mirror = fixed + 2.0 * offset.dot(&base) * base - offset;
                if straight.abs() < 1e-9 {
                    aligned_designs += 1;
                } else {
                    assert!(
                        (pose.c2 - mirror).norm() < 1e-9,
                        "{mechanism} ({configuration}): {straight} deg straight ahead"
                    );
                }
            }
        }
        assert!(found >= 2, "{mechanism}: {found} assembling designs");
        assert!(aligned_designs >= 1, "{mechanism}: none aligned");
    }
}

#[test]
fn every_dense_sweeps_constraint_rows_match_central_differences() {
    // A right-turn point of the sweep holds the right wheel, so its rows move with the left-wheel
    // angle that reaches it: the rows' Jacobian must be that of the constraints as the next sweep
    // evaluates them (at that sweep's own angles), not at the angles held.
    use steerbench::model::Alignment;
    use steerbench::model::sweep_error::{constraint_angles_deg, dense_sweep, linearize_sweep};
    let mut rng = rng(34);
    let vehicle = Vehicle::default();
    for mechanism in registry() {
        let mut checked = 0;
        for alignment in [Alignment::None, Alignment::Toe] {
            let settings = ObjectiveSettings {
                turns: Turns::Both,
                min_transmission_deg: Some(35.0),
                sweep_points: 41,
                alignment,
                ..ObjectiveSettings::default()
            };
            for configuration in Configuration::all_of(mechanism) {
                let objective = Objective::new(vehicle, &settings, configuration);
                for _ in 0..6 {
                    let Some(x) = random_assembling_design(&mut rng, &vehicle, configuration, 1e-3)
                    else {
                        continue;
                    };
                    let sweep = dense_sweep(&objective, &x);
                    if sweep.right_locks
                        || near_a_kink(&objective, &x)
                        || !sweep.max_abs_deg.is_finite()
                    {
                        continue;
                    }
                    let lin = linearize_sweep(&objective, &x, &sweep).linearization;
                    let rows_at = |y: &steerbench::model::Design| {
                        let s = dense_sweep(&objective, y);
                        let angles = constraint_angles_deg(&objective, &s);
                        objective.at_angles(&angles).linearize(y).constraints
                    };
                    for &j in mechanism.variables() {
                        let h = 1e-6 * (1.0 + x[j].abs());
                        let (mut up, mut down) = (x, x);
                        up[j] += h;
                        down[j] -= h;
                        let (cu, cd) = (rows_at(&up), rows_at(&down));
                        for c in 0..lin.constraints.len() {
                            let fd = (cu[c] - cd[c]) / (2.0 * h);
                            let exact = lin.constraint_jacobian[(c, j)];
                            assert!(
                                (fd - exact).abs() <= 1e-4 * (1.0 + exact.abs()),
                                "{mechanism} ({configuration}) {alignment:?} row {c} variable {j}: exact {exact}, differences {fd}"
                            );
                        }
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked >= 4, "{mechanism}: {checked} designs checked");
    }
}

#[test]
fn only_a_mechanism_with_an_interval_chain_can_be_certified() {
    // The built-in three implement MechanismModel::interval_chain; the centre lever does not (the
    // default), and the interval model names it and the method.
    use steerbench::model::interval_chain::IntervalModel;
    for mechanism in registry() {
        let objective = Objective::new(
            Vehicle::default(),
            &ObjectiveSettings::default(),
            Configuration::all_of(mechanism)[0],
        );
        let model = IntervalModel::new(&objective);
        if mechanism.name() == "centre_lever" {
            let error = model.unwrap_err();
            assert!(
                error.contains(
                    "centre_lever has no interval chain (MechanismModel::interval_chain)"
                ),
                "{error}"
            );
        } else {
            assert!(model.is_ok(), "{mechanism}");
        }
    }
}
