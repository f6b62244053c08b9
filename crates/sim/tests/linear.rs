//! Tests of the pantograph's linear model (`pancat_sim::linear`): exact
//! checks against closed forms, the thesis's frequency-response tables
//! (3.6, 3.7, 3.9, 3.11, 3.13) and input validation.
//!
//! Run with `--nocapture` to see the full comparison report.

use nalgebra::{Complex, DMatrix};
use pancat_sim::linear::{
    average_catenary_stiffness, transfer_matrix, Frequencies, LinearModel, DEFAULT_STIFFNESS_POINTS,
};
use pancat_sim::reference::oscillators;
use pancat_sim::spec::{CatenarySpec, PantographSpec};
use pancat_sim::{Catenary, Modes, Pantograph, SimError};

/// The catenary spring of docs/thesis.md, N/m.
const K_CAT: f64 = 5.45e3;
const FREQS: [f64; 4] = [1.0, 2.0, 3.0, 4.0];

/// A design: changes from the baseline pantograph (Table 3.1).
#[derive(Clone, Copy)]
struct Design {
    head_mass: f64,
    frame_mass: f64,
    head_stiffness: f64,
    head_damping: f64,
    frame_damping: f64,
}

const BASE: Design = Design {
    head_mass: 9.1,
    frame_mass: 17.2,
    head_stiffness: 7000.0,
    head_damping: 130.0,
    frame_damping: 30.0,
};

const fn bh(head_damping: f64) -> Design {
    Design {
        head_damping,
        ..BASE
    }
}
const fn bf(frame_damping: f64) -> Design {
    Design {
        frame_damping,
        ..BASE
    }
}
const fn bhf(head_damping: f64, frame_damping: f64) -> Design {
    Design {
        head_damping,
        frame_damping,
        ..BASE
    }
}

