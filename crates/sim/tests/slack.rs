//! Slack droppers (tension only) on the pre-sagged modern catenary: a
//! dropper at the pantograph visibly slackens, the switch gives back the
//! linear catenary to the bit, and the window of candidate droppers holds
//! every dropper that slackens.

use crate::common;

use pancat_sim::integrator::Rk4;
use pancat_sim::spec::SlackDroppersSpec;
use pancat_sim::{simulate, RunOptions, System, SystemSpec};

fn modern(slack: Option<SlackDroppersSpec>) -> SystemSpec {
    let mut s = common::system("modern-high-speed");
    s.catenary.sine_terms = 200;
    s.catenary.slack_droppers = slack;
    s.duration = 3.0;
    s.statistics = None;
    s
}

fn on(within: f64) -> Option<SlackDroppersSpec> {
    Some(SlackDroppersSpec {
        within,
        enabled: true,
    })
}

/// The tension of every dropper at every step, T₀ + k ψ·z (the linear
/// spring's; the dropper carries max(T, 0) when it may slacken), and the
/// contact forces.
fn tensions(spec: &SystemSpec) -> (Vec<Vec<f64>>, Vec<f64>) {
    let sys = System::from_spec(spec).unwrap();
    let t0 = sys.modes().dropper_tension().unwrap();
    let cat = sys.modes().catenary();
    let psi: Vec<Vec<f64>> = cat
        .droppers()
        .iter()
        .map(|d| sys.modes().dropper_shapes(d.position))
        .collect();
    let mut rk4 = Rk4::new(&sys);
    let mut y = sys.initial_state();
    let mut stops = vec![Default::default()];
    let (mut out, mut forces) = (Vec::new(), Vec::new());
    for k in 0..sys.steps() {
        let t = k as f64 * sys.time_step();
        let c = rk4.begin(&sys, t, &y, &stops)[0];
        forces.push(c.map_or(0.0, |(_, f)| f.max(0.0)));
        rk4.complete(&sys, t, sys.time_step(), &mut y, &mut stops);
        let z = &y[..sys.n_modes()];
        out.push(
            (0..cat.droppers().len())
                .map(|d| {
                    let w: f64 = psi[d].iter().zip(z).map(|(a, b)| a * b).sum();
                    t0[d] + cat.droppers()[d].stiffness * w
                })
                .collect(),
        );
    }
    (out, forces)
}

#[test]
fn a_dropper_at_the_pantograph_slackens_and_carries_no_force_meanwhile() {
    let (linear, f_linear) = tensions(&modern(None));
    let (slack, f_slack) = tensions(&modern(on(20.0)));
    // Static tensions: the droppers carry the contact wire's weight.
    let sys = System::from_spec(&modern(on(20.0))).unwrap();
    let t0 = sys.modes().dropper_tension().unwrap();
    assert!(t0.iter().all(|t| *t > 0.0));
    // Some dropper's linear spring would push (negative tension) in the
    // linear catenary, and goes slack in the other.
    let slackening: Vec<usize> = (0..t0.len())
        .filter(|&d| slack.iter().any(|row| row[d] < 0.0))
        .collect();
    assert!(!slackening.is_empty(), "no dropper slackens");
    assert!((0..t0.len()).any(|d| linear.iter().any(|row| row[d] < 0.0)));
    // The force carried, max(T, 0), is 0 over an interval of several steps
    // and never negative (it is a tension).
    let d = slackening[0];
    let carried: Vec<f64> = slack.iter().map(|row| row[d].max(0.0)).collect();
    let longest = carried
        .split(|f| *f > 0.0)
        .map(|run| run.len())
        .max()
        .unwrap();
    assert!(longest >= 3, "dropper {d} slack for only {longest} steps");
    assert!(carried.iter().all(|f| *f >= 0.0));
    // Slackening changes the contact force.
    let diff = f_linear
        .iter()
        .zip(&f_slack)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1.0, "contact forces differ by at most {diff} N");
}

#[test]
fn the_switch_gives_the_linear_catenary_to_the_bit() {
    let opts = RunOptions {
        history_every: Some(1),
        ..Default::default()
    };
    let linear = simulate(&System::from_spec(&modern(None)).unwrap(), &opts).unwrap();
    let off = modern(Some(SlackDroppersSpec {
        within: 20.0,
        enabled: false,
    }));
    let off = simulate(&System::from_spec(&off).unwrap(), &opts).unwrap();
    let bits = |r: &pancat_sim::RunReport| {
        r.history
            .as_ref()
            .unwrap()
            .samples
            .iter()
            .flat_map(|s| [s.y_cat.to_bits(), s.f_contact.to_bits(), s.y_head.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&linear), bits(&off));
    let on = simulate(&System::from_spec(&modern(on(20.0))).unwrap(), &opts).unwrap();
    assert_ne!(bits(&linear), bits(&on));
}

/// The rule that bounds the cost: droppers farther than `within` from the
/// pantograph stay linear. Against a window over the whole catenary, the
/// contact force differs by 0.2 N at 20 m, 0.045 N at 30 m and 0.0016 N at
/// 60 m (about a span each side) on this catenary at 275 km/h: droppers
/// away from the pantograph slacken a little too, as the waves reach them.
#[test]
fn the_window_holds_every_dropper_that_slackens() {
    let (_, all) = tensions(&modern(on(600.0)));
    let diffs: Vec<f64> = [20.0, 30.0, 60.0]
        .iter()
        .map(|&w| {
            let (_, near) = tensions(&modern(on(w)));
            near.iter()
                .zip(&all)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(diffs[0] > diffs[1] && diffs[1] > diffs[2], "{diffs:?}");
    assert!(diffs[2] < 0.01, "{diffs:?} N");
}
