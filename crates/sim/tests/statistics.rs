//! The filtered contact-force statistics (EN 50317 / EN 50318 style)
//! against an independent computation from the run's history: a textbook
//! 4th-order Butterworth low-pass (two bilinear-transform biquads),
//! SciPy's `sosfiltfilt` procedure written out (odd padding of 15 samples,
//! steady-state initial conditions, forward then backward), the window
//! and the population moments.

use crate::common;

use approx::assert_relative_eq;
use pancat_sim::statistics::{filter::LowPass, Limits};
use pancat_sim::{simulate, RunOptions, RunStatus, System, SystemSpec};
use serde_json::json;

/// One biquad of a Butterworth low-pass with quality `q`, `[b0, b1, b2, a1, a2]`
/// (bilinear transform with the cut-off pre-warped, as SciPy's `butter`).
fn biquad(fc: f64, fs: f64, q: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * fc / fs).tan();
    let norm = 1.0 / (1.0 + k / q + k * k);
    let b0 = k * k * norm;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) * norm,
        (1.0 - k / q + k * k) * norm,
    ]
}

/// The two sections of the 4th-order Butterworth low-pass.
fn butterworth4(fc: f64, fs: f64) -> [[f64; 5]; 2] {
    let q = |theta: f64| 1.0 / (2.0 * theta.cos());
    let pi = std::f64::consts::PI;
    [
        biquad(fc, fs, q(pi / 8.0)),
        biquad(fc, fs, q(3.0 * pi / 8.0)),
    ]
}

/// The cascade (transposed direct form II) from the steady state of a
/// constant input `x[0]`.
fn cascade(sections: &[[f64; 5]; 2], x: &[f64]) -> Vec<f64> {
    let mut state = [[0.0; 2]; 2];
    let mut u = x[0];
    for (s, z) in sections.iter().zip(&mut state) {
        let [b0, b1, b2, a1, a2] = *s;
        let g = (b0 + b1 + b2) / (1.0 + a1 + a2);
        let y = g * u;
        z[0] = y - b0 * u;
        z[1] = b2 * u - a2 * y;
        u = y;
    }
    x.iter()
        .map(|&v| {
            let mut u = v;
            for (s, z) in sections.iter().zip(&mut state) {
                let [b0, b1, b2, a1, a2] = *s;
                let y = b0 * u + z[0];
                z[0] = b1 * u - a1 * y + z[1];
                z[1] = b2 * u - a2 * y;
                u = y;
            }
            u
        })
        .collect()
}

/// Zero-phase filtering as SciPy's `sosfiltfilt` with `padtype="odd"`, `padlen=15`.
fn filtfilt(fc: f64, fs: f64, x: &[f64]) -> Vec<f64> {
    let sections = butterworth4(fc, fs);
    let pad = 15;
    let n = x.len();
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    let forward = cascade(&sections, &ext);
    let reversed: Vec<f64> = forward.iter().rev().copied().collect();
    let mut back = cascade(&sections, &reversed);
    back.reverse();
    back[pad..pad + n].to_vec()
}