/// A table row: label, design, thesis values at 1/2/3/4 Hz (N/m); `None`
/// for an entry docs/thesis.md marks as misprinted.
type Row = (&'static str, Design, [Option<f64>; 4]);

const fn v(a: f64, b: f64, c: f64, d: f64) -> [Option<f64>; 4] {
    [Some(a), Some(b), Some(c), Some(d)]
}

/// A table (or one block of Table 3.13): its name and rows.
struct Table {
    name: &'static str,
    rows: Vec<Row>,
}

/// The thesis's frequency-response tables that enter the criteria.
#[rustfmt::skip]
fn tables() -> Vec<Table> {
    let t = |name, rows| Table { name, rows };
    vec![
        t("3.6 mass", vec![
            ("base", BASE, v(1549.0, 20270.0, 6004.0, 4615.0)),
            ("head -20%", Design { head_mass: 0.8 * 9.1, ..BASE }, v(1424.0, 18820.0, 5969.0, 4494.0)),
            ("frame -20%", Design { frame_mass: 0.8 * 17.2, ..BASE }, v(1271.0, 19810.0, 7236.0, 5145.0)),
        ]),
        t("3.9 B_h", vec![
            ("B_h 50", bh(50.0), v(1560.0, 23600.0, 5600.0, 3770.0)),
            ("B_h 100", bh(100.0), v(1560.0, 21300.0, 5800.0, 4280.0)),
            // 3 Hz printed as "600": misprint of 6,004 (docs/thesis.md), left out.
            ("B_h 130", bh(130.0), [Some(1550.0), Some(20270.0), None, Some(4615.0)]),
            ("B_h 250", bh(250.0), v(1550.0, 17300.0, 6840.0, 5640.0)),
            ("B_h 500", bh(500.0), v(1510.0, 16910.0, 8440.0, 6470.0)),
            ("B_h 1000", bh(1000.0), v(1470.0, 19630.0, 9805.0, 6790.0)),
        ]),
        t("3.11 B_f", vec![
            ("B_f 0", bf(0.0), v(1540.0, 48700.0, 6025.0, 4560.0)),
            ("B_f 30", bf(30.0), v(1550.0, 20270.0, 6004.0, 4615.0)),
            ("B_f 60", bf(60.0), v(1580.0, 12200.0, 5911.0, 4660.0)),
            ("B_f 100", bf(100.0), v(1671.0, 8540.0, 5700.0, 4700.0)),
            ("B_f 200", bf(200.0), v(1946.0, 5216.0, 5005.0, 4700.0)),
            ("B_f 300", bf(300.0), v(2180.0, 4070.0, 4370.0, 4590.0)),
            ("B_f 400", bf(400.0), v(2353.0, 3549.0, 3907.0, 4430.0)),
            ("B_f 500", bf(500.0), v(2469.0, 3270.0, 3580.0, 4255.0)),
        ]),
        // The B_h = 130 row (1,560 / 21,300 / 5,800 / 9,280) is a misprinted
        // copy of the 100 N·s/m row (docs/thesis.md): left out.
        t("3.13 B_f=30", vec![
            ("B_h 75", bhf(75.0, 30.0), v(1554.0, 22570.0, 5715.0, 4022.0)),
            ("B_h 250", bhf(250.0, 30.0), v(1550.0, 17300.0, 6840.0, 5640.0)),
            ("B_h 500", bhf(500.0, 30.0), v(1510.0, 16910.0, 8440.0, 6470.0)),
        ]),
        t("3.13 B_f=60", vec![
            ("B_h 75", bhf(75.0, 60.0), v(1595.0, 13380.0, 5662.0, 4053.0)),
            ("B_h 130", bhf(130.0, 60.0), v(1587.0, 12570.0, 5911.0, 4660.0)),
            ("B_h 250", bhf(250.0, 60.0), v(1568.0, 11650.0, 6761.0, 5684.0)),
            ("B_h 500", bhf(500.0, 60.0), v(1531.0, 12440.0, 8323.0, 6498.0)),
        ]),
        t("3.13 B_f=100", vec![
            ("B_h 75", bhf(75.0, 100.0), v(1684.0, 8737.0, 5415.0, 4074.0)),
            ("B_h 130", bhf(130.0, 100.0), v(1671.0, 8543.0, 5703.0, 4698.0)),
            ("B_h 250", bhf(250.0, 100.0), v(1645.0, 8444.0, 6525.0, 5718.0)),
            ("B_h 500", bhf(500.0, 100.0), v(1601.0, 8971.0, 8007.0, 6506.0)),
        ]),
        t("3.13 B_f=200", vec![
            ("B_h 75", bhf(75.0, 200.0), v(1965.0, 5236.0, 4729.0, 4033.0)),
            ("B_h 130", bhf(130.0, 200.0), v(1945.0, 5216.0, 5005.0, 4694.0)),
            ("B_h 250", bhf(250.0, 200.0), v(1906.0, 5321.0, 5750.0, 5704.0)),
            ("B_h 500", bhf(500.0, 200.0), v(1854.0, 5850.0, 7026.0, 6433.0)),
        ]),
    ]
}

/// Table 3.7 (head spring): reported, not in the criteria — its baseline row
/// (1,400 / 16,750 / 5,570 / 4,330) disagrees with Table 3.6's baseline for
/// the same pantograph, so the table is not consistent with the others.
#[rustfmt::skip]
fn table_3_7() -> Table {
    let kh = |head_stiffness| Design { head_stiffness, ..BASE };
    Table { name: "3.7 K_h (report only)", rows: vec![
        ("K_h 1750", kh(1750.0), v(1550.0, 4120.0, 5400.0, 7870.0)),
        ("K_h 3500", kh(3500.0), v(1500.0, 7500.0, 4700.0, 5400.0)),
        ("K_h 7000", kh(7000.0), v(1400.0, 16750.0, 5570.0, 4330.0)),
        ("K_h 15000", kh(15000.0), v(1400.0, 29700.0, 8460.0, 6050.0)),
    ] }
}

fn pantograph(d: Design) -> Pantograph {
    let spec: PantographSpec = serde_json::from_value(serde_json::json!({
        "head_mass": d.head_mass,
        "frame_mass": d.frame_mass,
        "shoe_stiffness": 82.3e3,
        "head_stiffness": d.head_stiffness,
        "head_damping": d.head_damping,
        "frame_stiffness": 0.0,
        "frame_damping": d.frame_damping,
        "uplift_force": 90.0,
    }))
    .unwrap();
    Pantograph::from_spec(&spec, "").unwrap()
}

/// |F_c / y_cat| at 1/2/3/4 Hz, N/m.
fn contact_response(d: Design, catenary_spring: Option<f64>) -> [f64; 4] {
    let model = LinearModel::from_pantograph(&pantograph(d), catenary_spring, false).unwrap();
    let r = model
        .frequency_response(&Frequencies::List(FREQS.to_vec()))
        .unwrap();
    [0, 1, 2, 3].map(|i| r.rows[i].contact_force.magnitude)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

/// Prints a table's comparison; returns the relative errors (with the
/// catenary spring) of its non-excluded entries.
fn report(t: &Table) -> Vec<f64> {
    println!(
        "\nTable {}   (|F/y_cat| N/m: ours with k_c = {K_CAT} / thesis / error; ours without k_c)",
        t.name
    );
    let mut errors = Vec::new();
    for (label, d, thesis) in &t.rows {
        let with = contact_response(*d, Some(K_CAT));
        let without = contact_response(*d, None);
        let mut line = format!("  {label:<11}");
        for i in 0..4 {
            match thesis[i] {
                Some(th) => {
                    let e = (with[i] - th) / th;
                    errors.push(e.abs());
                    line += &format!(" | {:>7.0} {:>7.0} {:>+6.1}%", with[i], th, 100.0 * e);
                }
                None => line += &format!(" | {:>7.0}   (excl)       ", with[i]),
            }
        }
        line += &format!(
            " || no k_c: {:>7.0} {:>7.0} {:>7.0} {:>7.0}",
            without[0], without[1], without[2], without[3]
        );
        println!("{line}");
    }
    errors
}

/// Pairwise ranking agreement within a table: (agreeing, compared). Thesis
/// ties and excluded entries are skipped.
fn pair_agreement(t: &Table, catenary_spring: Option<f64>) -> (usize, usize) {
    let ours: Vec<[f64; 4]> = t
        .rows
        .iter()
        .map(|r| contact_response(r.1, catenary_spring))
        .collect();
    let (mut agree, mut total) = (0, 0);
    for i in 0..t.rows.len() {
        for j in i + 1..t.rows.len() {
            let pairs = t.rows[i].2.iter().zip(&t.rows[j].2);
            for (f, (&ti, &tj)) in pairs.enumerate() {
                let (Some(ti), Some(tj)) = (ti, tj) else {
                    continue;
                };
                if ti == tj {
                    continue;
                }
                total += 1;
                if (ti < tj) == (ours[i][f] < ours[j][f]) {
                    agree += 1;
                }
            }
        }
    }
    (agree, total)
}

#[test]
fn thesis_tables_with_catenary_spring() {
    let mut errors = Vec::new();
    for t in tables() {
        errors.extend(report(&t));
    }
    let e37 = report(&table_3_7());
    let med = median(errors.clone());
    let (mut agree, mut total) = (0, 0);
    let (mut agree0, mut total0) = (0, 0);
    for t in tables() {
        let (a, n) = pair_agreement(&t, Some(K_CAT));
        agree += a;
        total += n;
        let (a, n) = pair_agreement(&t, None);
        agree0 += a;
        total0 += n;
    }
    let mut errors0 = Vec::new();
    for t in tables() {
        for (_, d, thesis) in &t.rows {
            let r = contact_response(*d, None);
            for i in 0..4 {
                if let Some(th) = thesis[i] {
                    errors0.push(((r[i] - th) / th).abs());
                }
            }
        }
    }
    println!(
        "\nwith k_c = {K_CAT} N/m: median |error| {:.2}% over {} entries (max {:.1}%); Table 3.7 median {:.1}%",
        100.0 * med,
        errors.len(),
        100.0 * errors.iter().copied().fold(0.0, f64::max),
        100.0 * median(e37)
    );
    println!(
        "pair agreement: {agree}/{total} = {:.1}%  (without k_c: median |error| {:.1}%, pairs {agree0}/{total0} = {:.1}%)",
        100.0 * agree as f64 / total as f64,
        100.0 * median(errors0),
        100.0 * agree0 as f64 / total0 as f64
    );
    // The same rows with k_c = k_ave derived from the baseline catenary
    // (report only: k_ave is not the 5.45 kN/m of docs/thesis.md).
    let k_ave = average_catenary_stiffness(&baseline_catenary(), DEFAULT_STIFFNESS_POINTS)
        .unwrap()
        .mean;
    let (mut errors_ave, mut agree_ave, mut total_ave) = (Vec::new(), 0, 0);
    for t in tables() {
        for (_, d, thesis) in &t.rows {
            let r = contact_response(*d, Some(k_ave));
            for i in 0..4 {
                if let Some(th) = thesis[i] {
                    errors_ave.push(((r[i] - th) / th).abs());
                }
            }
        }
        let (a, n) = pair_agreement(&t, Some(k_ave));
        agree_ave += a;
        total_ave += n;
    }
    println!(
        "with k_c = k_ave = {k_ave:.0} N/m (baseline catenary, M = 20): median |error| {:.1}%, pairs {agree_ave}/{total_ave} = {:.1}%",
        100.0 * median(errors_ave),
        100.0 * agree_ave as f64 / total_ave as f64
    );
    assert!(med <= 0.05, "median |error| {:.2}% > 5%", 100.0 * med);
    assert!(
        agree as f64 >= 0.9 * total as f64,
        "pair agreement {agree}/{total} < 90%"
    );
}

#[test]
fn baseline_within_ten_percent() {
    let ours = contact_response(BASE, Some(K_CAT));
    for (o, th) in ours.iter().zip([1549.0, 20270.0, 6004.0, 4615.0]) {
        assert!((o - th).abs() <= 0.1 * th, "ours {o:.0} vs thesis {th}");
    }
}

// ---------------------------------------------------------------- exact checks

fn rel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

/// A mass m on a spring k and damper c to a moving base y_b (through the
/// spring only): H(jω) = k / (k − mω² + jcω).
#[test]
fn one_mass_transfer_matches_closed_form() {
    let (m, k, c) = (3.7, 2.5e4, 40.0);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / m, -c / m]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, k / m]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let d = DMatrix::zeros(1, 1);
    for f in [0.1, 1.0, 2.0, 13.07, 50.0, 400.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let g = transfer_matrix(&a, &b, &cm, &d, w).unwrap()[(0, 0)];
        let exact = oscillators::base_excited(m, k, c, w);
        assert!(rel(g, exact) < 1e-12, "f = {f}: {g} vs {exact}");
    }
    let poles = pancat_sim::linear::eigenvalues(&a).unwrap();
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    for s in poles {
        assert!((s.norm() - wn).abs() < 1e-9 * wn);
        assert!((-s.re / s.norm() - zeta).abs() < 1e-9);
    }
}

