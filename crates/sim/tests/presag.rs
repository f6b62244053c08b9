//! Pre-sag: the droppers are cut so that the contact wire hangs in the
//! target parabola under gravity; the pantograph meets the wire on that
//! static shape, and the metrics measure uplift from it.

use crate::common;

use pancat_sim::catenary::presag::target;
use pancat_sim::{simulate, Catenary, Modes, RunOptions, SimError, System, SystemSpec};

fn modern(m: usize) -> SystemSpec {
    let mut s = common::system("modern-high-speed");
    s.catenary.sine_terms = m;
    s
}

#[test]
fn the_static_contact_wire_meets_the_target_at_every_dropper() {
    let spec = modern(200);
    let cat = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
    let modes = Modes::compute(&cat).unwrap();
    assert_eq!(cat.droppers().len(), 90);
    for d in cat.droppers() {
        let want = target(&cat, 0.055, d.position);
        // The series itself meets the target at the droppers (a linear solve).
        let exact = modes.static_displacement(d.position, true);
        assert!(
            (exact - want).abs() < 1e-10,
            "x = {}: {exact} vs {want}",
            d.position
        );
        // The table the pantographs read interpolates linearly between
        // nodes h = 550/6400 m apart: error ≤ h²/8 · |y''|, with |y''| of
        // order 10⁻³ /m at a dropper's kink as M = 200 resolves it.
        let table = modes.static_profile(d.position);
        assert!(
            (table - want).abs() < 1e-5,
            "x = {}: {table} vs {want}",
            d.position
        );
    }
    // Midspan of span 5 (a dropper) is 55 mm down; the steady arms hold
    // the wire at 0.
    let mid = 4.5 * 55.0;
    assert!((modes.static_displacement(mid, true) + 0.055).abs() < 1e-10);
    assert!(modes.static_displacement(220.0, true).abs() < 1e-10);
    // The modal state starts at rest about the static shape.
    assert!(modes.sag_displacement().iter().all(|z| *z == 0.0));
}

#[test]
fn a_standing_pantograph_meets_the_wire_on_its_static_shape() {
    let mut spec = modern(200);
    spec.speed_kmh = 0.0;
    spec.duration = 0.2;
    spec.window.start = 0.0;
    spec.statistics = None;
    let x = 220.0 + 4.5; // the first dropper of span 5
    let p = &mut spec.pantographs[0];
    p.start_position = x;
    p.uplift_force = 1.0;
    let sys = System::from_spec(&spec).unwrap();
    let r = simulate(
        &sys,
        &RunOptions {
            history_every: Some(1),
            snapshot_times: vec![0.0],
            ..Default::default()
        },
    )
    .unwrap();
    let h = r.history.as_ref().unwrap();
    let want = sys.modes().static_profile(x);
    assert!((want - target(sys.modes().catenary(), 0.055, x)).abs() < 1e-5);
    // The pantograph starts on the wire's static height, pressing with its
    // 1 N: the wire stays on its static shape to within 1 N over the
    // catenary's stiffness (a few kN/m), and the uplift is measured from it.
    let k = sys.modes().static_stiffness(x);
    assert!(k > 1000.0 && k < 20000.0, "{k}");
    assert_eq!(h.samples[0].y_head, want);
    assert_eq!(h.samples[0].f_contact, 1.0);
    for s in &h.samples {
        assert!((s.y_cat - want).abs() < 2.0 / k, "{} vs {want}", s.y_cat);
        assert!(s.f_contact > 0.0);
    }
    // The wire shapes written out include the static shape.
    let snap = &r.snapshots[0];
    for (j, &xj) in snap.x.iter().enumerate().step_by(37) {
        assert_eq!(
            snap.contact_wire[j],
            sys.modes().static_displacement(xj, true)
        );
        assert_eq!(
            snap.messenger[j],
            sys.modes().static_displacement(xj, false)
        );
    }
    // The messenger sags far more (it carries both wires' weight).
    assert!(sys.modes().static_displacement(247.5, false) < -0.3);
    let up = r.pantographs[0].peak_uplift.displacement;
    assert!(up > 0.0 && up < 2.0 / k, "{up}");
}

fn refused(spec: &SystemSpec) -> SimError {
    Catenary::from_spec(&spec.catenary, "catenary")
        .and_then(|c| Modes::compute(&c))
        .expect_err("refused")
}

#[test]
fn bad_pre_sags_are_refused_naming_the_field() {
    // Deeper than the encumbrance.
    let mut s = modern(100);
    s.catenary.pre_sag.as_mut().unwrap().depth = 1.5;
    let e = refused(&s).to_string();
    assert!(
        e.starts_with("catenary.pre_sag.depth: must be less than the encumbrance (1.2 m), got 1.5"),
        "{e}"
    );
    // Deeper than tension-only droppers can hold: the contact wire's own
    // curvature would have to carry more than its weight, w L² / 8T =
    // 1.35·9.81·55² / (8·22000) = 0.23 m.
    let mut s = modern(100);
    s.catenary.pre_sag.as_mut().unwrap().depth = 0.4;
    let e = refused(&s).to_string();
    assert!(
        e.starts_with(
            "catenary.pre_sag.depth: not reachable with tension-only droppers: the dropper at"
        ),
        "{e}"
    );
    // A depth the droppers can hold is accepted.
    let mut s = modern(100);
    s.catenary.pre_sag.as_mut().unwrap().depth = 0.0;
    let r = Catenary::from_spec(&s.catenary, "catenary").and_then(|c| Modes::compute(&c));
    assert!(r.is_ok(), "{:?}", r.err());
    // Both sag and pre-sag.
    let mut s = modern(100);
    s.catenary.sag = 0.05;
    let e = refused(&s).to_string();
    assert!(e.starts_with("catenary.pre_sag: give either sag"), "{e}");
}