/// Fm, σ (population), max, min, % of samples without contact, samples.
fn moments(filtered: &[f64], raw: &[f64]) -> (f64, f64, f64, f64, f64, usize) {
    let n = filtered.len() as f64;
    let mean = filtered.iter().sum::<f64>() / n;
    let std = (filtered.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = filtered.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = filtered.iter().copied().fold(f64::INFINITY, f64::min);
    let lost = 100.0 * raw.iter().filter(|&&f| f == 0.0).count() as f64 / n;
    (mean, std, max, min, lost, filtered.len())
}

fn with_statistics(spec: &mut SystemSpec, statistics: serde_json::Value) {
    spec.statistics = Some(serde_json::from_value(statistics).unwrap());
}

/// Runs `spec` with the history and the statistics and checks every
/// pantograph's statistics against the independent computation over the
/// samples that `inside(t, x)` selects.
fn check_against_history(spec: &SystemSpec, fc: f64, inside: impl Fn(usize, f64, f64) -> bool) {
    let sys = System::from_spec(spec).unwrap();
    let opts = RunOptions {
        history_every: Some(1),
        statistics: true,
        ..Default::default()
    };
    let r = simulate(&sys, &opts).unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    let h = r.history.as_ref().unwrap();
    for (p, m) in r.pantographs.iter().enumerate() {
        let samples: Vec<_> = h.of(p).collect();
        let raw: Vec<f64> = samples.iter().map(|s| s.f_contact).collect();
        let filtered = filtfilt(fc, 1.0 / spec.time_step, &raw);
        let (f_in, raw_in): (Vec<f64>, Vec<f64>) = samples
            .iter()
            .zip(&filtered)
            .filter(|(s, _)| inside(p, s.t, s.x))
            .map(|(s, f)| (*f, s.f_contact))
            .unzip();
        let (mean, std, max, min, lost, n) = moments(&f_in, &raw_in);
        let st = m.statistics.as_ref().expect("statistics asked for");
        let detail = m.statistics_detail.as_ref().unwrap();
        let eps = 1e-9;
        assert_eq!(detail.samples, n, "pantograph {p}");
        assert_relative_eq!(st.mean, mean, max_relative = eps);
        assert_relative_eq!(st.std, std, max_relative = eps);
        assert_relative_eq!(st.statistical_max, mean + 3.0 * std, max_relative = eps);
        assert_relative_eq!(st.statistical_min, mean - 3.0 * std, max_relative = eps);
        assert_relative_eq!(st.max, max, max_relative = eps);
        assert_relative_eq!(st.min, min, max_relative = eps);
        assert_relative_eq!(st.loss_of_contact_percent, lost, max_relative = eps);
        assert_eq!(st.lowpass_hz, fc);
        assert_eq!(detail.histogram.counts.iter().sum::<usize>(), n);
    }
}

#[test]
fn statistics_equal_an_independent_computation_in_a_time_window() {
    let mut spec = common::system("baseline");
    // No "statistics" object: the defaults (20 Hz, the system's window from 0.5 s).
    check_against_history(&spec, 20.0, |_, t, _| t >= 0.5 - 1e-9);
    with_statistics(
        &mut spec,
        json!({"lowpass_hz": 12.5, "window": {"time": {"start": 0.8, "end": 2.5}}}),
    );
    spec.speed_kmh = 185.0; // with losses of contact
    check_against_history(&spec, 12.5, |_, t, _| {
        (0.8 - 1e-9..=2.5 + 1e-9).contains(&t)
    });
}

#[test]
fn statistics_equal_an_independent_computation_in_positions_and_spans() {
    // Two pantographs, the second starting behind the catenary; losses of contact.
    let mut spec = common::system("baseline-two-pantographs");
    spec.speed_kmh = 180.0;
    let s0: Vec<f64> = spec.pantographs.iter().map(|p| p.start_position).collect();
    let v = spec.speed_kmh / 3.6;
    // The window by positions is a window in time for each pantograph.
    let by_position = |a: f64, b: f64| {
        let s0 = s0.clone();
        move |p: usize, t: f64, _x: f64| {
            let (ta, tb) = ((a - s0[p]) / v, (b - s0[p]) / v);
            t >= ta.max(0.0) - 1e-9 && t <= tb.min(6.0) + 1e-9
        }
    };
    with_statistics(
        &mut spec,
        json!({"window": {"positions": {"from": 30.0, "to": 110.0}}}),
    );
    check_against_history(&spec, 20.0, by_position(30.0, 110.0));
    // Spans 2 and 3 of 6: from the first tower to the third, L/6 to L/2
    // (the second pantograph is still in span 3 when the run ends at 6 s).
    let l = spec.catenary.length;
    with_statistics(
        &mut spec,
        json!({"window": {"spans": {"from": 2, "to": 3}}}),
    );
    check_against_history(&spec, 20.0, by_position(l / 6.0, l / 2.0));
}

#[test]
fn the_filter_passes_5_hz_with_zero_phase_and_stops_80_hz() {
    let fs = 1000.0;
    let filter = LowPass::new(20.0, 1.0 / fs);
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    // Amplitude and phase of the filtered sine by least squares over the
    // middle half (away from the ends' transients).
    let fit = |f: f64| -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * f;
        let x: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
        let y = filter.filtfilt(&x).unwrap();
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in n / 4..3 * n / 4 {
            let (s, c) = (w * t[k]).sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += y[k] * s;
            yc += y[k] * c;
        }
        let det = ss * cc - sc * sc;
        let a = (ys * cc - yc * sc) / det; // in phase
        let b = (yc * ss - ys * sc) / det; // in quadrature
        ((a * a + b * b).sqrt(), b.atan2(a))
    };
    let (gain5, phase5) = fit(5.0);
    assert!((gain5 - 1.0).abs() < 1e-3, "gain at 5 Hz {gain5}");
    assert!(phase5.abs() < 1e-6, "phase at 5 Hz {phase5} rad");
    let (gain80, _) = fit(80.0);
    assert!(gain80 < 1e-3, "gain at 80 Hz {gain80}");
    // Forward–backward squares the digital 4th-order Butterworth response,
    // |H|² = 1/(1 + (tan(πf/fs) / tan(πfc/fs))^8) (bilinear transform, pre-warped).
    let squared = |f: f64| {
        let r = (std::f64::consts::PI * f / fs).tan() / (std::f64::consts::PI * 20.0 / fs).tan();
        1.0 / (1.0 + r.powi(8))
    };
    assert_relative_eq!(gain5, squared(5.0), max_relative = 1e-6);
    assert_relative_eq!(gain80, squared(80.0), max_relative = 1e-3);
}

