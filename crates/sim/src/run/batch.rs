//! Runs of several systems at once ([`simulate_batch`]): the candidates of
//! a search, which share a catenary, a speed and a time step and differ in
//! their pantographs. Four runs step together, one per lane of the
//! vector instructions (`integrator/lean/lanes.rs`), where one run's step
//! is a chain of dependent operations and a fixed cost beside its pass
//! over the modes. Each run's numbers take the same operations in the
//! same order as alone, so every report is the one [`simulate`] gives, to
//! the bit (the test `batched_runs_match_single_runs`). A run that ends
//! early (it diverges, its state turns non-finite) ends as alone; the
//! others go on alone from there.

use super::driver::Run;
use super::{simulate, RunOptions, RunReport, RunStatus};
use crate::error::SimError;
use crate::lanes::{Lanes, Real, WIDTH};
use crate::metrics::LaneMonitors;
use crate::pantograph::dynamics::TwoMassLaw;
use crate::system::System;

type F = crate::arith::Fused;

thread_local! {
    static IN_LANES: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// How many groups of four runs this thread has taken in lanes (for
/// the tests, which check that a batch took its runs in lanes).
#[doc(hidden)]
pub fn groups_in_lanes() -> usize {
    IN_LANES.with(|n| n.get())
}

/// Runs every system of `systems` with the options `opts`: the same
/// reports as [`simulate`] of each, in order. Taken four at a time
/// in lanes where they can be and gain by it (on x86-64 with AVX2 and
/// FMA): one plain two-mass pantograph each (all passive, or all active
/// without an actuator lag), with the same start,
/// on the same catenary modes (systems built with [`System::with_modes`]
/// from one [`crate::Modes`]), at most 512 of them, at the same speed,
/// time step and duration, and nothing recorded but the metrics and the
/// statistics; one by one otherwise.
pub fn simulate_batch(systems: &[&System], opts: &RunOptions) -> Vec<Result<RunReport, SimError>> {
    let mut out = Vec::with_capacity(systems.len());
    let mut chunks = systems.chunks_exact(WIDTH);
    for chunk in &mut chunks {
        let group: [&System; WIDTH] = std::array::from_fn(|c| chunk[c]);
        match in_lanes(group, opts) {
            Some(reports) => {
                IN_LANES.with(|n| n.set(n.get() + 1));
                out.extend(reports.map(Ok));
            }
            None => out.extend(group.iter().map(|s| simulate(s, opts))),
        }
    }
    out.extend(chunks.remainder().iter().map(|s| simulate(s, opts)));
    out
}

/// The runs of `systems` in lanes, or `None` where they cannot be.
fn in_lanes(systems: [&System; WIDTH], opts: &RunOptions) -> Option<[RunReport; WIDTH]> {
    let first = systems[0];
    let alike = systems.iter().all(|s| {
        s.steps == first.steps
            && s.time_step == first.time_step
            && s.speed == first.speed
            && s.pantographs.len() == 1
            && s.pantographs[0].start_position == first.pantographs[0].start_position
    });
    let recorded = opts.history_every.is_some() || !opts.snapshot_times.is_empty();
    if !alike || recorded || !crate::arith::has_fma() || first.steps < 3 {
        return None;
    }
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: the processor has what `in_lanes_fused` is compiled for.
        unsafe { in_lanes_fused(systems, opts) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    None
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn in_lanes_fused(
    systems: [&System; WIDTH],
    opts: &RunOptions,
) -> Option<[RunReport; WIDTH]> {
    let (runs, law) = first_step(systems, opts)?;
    // SAFETY: this function runs with AVX2 and FMA.
    Some(unsafe { the_rest(runs, law, systems, opts) })
}

/// The runs of `systems`, if they can go in lanes, after their first
/// step (taken alone: it sums over the modes from the state), and their
/// pantographs' coefficients lane by lane.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn first_step(
    systems: [&System; WIDTH],
    opts: &RunOptions,
) -> Option<([Run; WIDTH], TwoMassLaw<Lanes>)> {
    let mut runs = Vec::with_capacity(WIDTH);
    for sys in systems {
        runs.push(Run::new(sys, opts, 1, true).ok()?);
    }
    let mut runs: [Run; WIDTH] = runs.try_into().ok()?;
    let lean = runs[0].take_lean()?;
    let fits = (0..WIDTH).all(|c| {
        let own = if c == 0 {
            Some(&lean)
        } else {
            runs[c].lean.as_ref()
        };
        own.is_some_and(|l| l.same_path(&lean) && l.lanes_fit(systems[c], runs[c].state_len()))
    });
    runs[0].put_lean(lean);
    let laws = std::array::from_fn(|c| systems[c].pantographs[0].two_mass_law());
    let law = TwoMassLaw::gather(&laws).filter(|_| fits)?;
    for c in 0..WIDTH {
        runs[c].lean_steps_to::<F>(systems[c], 0, 1, 1, 5);
    }
    Some((runs, law))
}

/// The runs after [`first_step`]: in lanes while they all go on, then
/// alone, and their reports.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn the_rest(
    mut runs: [Run; WIDTH],
    law: TwoMassLaw<Lanes>,
    systems: [&System; WIDTH],
    opts: &RunOptions,
) -> [RunReport; WIDTH] {
    let mut from = 1;
    if runs.iter().all(|r| r.status == RunStatus::Completed) {
        // SAFETY: this function runs with AVX2 and FMA.
        from = unsafe { lanes_from_one(&mut runs, systems, law) };
    }
    let mut c = 0;
    runs.map(|mut run| {
        let sys = systems[c];
        c += 1;
        run.lean_steps::<F>(sys, from, 1, 5);
        run.finish::<F>(sys, opts, &mut [], 1, 5)
    })
}

/// Steps 1 to the last but one of the runs in lanes, until one of them
/// ends or their state turns non-finite; the runs' own states at the
/// step where they go on alone, which is returned.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn lanes_from_one(
    runs: &mut [Run; WIDTH],
    systems: [&System; WIDTH],
    law: TwoMassLaw<Lanes>,
) -> usize {
    use super::checks::{checks_after, within_limits};
    let first = systems[0];
    let steps = first.steps;
    let Some(lean) = runs[0].take_lean() else {
        return 1;
    };
    let parts = runs.each_mut().map(|r| {
        let (y, st, stop) = r.lane_parts();
        (&*y, &*st, *stop)
    });
    let mut batch = lean.gather(parts, law);
    // The statistics' samples, run by run.
    let recording = runs.iter().any(Run::records);
    // The monitors in lanes too, where their windows agree.
    let mut monitors = LaneMonitors::gather(runs.each_ref().map(Run::monitor));
    let mut k = 1;
    // Where the runs go on alone, and whether step k − 1's checks are left to them.
    let mut checks_left = false;
    while k < steps - 1 {
        let begun = lean.begin_lanes(&batch, first, k);
        if let Some((y, f)) = begun.contact {
            if !(0..WIDTH).all(|c| within_limits(y.0[c], f.0[c])) {
                // The runs take this step alone, and one ends there.
                break;
            }
        }
        match (&mut monitors, begun.contact) {
            (Some(monitors), Some((y, f))) => {
                // (The actuator force as `Pantograph::actuator_force`
                // gives it: the lanes take no actuator lag.)
                let t = k as f64 * first.time_step;
                let at = (t, first.position(0, t));
                let uplift = y - Lanes::splat(begun.rest);
                if monitors.observe(at, uplift, f, batch.actuator()) {
                    for (c, run) in runs.iter_mut().enumerate() {
                        run.monitor_mut().track_separation(t, f.0[c]);
                    }
                }
                if recording {
                    for (c, run) in runs.iter_mut().enumerate() {
                        run.record_sample(t, at.1, f.0[c]);
                    }
                }
            }
            (Some(_), None) => {}
            (None, _) => {
                for c in 0..WIDTH {
                    let contact = begun.contact.map(|(y, f)| (y.0[c], f.0[c]));
                    let pant = batch.pant_lane(c);
                    runs[c].observe_lane(systems[c], k, contact, begun.rest, &pant);
                }
            }
        }
        if recording {
            // (Every step, on the catenary or not, as `Run::lean_observe`.)
            let t = k as f64 * first.time_step;
            for (c, run) in runs.iter_mut().enumerate() {
                run.record_supports(t, |i| batch.modal(i, c));
            }
        }
        // SAFETY: this function runs with AVX2 and FMA.
        unsafe { lean.complete_lanes(&mut batch, systems, k, &begun) };
        let (checked, flushed) = checks_after(k, steps);
        if checked && !batch.all_finite() {
            // The runs check the step's end alone; one ends there.
            checks_left = true;
            k += 1;
            break;
        }
        if flushed {
            batch.flush_decayed();
        }
        k += 1;
    }
    if let Some(monitors) = &monitors {
        monitors.scatter(runs.each_mut().map(Run::monitor_mut));
    }
    lean.scatter(&batch, runs.each_mut().map(|r| r.lane_parts()));
    runs[0].put_lean(lean);
    for (c, run) in runs.iter_mut().enumerate() {
        run.resume_at(k);
        if checks_left {
            run.end_step(systems[c], k - 1);
        }
    }
    k
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// The baseline's runs with `poison` applied to run `c`'s state after
    /// the first step, in lanes and alone: the same reports.
    fn poisoned(start: f64, poison: impl Fn(usize, &mut [f64])) -> Vec<RunStatus> {
        if !crate::arith::has_fma() {
            return Vec::new();
        }
        let mut spec = crate::reference::system("baseline").unwrap();
        spec.speed_kmh = 185.0;
        spec.pantographs[0].start_position = start;
        let modes = System::from_spec(&spec).unwrap().modes().clone();
        let systems: Vec<System> = (0..WIDTH)
            .map(|i| {
                let mut s = spec.clone();
                s.pantographs[0].uplift_force = 80.0 + i as f64;
                System::with_modes(&s, modes.clone()).unwrap()
            })
            .collect();
        let group: [&System; WIDTH] = std::array::from_fn(|c| &systems[c]);
        let opts = RunOptions::default();
        // SAFETY: the processor has AVX2 and FMA.
        let (mut runs, law) = unsafe { first_step(group, &opts) }.unwrap();
        for (c, run) in runs.iter_mut().enumerate() {
            poison(c, run.lane_parts().0);
        }
        // SAFETY: as above.
        let together = unsafe { the_rest(runs, law, group, &opts) };
        let mut statuses = Vec::new();
        for (c, sys) in group.iter().enumerate() {
            let mut run = Run::new(sys, &opts, 1, true).unwrap();
            // SAFETY: as above (the fused steps, as a batch's).
            let alone = unsafe {
                alone(&mut run, sys, |y| poison(c, y));
                finish_fused(run, sys, &opts)
            };
            assert_eq!(
                format!("{alone:?}"),
                format!("{:?}", together[c]),
                "run {c}"
            );
            statuses.push(alone.status);
        }
        statuses
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn alone(run: &mut Run, sys: &System, poison: impl Fn(&mut [f64])) {
        run.lean_steps_to::<F>(sys, 0, 1, 1, 5);
        poison(run.lane_parts().0);
        run.lean_steps::<F>(sys, 1, 1, 5);
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn finish_fused(run: Run, sys: &System, opts: &RunOptions) -> RunReport {
        run.finish::<F>(sys, opts, &mut [], 1, 5)
    }

    /// A run whose wire height passes the divergence limit at a step's
    /// start ends there as alone; the others go on.
    #[test]
    fn a_run_diverging_in_lanes_ends_as_alone() {
        let statuses = poisoned(0.0, |c, y| {
            if c == 2 {
                y[0] = 1e200;
            }
        });
        for (c, s) in statuses.iter().enumerate() {
            assert_eq!(
                matches!(s, RunStatus::NonFinite { .. }),
                c == 2,
                "run {c}: {s:?}"
            );
        }
    }

    /// A run whose pantograph's state turns non-finite off the catenary
    /// (seen at a check of the whole state) ends as alone; the others go on.
    #[test]
    fn a_run_turning_non_finite_in_lanes_ends_as_alone() {
        let statuses = poisoned(-20.0, |c, y| {
            if c == 1 {
                let n = y.len();
                y[n - 4] = f64::NAN;
            }
        });
        for (c, s) in statuses.iter().enumerate() {
            assert_eq!(
                matches!(s, RunStatus::NonFinite { .. }),
                c == 1,
                "run {c}: {s:?}"
            );
        }
    }
}
