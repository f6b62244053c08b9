//! The catenary's added elements against exact answers: a point mass on a
//! taut wire (the transcendental frequency equation), a steady arm (the
//! static stiffness at the support), Rayleigh damping (the free decay of a
//! mode with ratio α/2ω + βω/2), and the generalised eigenproblem's
//! mass-normalised modes and static load against a direct solve.

use crate::common;

use nalgebra::DVector;
use pancat_sim::catenary::element::MassMatrix;
use pancat_sim::catenary::modes::energy_matrices;
use pancat_sim::reference::{oscillators, taut};
use pancat_sim::{Catenary, CatenarySpec, Modes, System};
use std::f64::consts::PI;

fn catenary(v: serde_json::Value) -> Catenary {
    let spec: CatenarySpec = serde_json::from_value(v).unwrap();
    Catenary::from_spec(&spec, "").unwrap()
}

/// The bare taut wires of `pancat_sim::reference::taut` with extra keys.
fn taut_with(m: usize, extra: serde_json::Value) -> Catenary {
    let mut v = taut::taut_wires_json(m);
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    catenary(v)
}

#[test]
fn point_mass_on_a_taut_wire_matches_the_frequency_equation() {
    // Contact wire of `taut_wires`: 12 kN, 1 kg/m, 100 m; 10 kg at 37 m.
    let (t, rho) = taut::CONTACT_WIRE;
    let exact = taut::point_mass_frequency(t, rho, taut::LENGTH, 37.0, 10.0).unwrap();
    let mut found = Vec::new();
    for m in [50, 100, 200] {
        let cat = taut_with(
            m,
            serde_json::json!({"point_masses": [
                {"position": 37.0, "mass": 10.0, "wire": "contact_wire"}
            ]}),
        );
        let modes = Modes::compute(&cat).unwrap();
        found.push(modes.all_omega()[0]);
    }
    // Rayleigh–Ritz: from above, closer with every M.
    assert!(
        found[0] >= found[1] && found[1] >= found[2] && found[2] >= exact * (1.0 - 1e-12),
        "{found:?} vs {exact}"
    );
    // The shape has a kink at the mass, so the sine coefficients fall as
    // 1/m² and the frequency error as 1/M: it halves when M doubles, and
    // Richardson's extrapolation 2ω(2M) − ω(M) removes it.
    let errors: Vec<f64> = found.iter().map(|w| w / exact - 1.0).collect();
    for pair in errors.windows(2) {
        let rate = pair[0] / pair[1];
        assert!((rate - 2.0).abs() < 0.1, "error ratio {rate}: {errors:?}");
    }
    assert!(errors[2] < 5e-5, "M = 200: {} vs {exact} rad/s", found[2]);
    let extrapolated = 2.0 * found[2] - found[1];
    assert!(
        (extrapolated / exact - 1.0).abs() < 1e-6,
        "{extrapolated} vs {exact}"
    );
    // The mass lowers the wire's first frequency (bare: π/L·√(T/ρ)).
    assert!(exact < PI / 100.0 * 12000f64.sqrt());
}

#[test]
fn steady_arm_adds_its_stiffness_at_the_support() {
    // A taut wire and a spring k at a in parallel: T L / (a (L − a)) + k.
    let (l, t, a, k) = (taut::LENGTH, taut::CONTACT_WIRE.0, 37.0, 5.0e4);
    let exact = taut::point_load_stiffness(t, l, a) + k;
    let mut errors = Vec::new();
    for m in [25, 100, 400] {
        let cat = taut_with(
            m,
            serde_json::json!({"steady_arms": [
                {"position": a, "stiffness": k, "mass": 0.8}
            ]}),
        );
        let modes = Modes::compute(&cat).unwrap();
        errors.push((modes.static_stiffness(a) / exact - 1.0).abs());
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 1e-3, "{errors:?}");
}

/// A mode set free from a displacement decays as
/// z0 e^(−ζωt) (cos ω_d t + ζ/√(1−ζ²) sin ω_d t), ζ = α/2ω + βω/2.
#[test]
fn rayleigh_damping_gives_each_mode_its_ratio() {
    let mut spec = common::system("baseline");
    spec.catenary.damping_ratio = None;
    spec.catenary.rayleigh_damping = Some(pancat_sim::spec::RayleighSpec {
        alpha: 0.6,
        beta: 2e-4,
    });
    // A standing pantograph at the fixed end, where every mode shape is
    // zero: the modes are free.
    spec.speed_kmh = 0.0;
    spec.pantographs[0].start_position = 0.0;
    spec.time_step = 2e-4;
    spec.duration = 1.0;
    spec.window.start = 0.0;
    let sys = System::from_spec(&spec).unwrap();
    let ratios = pancat_sim::catenary::damping::modal_damping_ratios(sys.modes());
    for mode in [0usize, 7, 19] {
        let w = sys.modes().omega()[mode];
        let zeta = 0.6 / (2.0 * w) + 2e-4 * w / 2.0;
        assert!((ratios[mode] - zeta).abs() <= 1e-15 * zeta);
        let z0 = 1e-3;
        let mut y = vec![0.0; sys.state_len()];
        y[mode] = z0;
        let mut rk4 = pancat_sim::integrator::Rk4::new(&sys);
        let mut stops = vec![Default::default()];
        for k in 0..sys.steps() {
            rk4.step(
                &sys,
                k as f64 * sys.time_step(),
                sys.time_step(),
                &mut y,
                &mut stops,
            );
        }
        let t = sys.steps() as f64 * sys.time_step();
        let exact = oscillators::free_decay(z0, w, zeta, t);
        assert!(
            (y[mode] - exact).abs() < 1e-6 * z0,
            "mode {}: {} vs {exact} (ζ = {zeta})",
            mode + 1,
            y[mode]
        );
        // The other modes stay at rest (no coupling).
        assert!((0..sys.n_modes()).all(|i| i == mode || y[i] == 0.0));
    }
}

