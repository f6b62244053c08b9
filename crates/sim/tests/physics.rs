//! The model against exact answers.

mod common;

use approx::assert_relative_eq;
use pancat_sim::{simulate, Catenary, CatenarySpec, Modes, RunOptions, System, SystemSpec};
use std::f64::consts::PI;

fn catenary(v: serde_json::Value) -> Catenary {
    let spec: CatenarySpec = serde_json::from_value(v).unwrap();
    Catenary::from_spec(&spec, "").unwrap()
}

#[test]
fn taut_string_frequencies_are_exact() {
    let m = 30;
    let modes = Modes::compute(&catenary(common::taut_wires(m))).unwrap();
    let mut exact: Vec<f64> = Vec::new();
    for (t, rho) in [(9000.0f64, 0.3f64), (12000.0, 1.0)] {
        for k in 1..=m {
            exact.push(k as f64 * PI / 100.0 * (t / rho).sqrt());
        }
    }
    exact.sort_by(f64::total_cmp);
    assert_eq!(modes.all_omega().len(), 2 * m);
    for (w, e) in modes.all_omega().iter().zip(&exact) {
        assert_relative_eq!(*w, *e, max_relative = 1e-9);
    }
}

#[test]
fn static_point_load_converges_to_the_taut_wire_solution() {
    // Deflection of a taut wire under a point load P at a: P a (L − a) / (T L).
    let (l, t, a) = (100.0, 12000.0, 37.0);
    let exact_stiffness = t * l / (a * (l - a));
    let mut errors = Vec::new();
    for m in [25, 100, 400] {
        let modes = Modes::compute(&catenary(common::taut_wires(m))).unwrap();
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
    let (m, l) = (400, sys.modes().catenary().length);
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

/// Energy of a standing, undamped pantograph on an undamped catenary:
/// E = Σ ½(ż² + ω²z²) + ½M_h v_h² + ½M_f v_f² + ½K_h (y_h − y_f)² − F_0 y_h + G(y_h − y_cat),
/// with G(d) = (F_0 + K_s d)²/(2K_s) in contact, 0 otherwise (the contact law's potential).
#[test]
fn undamped_free_vibration_keeps_its_energy() {
    let mut spec = common::system("baseline");
    spec.catenary.damping_ratio = Some(0.0);
    spec.speed_kmh = 0.0;
    spec.time_step = 1e-4;
    spec.duration = 2.0;
    spec.window.start = 0.0;
    let p = &mut spec.pantographs[0];
    p.head_damping = 0.0;
    p.frame_damping = 0.0;
    p.start_position = 80.0;
    let sys = System::from_spec(&spec).unwrap();
    let p = &sys.pantographs()[0];
    let n = sys.n_modes();
    let energy = |y: &[f64]| {
        let mut phi = vec![0.0; n];
        let (y_cat, compression) = sys.contact(0, 0.0, y, &mut phi).unwrap();
        let _ = y_cat;
        let cat: f64 = (0..n)
            .map(|i| {
                let velocity = y[sys.padded_modes() + i];
                0.5 * (velocity.powi(2) + sys.modes().omega()[i].powi(2) * y[i].powi(2))
            })
            .sum();
        let s = &y[sys.pantograph_offset(0)..];
        let g = if compression > 0.0 {
            compression.powi(2) / (2.0 * p.shoe_stiffness())
        } else {
            0.0
        };
        cat + 0.5 * p.masses()[0] * s[1].powi(2)
            + 0.5 * p.masses()[1] * s[3].powi(2)
            + 0.5 * p.links()[0].stiffness * (s[0] - s[2]).powi(2)
            - p.uplift_force() * s[0]
            + g
    };
    let mut y = sys.initial_state();
    let e0 = energy(&y);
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
        largest_drift = largest_drift.max((energy(&y) - e0).abs());
        largest_kinetic =
            largest_kinetic.max(0.5 * p.masses()[1] * y[sys.pantograph_offset(0) + 3].powi(2));
    }
    // The system does move (energy is exchanged), and the total stays put.
    assert!(largest_kinetic > 1e-3, "{largest_kinetic}");
    assert!(
        largest_drift < 1e-8 * e0.abs().max(1.0),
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