/// A pantograph with no head spring or damper: the head is one mass on
/// k_eff = K_s k_c/(K_s + k_c) to the wire, so y_h/y_cat = k/(k − M_h ω²)
/// and F/y_cat = k (y_h/y_cat − 1) (eq. 2.10).
#[test]
fn decoupled_head_matches_closed_form() {
    let d = Design {
        head_stiffness: 0.0,
        head_damping: 0.0,
        ..BASE
    };
    for kc in [None, Some(K_CAT), Some(1.0e5)] {
        let model = LinearModel::from_pantograph(&pantograph(d), kc, false).unwrap();
        let k = match kc {
            None => 82.3e3,
            Some(kc) => 82.3e3 * kc / (82.3e3 + kc),
        };
        assert!((model.effective_stiffness() - k).abs() < 1e-9 * k);
        for f in [0.5, 1.0, 2.0, 3.0, 4.0, 20.0] {
            let g = model.transfer_at(f).unwrap();
            let w = 2.0 * std::f64::consts::PI * f;
            let h = Complex::new(k / (k - 9.1 * w * w), 0.0);
            assert!(rel(g[(0, 0)], h) < 1e-12, "head at {f} Hz");
            let force = (h - 1.0) * k;
            assert!(rel(g[(2, 0)], force) < 1e-12, "force at {f} Hz");
        }
    }
}