/// A catenary with every element: droppers with mass and clamps, towers,
/// steady arms with mass, point masses on both wires, 4 unequal spans.
fn everything(m: usize) -> Catenary {
    catenary(everything_json(m))
}

/// [`everything`] as JSON.
fn everything_json(m: usize) -> serde_json::Value {
    serde_json::json!({
        "length": 210.0,
        "messenger": {"tension": 16000.0, "density": 1.08, "bending_stiffness": 131.7},
        "contact_wire": {"tension": 22000.0, "density": 1.35, "bending_stiffness": 195.0},
        "layout": {"spans": 4, "droppers_per_span": 5, "dropper_stiffness": 2e5,
                   "tower_stiffness": 5e5, "dropper_mass": 0.4,
                   "clamp_masses": {"messenger": 0.195, "contact_wire": 0.165},
                   "steady_arm": {"stiffness": 1e5, "mass": 1.0}},
        "point_masses": [{"position": 61.0, "mass": 3.0, "wire": "contact_wire"},
                         {"position": 131.0, "mass": 2.0, "wire": "messenger"}],
        "sine_terms": m,
        "modes": "all",
        "damping_ratio": 0.0,
        "sag": 0.05
    })
}

#[test]
fn generalised_modes_are_mass_normalised_and_the_sag_is_the_static_solution() {
    let m = 60;
    let cat = everything(m);
    // 20 droppers with 0.2 kg + clamp on each wire, 3 steady arms, 2 masses.
    assert_eq!(cat.point_masses().len(), 42);
    assert_eq!(cat.steady_arms().len(), 3);
    let modes = Modes::compute(&cat).unwrap();
    let (k, mass) = energy_matrices(&cat);
    let MassMatrix::Full(mass) = mass else {
        panic!("point masses make the mass matrix full")
    };
    let g = modes.amplitudes();
    let gmg = g.transpose() * &mass * g;
    let gkg = g.transpose() * &k * g;
    for i in 0..2 * m {
        for j in 0..2 * m {
            let one = if i == j { 1.0 } else { 0.0 };
            assert!(
                (gmg[(i, j)] - one).abs() < 1e-10,
                "ΓᵀMΓ[{i},{j}] = {}",
                gmg[(i, j)]
            );
            let w2 = if i == j {
                modes.omega()[i].powi(2)
            } else {
                0.0
            };
            assert!(
                (gkg[(i, j)] - w2).abs() < 1e-9 * modes.omega()[2 * m - 1].powi(2),
                "ΓᵀKΓ[{i},{j}]"
            );
        }
    }
    // Static: K y = −g (∫ρ s dx + Σ m_p s(x_p)) solved directly, all modes kept.
    let gload = modes.sag_load();
    let mut f = DVector::<f64>::zeros(2 * m);
    for (w, rho) in [(0, 1.08), (1, 1.35)] {
        for t in (1..=m).step_by(2) {
            f[w * m + t - 1] -= gload * rho * 2.0 * 210.0 / (t as f64 * PI);
        }
    }
    let s = |x: f64| (1..=m).map(move |t| (t as f64 * PI * x / 210.0).sin());
    for p in cat.point_masses() {
        let off = if p.wire == pancat_sim::spec::WireName::Messenger {
            0
        } else {
            m
        };
        for (t, v) in s(p.position).enumerate() {
            f[off + t] -= gload * p.mass * v;
        }
    }
    for a in cat.steady_arms() {
        for (t, v) in s(a.position).enumerate() {
            f[m + t] -= gload * a.mass * v;
        }
    }
    let y = k.cholesky().unwrap().solve(&f);
    for x in [13.0, 52.5, 99.0, 140.0, 201.0] {
        let direct: f64 = s(x).enumerate().map(|(t, v)| y[m + t] * v).sum();
        let modal = modes.contact_wire_displacement(modes.sag_displacement(), x);
        assert!(
            (direct - modal).abs() < 1e-9 * 0.05,
            "x = {x}: {direct} vs {modal}"
        );
    }
    // The sag is met where it is measured.
    let mid = cat.midspan();
    assert!((modes.contact_wire_displacement(modes.sag_displacement(), mid) + 0.05).abs() < 1e-12);
}

#[test]
fn masses_lower_the_frequencies_and_leave_stiffness_alone() {
    let with = Modes::compute(&everything(40)).unwrap();
    // The same catenary without any point mass (explicit, dropper or
    // clamp) and with massless steady arms.
    let mut v = everything_json(40);
    let layout = v["layout"].as_object_mut().unwrap();
    layout.remove("dropper_mass");
    layout.remove("clamp_masses");
    v["layout"]["steady_arm"]["mass"] = serde_json::json!(0.0);
    v.as_object_mut().unwrap().remove("point_masses");
    let bare = catenary(v);
    assert!(bare.point_masses().is_empty());
    assert!(bare.steady_arms().iter().all(|a| a.mass == 0.0));
    assert_eq!(
        bare.steady_arms().len(),
        with.catenary().steady_arms().len()
    );
    let without = Modes::compute(&bare).unwrap();
    for (a, b) in with.all_omega().iter().zip(without.all_omega()).take(20) {
        assert!(a < b, "{a} vs {b}");
    }
    for x in [20.0, 77.0, 160.0] {
        let (a, b) = (with.static_stiffness(x), without.static_stiffness(x));
        assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    }
}
