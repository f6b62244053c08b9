//! The model against exact answers.

use crate::common;

use approx::assert_relative_eq;
use pancat_sim::reference::{energy, taut};
use pancat_sim::{simulate, Catenary, CatenarySpec, Modes, RunOptions, System, SystemSpec};

fn catenary(spec: CatenarySpec) -> Catenary {
    Catenary::from_spec(&spec, "").unwrap()
}

#[test]
fn taut_string_frequencies_are_exact() {
    let m = 30;
    let modes = Modes::compute(&catenary(taut::taut_wires(m))).unwrap();
    let exact = taut::frequencies(m);
    assert_eq!(modes.all_omega().len(), 2 * m);
    for (w, e) in modes.all_omega().iter().zip(&exact) {
        assert_relative_eq!(*w, *e, max_relative = taut::FREQUENCY_TOLERANCE);
    }
}

#[test]
fn static_point_load_converges_to_the_taut_wire_solution() {
    // Deflection of a taut wire under a point load P at a: P a (L − a) / (T L).
    let a = 37.0;
    let exact_stiffness = taut::point_load_stiffness(taut::CONTACT_WIRE.0, taut::LENGTH, a);
    let mut errors = Vec::new();
    for m in [25, 100, 400] {
        let modes = Modes::compute(&catenary(taut::taut_wires(m))).unwrap();
        let k = modes.static_stiffness(a);
        errors.push((k / exact_stiffness - 1.0).abs());
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 2e-3, "{errors:?}");
}

#[test]
fn contact_basis_matches_the_sine_series() {
    // The integrator's evaluation (sine recurrence, re-seeded every 64
    // terms; fused multiply–adds) against term-by-term sums with `sin`, at
    // M = 400 (recurrences over 64 terms), to 1e-12 of the largest shape
    // (sums of 400 rounded terms; measured 1.1e-13).
    let mut spec = common::system("baseline");
    spec.catenary.sine_terms = 400;
    let sys = System::from_spec(&spec).unwrap();
    let (m, l) = (400, sys.modes().catenary().length());
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for j in 0..97 {
        let x = j as f64 * 0.983 * l / 97.0 + 0.1;
        let (phi, rest) = sys.modes().basis().at(x);
        assert_eq!(rest, 0.0);
        for (i, v) in phi.iter().enumerate() {
            let direct: f64 = (0..m)
                .map(|r| {
                    sys.modes().amplitudes()[(m + r, i)]
                        * ((r + 1) as f64 * std::f64::consts::PI * x / l).sin()
                })
                .sum();
            worst = worst.max((v - direct).abs());
            scale = scale.max(direct.abs());
        }
    }
    assert!(worst < 1e-12 * scale, "{worst:e} against {scale:e}");
}

/// Energy of a standing, undamped pantograph on an undamped catenary
/// ([`pancat_sim::reference::energy`]): the run must keep it.
#[test]
fn undamped_free_vibration_keeps_its_energy() {
    let spec = energy::standing_undamped(common::system("baseline"));
    let sys = System::from_spec(&spec).unwrap();
    let p = &sys.pantographs()[0];
    let total = |y: &[f64]| energy::energy(&sys, y);
    let mut y = sys.initial_state();
    let e0 = total(&y);
    let mut rk4 = pancat_sim::integrator::Rk4::new(&sys);
    let mut stops = vec![Default::default()];
    let mut largest_drift: f64 = 0.0;
    let mut largest_kinetic: f64 = 0.0;
    for k in 0..sys.steps() {
        rk4.step(
            &sys,
            k as f64 * sys.time_step(),
            sys.time_step(),
            &mut y,
            &mut stops,
        );
        largest_drift = largest_drift.max((total(&y) - e0).abs());
        largest_kinetic =
            largest_kinetic.max(0.5 * p.masses()[1] * y[sys.pantograph_offset(0) + 3].powi(2));
    }
    // The system does move (energy is exchanged), and the total stays put.
    assert!(largest_kinetic > 1e-3, "{largest_kinetic}");
    assert!(
        largest_drift < energy::ENERGY_TOLERANCE * e0.abs().max(1.0),
        "drift {largest_drift} of {e0}"
    );
}

#[test]
fn sagged_catenary_starts_in_equilibrium_with_the_requested_sag() {
    let mut spec: SystemSpec = common::system("baseline");
    spec.catenary.sag = 0.08;
    // The thesis's definition (A.68): the sag at midspan, here x = L/2.
    let sys = System::from_spec(&spec).unwrap();
    let z = &sys.modes().sag_displacement();
    assert_relative_eq!(
        -sys.modes().contact_wire_displacement(z, 98.3),
        0.08,
        max_relative = 1e-9
    );
    // Or the lowest point of the wire.
    spec.catenary.sag_reference = pancat_sim::spec::SagReference::Maximum;
    let sys = System::from_spec(&spec).unwrap();
    let z = &sys.modes().sag_displacement();
    let deepest = (0..=2000)
        .map(|j| {
            -sys.modes()
                .contact_wire_displacement(z, j as f64 * 196.6 / 2000.0)
        })
        .fold(f64::MIN, f64::max);
    assert_relative_eq!(deepest, 0.08, max_relative = 1e-3);
    // At rest and before the pantograph arrives, nothing moves: the derivatives vanish.
    let y = sys.initial_state();
    let mut out = vec![0.0; y.len()];
    spec.pantographs[0].start_position = -10.0;
    let away = System::from_spec(&spec).unwrap();
    let mut shapes = pancat_sim::system::ContactShapes::new(&away);
    shapes.fill(&away, 0.0);
    away.derivatives(&y, &[Default::default()], &shapes, &mut out, &mut [None]);
    assert!(out.iter().all(|v| v.abs() < 1e-9), "{out:?}");
    let _ = simulate(&sys, &RunOptions::default()).unwrap();
}