#[test]
fn the_designed_sections_match_the_textbook_butterworth() {
    // Same transfer function: compare the cascades' responses to an impulse
    // train (the factorisation into sections may differ).
    let (fc, fs) = (20.0, 1000.0);
    let x: Vec<f64> = (0..600).map(|k| ((k * 7919) % 101) as f64 - 50.0).collect();
    let ours = LowPass::new(fc, 1.0 / fs).filtfilt(&x).unwrap();
    let reference = filtfilt(fc, fs, &x);
    for (a, b) in ours.iter().zip(&reference) {
        assert!((a - b).abs() <= 1e-9 * 50.0, "{a} vs {b}");
    }
}

#[test]
fn support_uplift_is_the_wire_displacement_at_the_towers() {
    let mut spec = common::system("baseline");
    spec.speed_kmh = 170.0;
    spec.statistics = Some(Default::default());
    let sys = System::from_spec(&spec).unwrap();
    // Wire shapes at every step, on a grid that holds the towers (L/3, 2L/3).
    let times: Vec<f64> = (0..=3000).map(|k| k as f64 * 1e-3).collect();
    let opts = RunOptions {
        statistics: true,
        snapshot_times: times,
        snapshot_points: 300,
        ..Default::default()
    };
    let r = simulate(&sys, &opts).unwrap();
    let st = r.pantographs[0].statistics.as_ref().unwrap();
    let detail = r.pantographs[0].statistics_detail.as_ref().unwrap();
    // At 170 km/h for 3 s the pantograph reaches 141.7 m: the window from
    // 0.5 s (23.6 m) passes both towers (65.53 and 131.07 m), grid points
    // 100 and 200.
    assert_eq!(detail.supports.len(), 2);
    let l = spec.catenary.length;
    for (tower, (j, at)) in detail
        .supports
        .iter()
        .zip([(100, l / 3.0), (200, 2.0 * l / 3.0)])
    {
        assert_relative_eq!(tower.position, at, max_relative = 1e-12);
        let (mut best, mut when) = (f64::NEG_INFINITY, 0.0);
        for s in r.snapshots.iter().filter(|s| s.time >= 0.5 - 1e-9) {
            assert_relative_eq!(s.x[j], at, max_relative = 1e-12);
            if s.contact_wire[j] > best {
                (best, when) = (s.contact_wire[j], s.time);
            }
        }
        assert_relative_eq!(tower.uplift, best, max_relative = 1e-9);
        assert_relative_eq!(tower.time, when, epsilon = 1e-12);
        assert!(tower.uplift > 0.0);
    }
    let largest = detail
        .supports
        .iter()
        .map(|s| s.uplift)
        .fold(f64::MIN, f64::max);
    assert_eq!(st.support_uplift_max, Some(largest));
}

