//! LQR design of a pantograph of more than two masses: the three-mass
//! chain of `studies/systems/three-mass.json`, its six full-state gains
//! (nothing in the design counts masses: the size and the names come from
//! the chain), the closed loop, and the gains in the time simulation.

use pancat_lqr::design::{run_design, DesignSpec};
use pancat_sim::{simulate, Pantograph, RunOptions, RunStatus, System, SystemSpec};
use serde_json::json;

fn system() -> serde_json::Value {
    pancat_sim::reference::system_json("three-mass").unwrap()
}

#[test]
fn three_mass_design_has_six_gains_that_stabilise_and_run() {
    let sys = system();
    let pantograph = sys["pantographs"][0].clone();
    let q = json!([0.0, 59.17, 0.0, 51.02, 0.0, 51.02]);
    for k_ave in [5450.0, 20000.0] {
        let spec: DesignSpec = serde_json::from_value(
            json!({"pantograph": pantograph, "k_ave": k_ave, "q": q, "r": 1e-5}),
        )
        .unwrap();
        let r = run_design(&spec, None).unwrap();
        assert_eq!(r.states, ["y_1", "v_1", "y_2", "v_2", "y_3", "v_3"]);
        assert_eq!(r.full_state.gains.len(), 6);
        assert!(r.full_state.relative_residual < 1e-12, "{k_ave}");
        assert!(
            r.full_state.closed_loop_poles.iter().all(|p| p[0] < 0.0),
            "{k_ave}: {:?}",
            r.full_state.closed_loop_poles
        );
        // The velocity weights give the actuator damping on the masses.
        assert!(r.full_state.gains[5] > 0.0, "{:?}", r.full_state.gains);
        // Written back as the chain's feedback, the gains run.
        let p = Pantograph::from_spec(&serde_json::from_value(pantograph.clone()).unwrap(), "")
            .unwrap();
        let mut v = sys.clone();
        v["pantographs"][0]["feedback"] = p.feedback_json(&r.full_state.gains);
        let spec: SystemSpec = serde_json::from_value(v).unwrap();
        let rep = simulate(&System::from_spec(&spec).unwrap(), &RunOptions::default()).unwrap();
        assert_eq!(rep.status, RunStatus::Completed);
        assert!(rep.pantographs[0].delta_f.is_finite());
    }
}

/// At k_ave → 0 this pantograph hangs on its 0.1 N/m ground spring alone:
/// a slow real mode that a velocity-only Q does not move far. It is stable,
/// so the design has a stabilising solution (the Riccati solver of issue 18
/// judges the margin relative to each pole; the earlier solver refused it
/// as "not below the margin"): the slowest closed-loop pole is real and
/// slow, and the solution's residual is at rounding level.
#[test]
fn three_mass_at_k_ave_zero_keeps_a_slow_stable_mode() {
    let spec: DesignSpec = serde_json::from_value(json!({
        "pantograph": system()["pantographs"][0], "k_ave": 0.0,
        "q": [0.0, 59.17, 0.0, 51.02, 0.0, 51.02], "r": 1e-5
    }))
    .unwrap();
    let r = run_design(&spec, None).unwrap();
    let fs = &r.full_state;
    assert!(fs.relative_residual <= 1e-10, "{}", fs.relative_residual);
    let slowest = fs
        .closed_loop_poles
        .iter()
        .max_by(|a, b| a[0].total_cmp(&b[0]))
        .unwrap();
    assert!(slowest[1] == 0.0, "slowest pole not real: {slowest:?}");
    assert!(
        slowest[0] < 0.0 && slowest[0] > -1e-3,
        "slowest pole {slowest:?}: expected a slow stable real mode"
    );
    assert!(fs.closed_loop_poles.iter().all(|p| p[0] < 0.0));
}

#[test]
fn gain_lists_of_the_wrong_length_name_the_field() {
    let spec: DesignSpec = serde_json::from_value(json!({
        "pantograph": system()["pantographs"][0], "k_ave": 0.0,
        "q": [0.0, 1.0, 0.0, 1.0], "r": 1e-5
    }))
    .unwrap();
    let e = run_design(&spec, None).unwrap_err().to_string();
    assert!(e.starts_with("q: needs 6 diagonal entries, got 4"), "{e}");
}