/// The static gain equals the static solution of the stiffness equations
/// [k+K_h+0, −K_h; −K_h + C1, K_h + K_f + C3] [y_h; y_f] = [k y_cat; F].
#[test]
fn static_gain_is_static_solution() {
    let spec: PantographSpec = serde_json::from_value(serde_json::json!({
        "head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82.3e3,
        "head_stiffness": 3500.0, "head_damping": 100.0, "frame_stiffness": 500.0,
        "frame_damping": 0.0, "uplift_force": 90.0,
        "series_suspension": {"stiffness": 1000.0, "damping": 250.0},
        "feedback": {"c1": -2000.0, "c2": 50.0, "c3": 3000.0, "c4": 200.0}
    }))
    .unwrap();
    let p = Pantograph::from_spec(&spec, "").unwrap();
    for (kc, fb) in [(None, false), (Some(K_CAT), false), (Some(K_CAT), true)] {
        let m = LinearModel::from_pantograph(&p, kc, fb).unwrap();
        assert_eq!(m.n_states(), 5);
        let k = m.effective_stiffness();
        let (c1, c3) = if fb { (-2000.0, 3000.0) } else { (0.0, 0.0) };
        let kmat = DMatrix::from_row_slice(
            2,
            2,
            &[k + 3500.0, -3500.0, -3500.0 + c1, 3500.0 + 500.0 + c3],
        );
        let rhs = DMatrix::from_row_slice(2, 2, &[k, 0.0, 0.0, 1.0]);
        let y = kmat.lu().solve(&rhs).unwrap();
        let g = m.static_gain().unwrap();
        for col in 0..2 {
            let yh = y[(0, col)];
            let yf = y[(1, col)];
            let fc = k * (yh - if col == 0 { 1.0 } else { 0.0 });
            for (got, want) in [(g[(0, col)], yh), (g[(1, col)], yf), (g[(2, col)], fc)] {
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "{got} vs {want}"
                );
            }
        }
    }
}

