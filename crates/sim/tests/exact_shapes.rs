//! Issue 15, acceptance 4: ΔF of the baseline at M = 100 and M = 400
//! equals an independent evaluation with the exact sine series to 1e-10
//! relative.
//!
//! The reference is textbook RK4 on [`System::derivatives`] (whole-vector
//! k1..k4, unfused arithmetic) with every mode shape evaluated at every
//! stage's position by summing its sine series term by term with the
//! library's `sin` (no recurrence, no table, nothing shared with the
//! integrator's [`pancat_sim::catenary::ContactBasis`]), and its own
//! driver loop feeding the library's metrics monitor over the same window.

use pancat_sim::metrics::ContactMonitor;
use pancat_sim::pantograph::Stop;
use pancat_sim::system::ContactShapes;
use pancat_sim::{simulate, RunOptions, System};

use crate::common;

/// φ_i(x) = Σ_m B_mi sin(mπx/L) for every kept mode, term by term.
fn exact_shapes(sys: &System, x: f64) -> Vec<f64> {
    let m_terms = sys.modes().catenary().sine_terms();
    let l = sys.modes().catenary().length();
    let s: Vec<f64> = (1..=m_terms)
        .map(|m| (m as f64 * std::f64::consts::PI * x / l).sin())
        .collect();
    (0..sys.n_modes())
        .map(|i| {
            (0..m_terms)
                .map(|m| sys.modes().amplitudes()[(m_terms + m, i)] * s[m])
                .sum()
        })
        .collect()
}

fn fill(sys: &System, shapes: &mut ContactShapes, t: f64) {
    let x = sys.position(0, t);
    if sys.under_catenary(x) {
        shapes.set(0, Some((&exact_shapes(sys, x), 0.0)));
    } else {
        shapes.set(0, None);
    }
}

/// ΔF of the reference run.
fn reference_delta_f(sys: &System) -> f64 {
    let n = sys.state_len();
    let dt = sys.time_step();
    let mut y = sys.initial_state();
    let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
    let mut stage = vec![0.0; n];
    let mut shapes: [ContactShapes; 3] = std::array::from_fn(|_| ContactShapes::new(sys));
    let mut c = vec![None; 1];
    let stops = [Stop::Free];
    let x0 = sys.pantographs()[0].start_position();
    let (entry, exit) = pancat_sim::system::time_under_catenary(
        x0,
        sys.speed(),
        sys.modes().catenary().length(),
        sys.duration(),
    );
    let mut monitor = ContactMonitor::new("reference", entry + sys.window().0, exit, false);
    for step in 0..=sys.steps() {
        let t = step as f64 * dt;
        fill(sys, &mut shapes[0], t);
        sys.derivatives(&y, &stops, &shapes[0], &mut k[0], &mut c);
        if let Some((y_cat, compression)) = c[0] {
            monitor.observe(t, sys.position(0, t), y_cat, compression, 0.0);
        }
        if step == sys.steps() {
            break;
        }
        fill(sys, &mut shapes[1], t + 0.5 * dt);
        fill(sys, &mut shapes[2], t + dt);
        let [k1, k2, k3, k4] = &mut k;
        let axpy = |out: &mut [f64], y: &[f64], a: f64, k: &[f64]| {
            for i in 0..out.len() {
                out[i] = y[i] + a * k[i];
            }
        };
        axpy(&mut stage, &y, 0.5 * dt, k1);
        sys.derivatives(&stage, &stops, &shapes[1], k2, &mut c);
        axpy(&mut stage, &y, 0.5 * dt, k2);
        sys.derivatives(&stage, &stops, &shapes[1], k3, &mut c);
        axpy(&mut stage, &y, dt, k3);
        sys.derivatives(&stage, &stops, &shapes[2], k4, &mut c);
        for i in 0..n {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }
    monitor.finish().delta_f
}

fn check(m: usize) {
    let mut spec = common::system("baseline");
    spec.catenary.sine_terms = m;
    let sys = System::from_spec(&spec).unwrap();
    assert!(sys.pantographs()[0].stops().is_none() && sys.slack().is_none());
    let ours = simulate(&sys, &RunOptions::default()).unwrap().pantographs[0].delta_f;
    let reference = reference_delta_f(&sys);
    let rel = (ours - reference).abs() / reference;
    eprintln!("M = {m}: ΔF {ours} N, exact-series reference {reference} N, relative {rel:e}");
    assert!(
        rel <= 1e-10,
        "M = {m}: ΔF {ours} against {reference} ({rel:e})"
    );
}

#[test]
fn delta_f_at_m_100_equals_the_exact_sine_series() {
    check(100);
}

#[test]
fn delta_f_at_m_400_equals_the_exact_sine_series() {
    check(400);
}