#[test]
fn statistics_cost_nothing_when_not_asked_for() {
    let spec = common::system("baseline");
    let sys = System::from_spec(&spec).unwrap();
    let plain = simulate(&sys, &RunOptions::default()).unwrap();
    assert!(plain.pantographs[0].statistics.is_none());
    let with = simulate(
        &sys,
        &RunOptions {
            statistics: true,
            ..Default::default()
        },
    )
    .unwrap();
    let mut m = with.pantographs[0].clone();
    assert!(m.statistics.is_some());
    (m.statistics, m.statistics_detail) = (None, None);
    assert_eq!(m, plain.pantographs[0]);
}

fn refused(statistics: serde_json::Value, speed: f64) -> String {
    let mut spec = common::system("baseline");
    spec.speed_kmh = speed;
    let text = serde_json::to_string(&spec).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["statistics"] = statistics;
    match SystemSpec::from_json(&v.to_string()) {
        Err(e) => e.to_string(),
        Ok(s) => System::from_spec(&s).map(|_| ()).unwrap_err().to_string(),
    }
}

#[test]
fn bad_statistics_settings_are_refused_with_the_field_named() {
    let cases = [
        (
            json!({"lowpass_hz": 500.0}),
            170.0,
            "statistics.lowpass_hz: must be > 0 and below the Nyquist frequency",
        ),
        (json!({"lowpass_hz": -1.0}), 170.0, "statistics.lowpass_hz"),
        (
            json!({"histogram_bin": 0.0}),
            170.0,
            "statistics.histogram_bin: must be > 0 N",
        ),
        (
            json!({"window": {"spans": {"from": 2, "to": 4}}}),
            170.0,
            "statistics.window.spans.to: must be from `from` (2) to 3",
        ),
        (
            json!({"window": {"spans": {"from": 0, "to": 1}}}),
            170.0,
            "statistics.window.spans.from",
        ),
        (
            json!({"window": {"positions": {"from": 100.0, "to": 50.0}}}),
            170.0,
            "statistics.window.positions.to",
        ),
        (
            json!({"window": {"positions": {"from": 150.0, "to": 190.0}}}),
            170.0,
            "statistics.window.positions: the statistics window of pantographs[0]",
        ),
        (
            json!({"window": {"positions": {"from": 10.0, "to": 50.0}}}),
            0.0,
            "needs a moving pantograph",
        ),
        (
            json!({"window": {"time": {"start": 1.0, "end": 0.5}}}),
            170.0,
            "statistics.window.time.end",
        ),
        (
            json!({"window": {"weeks": 2}}),
            170.0,
            "unknown variant `weeks`",
        ),
        (json!({"cutoff": 20}), 170.0, "unknown field `cutoff`"),
    ];
    for (st, speed, want) in cases {
        let got = refused(st.clone(), speed);
        assert!(got.contains(want), "{st}: got `{got}`, want `{want}`");
    }
}

#[test]
fn bad_limits_files_are_refused_with_the_field_named() {
    let cases = [
        (
            json!({"speeds": []}),
            "speeds: must list at least one speed",
        ),
        (
            json!({"speeds": [{"speed_kmh": 250, "ranges": {"sigma": {"max": 3}}}]}),
            "speeds[0].ranges.sigma: unknown metric `sigma`",
        ),
        (
            json!({"speeds": [{"speed_kmh": 250, "ranges": {"std": {"min": 31, "max": 26}}}]}),
            "speeds[0].ranges.std: min (31) must not exceed max (26)",
        ),
        (
            json!({"rules": {"mean": {}}, "speeds": [{"speed_kmh": 250}]}),
            "rules.mean: a range needs `min`, `max` or both",
        ),
        (
            json!({"speeds": [{"speed_kmh": 250}]}),
            "speeds[0]: nothing to check",
        ),
        (
            json!({"speeds": [{"speed_kmh": -5, "ranges": {"mean": {"min": 1}}}]}),
            "speeds[0].speed_kmh",
        ),
        (
            json!({"speeds": [{"speed_kmh": 250, "ranges": {"mean": {"min": 1, "typ": 2}}}]}),
            "unknown field `typ`",
        ),
        (json!({"speed": [250]}), "unknown field `speed`"),
    ];
    for (file, want) in cases {
        let got = Limits::from_json(&file.to_string())
            .unwrap_err()
            .to_string();
        assert!(got.contains(want), "{file}: got `{got}`, want `{want}`");
    }
}