/// The linear model and the simulation's equations of motion
/// (`Pantograph::derivatives`, no one-way dampers or stops) agree.
#[test]
fn linear_model_matches_simulation_equations() {
    let spec: PantographSpec = serde_json::from_value(serde_json::json!({
        "head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82.3e3,
        "head_stiffness": 7000.0, "head_damping": 130.0, "frame_stiffness": 250.0,
        "frame_damping": 30.0, "uplift_force": 90.0,
        "series_suspension": {"stiffness": 1000.0, "damping": 250.0},
        "feedback": {"c1": -27500.0, "c2": 897.0, "c3": 27500.0, "c4": 2392.0}
    }))
    .unwrap();
    let p = Pantograph::from_spec(&spec, "").unwrap();
    let m = LinearModel::from_pantograph(&p, None, true).unwrap();
    let s = [0.012, -0.3, 0.007, 0.21, -0.004];
    let y_cat = 0.02;
    let fc = pancat_sim::contact::compression(p.uplift_force(), p.shoe_stiffness(), s[0], y_cat);
    let mut out = [0.0; 5];
    p.derivatives(&s, fc, pancat_sim::pantograph::Stop::Free, &mut out);
    let x = nalgebra::DVector::from_row_slice(&s);
    let u = nalgebra::DVector::from_row_slice(&[y_cat, 0.0]);
    let lin = &m.a * &x + &m.b * &u;
    for i in 0..5 {
        assert!(
            (lin[i] - out[i]).abs() <= 1e-9 * (1.0 + out[i].abs()),
            "state {i}: {} vs {}",
            lin[i],
            out[i]
        );
    }
    let y = &m.c * &x + &m.d * &u;
    assert!((y[2] - (fc - p.uplift_force())).abs() < 1e-9);
}

#[test]
fn poles_of_baseline_and_free_body() {
    let m = LinearModel::from_pantograph(&pantograph(BASE), Some(K_CAT), false).unwrap();
    let poles = m.poles().unwrap();
    assert_eq!(poles.len(), 4);
    assert!(m.is_stable().unwrap());
    for p in &poles {
        println!(
            "pole {:+.4} {:+.4}j  f_n {:.3} Hz  zeta {:?}",
            p.re, p.im, p.natural_frequency_hz, p.damping_ratio
        );
    }
    // k_c = 0 and no frame spring: the pantograph floats, one pole at 0.
    let free = LinearModel::from_pantograph(&pantograph(BASE), Some(0.0), false).unwrap();
    assert_eq!(free.effective_stiffness(), 0.0);
    let poles = free.poles().unwrap();
    assert!(poles[0].natural_frequency_hz < 1e-9 && poles[0].damping_ratio.is_none());
    assert!(free.static_gain().is_err());
}

// ---------------------------------------------------------------- k_ave

fn baseline_catenary() -> Modes {
    let spec: CatenarySpec = serde_json::from_value(serde_json::json!({
        "length": 196.6,
        "messenger": {"tension": 9340.0, "density": 0.2722, "bending_stiffness": 81.53},
        "contact_wire": {"tension": 12000.0, "density": 0.955, "bending_stiffness": 121.62},
        "layout": {"spans": 3, "droppers_per_span": 6, "dropper_stiffness": 1.75e6,
                   "tower_stiffness": 12.51e6},
        "sine_terms": 20
    }))
    .unwrap();
    Modes::compute(&Catenary::from_spec(&spec, "").unwrap()).unwrap()
}

#[test]
fn average_stiffness_of_baseline_catenary() {
    let modes = baseline_catenary();
    let s = average_catenary_stiffness(&modes, DEFAULT_STIFFNESS_POINTS).unwrap();
    println!(
        "baseline catenary, span [{:.2}, {:.2}] m: k_ave (mean) {:.0} N/m, harmonic mean {:.0} N/m, min {:.0}, max {:.0} (docs/thesis.md: ~5450)",
        s.from, s.to, s.mean, s.harmonic_mean, s.min, s.max
    );
    assert!((s.from - 196.6 / 3.0).abs() < 1e-9 && (s.to - 2.0 * 196.6 / 3.0).abs() < 1e-9);
    assert!(s.min <= s.harmonic_mean && s.harmonic_mean <= s.mean && s.mean <= s.max);
    let whole = modes.mean_static_stiffness(s.from, s.to, DEFAULT_STIFFNESS_POINTS);
    assert_eq!(whole, s.mean);
    assert!(average_catenary_stiffness(&modes, 0).is_err());
}

// ---------------------------------------------------------------- bad input

fn field_of(e: SimError) -> String {
    match e {
        SimError::Invalid { field, .. } => field,
        other => panic!("expected SimError::Invalid, got {other:?}"),
    }
}

#[test]
fn bad_input_names_the_field() {
    let m = LinearModel::from_pantograph(&pantograph(BASE), None, false).unwrap();
    let fr = |f: Frequencies| field_of(m.frequency_response(&f).unwrap_err());
    assert_eq!(fr(Frequencies::List(vec![])), "at");
    assert_eq!(fr(Frequencies::List(vec![1.0, -2.0])), "at[1]");
    assert_eq!(fr(Frequencies::List(vec![0.0])), "at[0]");
    assert_eq!(fr(Frequencies::List(vec![f64::NAN])), "at[0]");
    assert_eq!(
        fr(Frequencies::Log {
            from: 4.0,
            to: 1.0,
            points: 10
        }),
        "from"
    );
    assert_eq!(
        fr(Frequencies::Log {
            from: 2.0,
            to: 2.0,
            points: 10
        }),
        "from"
    );
    assert_eq!(
        fr(Frequencies::Log {
            from: 0.0,
            to: 1.0,
            points: 10
        }),
        "from"
    );
    assert_eq!(
        fr(Frequencies::Log {
            from: 1.0,
            to: f64::INFINITY,
            points: 10
        }),
        "to"
    );
    assert_eq!(
        fr(Frequencies::Log {
            from: 1.0,
            to: 4.0,
            points: 0
        }),
        "points"
    );
    assert_eq!(field_of(m.transfer_at(-1.0).unwrap_err()), "frequency");
    for kc in [-5.0, f64::NAN, f64::INFINITY] {
        let e = LinearModel::from_pantograph(&pantograph(BASE), Some(kc), false).unwrap_err();
        assert_eq!(field_of(e), "catenary_spring");
    }
    let spec: PantographSpec = serde_json::from_value(serde_json::json!({
        "head_mass": -9.1, "frame_mass": 17.2, "shoe_stiffness": 82.3e3,
        "head_stiffness": 7000.0, "uplift_force": 90.0
    }))
    .unwrap();
    assert_eq!(
        field_of(Pantograph::from_spec(&spec, "").unwrap_err()),
        "head_mass"
    );
}

#[test]
fn log_range_has_exact_ends() {
    let f = Frequencies::Log {
        from: 0.5,
        to: 8.0,
        points: 5,
    }
    .resolve()
    .unwrap();
    assert_eq!(f.len(), 5);
    assert_eq!((f[0], f[4]), (0.5, 8.0));
    assert!((f[2] - 2.0).abs() < 1e-12);
}