#[test]
fn the_shipped_limits_files_are_valid() {
    for name in ["en50318-2002.json", "en50367-rules.json"] {
        let path = format!("{}/../../studies/limits/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        let limits = Limits::from_json(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(limits.description.is_some(), "{name} states its meaning");
    }
}

#[test]
fn check_judges_the_baseline_against_its_rules() {
    let spec = common::system("baseline");
    let limits = Limits::from_json(
        &json!({
            "rules": {"statistical_min": {"min": 0}, "loss_of_contact_percent": {"max": 0}},
            "speeds": [{"speed_kmh": 135}, {"speed_kmh": 200, "ranges": {"max": {"max": 1000}}}]
        })
        .to_string(),
    )
    .unwrap();
    let r = pancat_sim::statistics::check(&spec, &limits).unwrap();
    assert_eq!(r.rows.len(), 2 + 3);
    // Each row's verdict is its value against its range.
    for row in &r.rows {
        assert_eq!(row.pass, row.value.is_some_and(|v| row.range.holds(v)));
    }
    // The baseline loses contact at 200 km/h (it does from 173 km/h).
    let lost = r
        .rows
        .iter()
        .find(|row| row.speed_kmh == 200.0 && row.metric.name() == "loss_of_contact_percent")
        .unwrap();
    assert!(!lost.pass && lost.value.unwrap() > 0.0);
    assert!(!r.pass);
}

#[test]
fn default_settings_that_do_not_fit_leave_the_system_valid() {
    // 10 samples: too few for the filter. Without a statistics object the
    // system still runs (its statistics are unavailable, with the reason);
    // with one it is refused.
    let mut spec = common::system("baseline");
    spec.duration = 0.01;
    spec.window.start = 0.0;
    let sys = System::from_spec(&spec).unwrap();
    let why = sys.statistics().unwrap_err();
    assert!(
        why.contains("the zero-phase filter needs more than 15"),
        "{why}"
    );
    let opts = RunOptions {
        statistics: true,
        ..Default::default()
    };
    assert!(simulate(&sys, &opts).unwrap().pantographs[0]
        .statistics
        .is_none());
    spec.statistics = Some(Default::default());
    let err = System::from_spec(&spec).unwrap_err().to_string();
    assert!(
        err.starts_with("statistics: pantographs[0] is under the catenary for 11 samples"),
        "{err}"
    );
}

#[test]
fn the_histogram_has_at_most_max_bins() {
    let mut spec = common::system("baseline");
    with_statistics(&mut spec, json!({"histogram_bin": 1e-6}));
    let sys = System::from_spec(&spec).unwrap();
    let opts = RunOptions {
        statistics: true,
        ..Default::default()
    };
    let r = simulate(&sys, &opts).unwrap();
    let (st, d) = (
        r.pantographs[0].statistics.as_ref().unwrap(),
        r.pantographs[0].statistics_detail.as_ref().unwrap(),
    );
    let h = &d.histogram;
    assert!(h.counts.len() <= pancat_sim::statistics::MAX_BINS);
    assert_eq!(h.counts.iter().sum::<usize>(), d.samples);
    // The width is a whole multiple of the one asked for, and the bins cover the range.
    let k = h.bin_width / 1e-6;
    assert!((k - k.round()).abs() < 1e-6 * k, "{}", h.bin_width);
    assert!(h.start <= st.min && h.start + h.counts.len() as f64 * h.bin_width >= st.max);
}
