//! The mode computation's eigen-solve and K's factor, old against new, in
//! thread CPU time (robust to other processes on the machine, unlike the
//! wall time of `cargo bench --bench modes`):
//! `cargo run --release -p pancat-sim --example eigen_timing -- [BATCHES] [M,...]`.
//! Each batch runs, alternately, nalgebra's unblocked QR solver on the same
//! parity blocks (the solver pancat used before issue 15; with a full mass
//! matrix, nalgebra's Cholesky reduction around it) and
//! [`modal_eigen`] (faer), nalgebra's Cholesky of the whole K and
//! [`StiffnessFactor`] (faer, on K's independent blocks), and [`Modes::compute`]; the
//! medians over the batches are printed, ms. CPU time is read from
//! /proc/thread-self/stat (10 ms ticks: each batch repeats a case until it
//! has run ≥ 0.5 s).

use nalgebra::{Cholesky, DMatrix, SymmetricEigen};
use pancat_sim::catenary::eigen::{modal_eigen, StiffnessFactor};
use pancat_sim::catenary::element::MassMatrix;
use pancat_sim::catenary::modes::energy_matrices;
use pancat_sim::{Catenary, Modes};
use std::hint::black_box;

/// This thread's CPU time (user + system), s.
fn cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    // Fields 14 and 15 of stat(5), counted from the state (field 3).
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

/// CPU time per run of `f`, s, repeated until ≥ 0.5 s.
fn per_run(mut f: impl FnMut()) -> f64 {
    let start = cpu();
    let mut runs = 0;
    while cpu() - start < 0.5 || runs == 0 {
        f();
        runs += 1;
    }
    (cpu() - start) / runs as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The rows of each parity block (odd sine terms, then even).
fn parity_rows(m: usize) -> [Vec<usize>; 2] {
    [0, 1].map(|p| (0..2 * m).filter(|r| (r % m) % 2 == p).collect())
}

fn pick(a: &DMatrix<f64>, rows: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows.len(), |i, j| a[(rows[i], rows[j])])
}

/// The eigen-solve as pancat did it before: nalgebra on the parity blocks.
fn old_eigen(k: &DMatrix<f64>, mass: &MassMatrix, m: usize) {
    for rows in parity_rows(m) {
        let a = match mass {
            MassMatrix::Diagonal(d) => {
                let s: Vec<f64> = rows.iter().map(|&r| 1.0 / d[r].sqrt()).collect();
                DMatrix::from_fn(rows.len(), rows.len(), |i, j| {
                    k[(rows[i], rows[j])] * s[i] * s[j]
                })
            }
            MassMatrix::Full(full) => {
                let l = Cholesky::new(pick(full, &rows)).unwrap().unpack();
                let mut y = pick(k, &rows);
                l.solve_lower_triangular_mut(&mut y);
                y.transpose_mut();
                l.solve_lower_triangular_mut(&mut y);
                let y = (&y + y.transpose()) * 0.5;
                let e = SymmetricEigen::try_new(y, f64::EPSILON, 100_000).unwrap();
                let mut g = e.eigenvectors;
                l.tr_solve_lower_triangular_mut(&mut g);
                black_box(g);
                continue;
            }
        };
        black_box(SymmetricEigen::try_new(a, f64::EPSILON, 100_000).unwrap());
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let batches: usize = args.get(1).map_or(5, |s| s.parse().unwrap());
    let only: Option<Vec<usize>> = args
        .get(2)
        .map(|s| s.split(',').map(|m| m.parse().unwrap()).collect());
    let cases = [
        ("baseline", "baseline.json", Some(400)),
        ("baseline", "baseline.json", Some(1000)),
        ("modern", "modern-high-speed.json", None),
        ("modern", "modern-high-speed.json", Some(1000)),
    ];
    println!("case | old eigen | new eigen | old K factor | new K factor | Modes::compute (new) [ms, median of {batches}]");
    for (name, file, m) in cases {
        let stem = file.strip_suffix(".json").unwrap();
        let mut spec = pancat_sim::reference::system(stem).unwrap();
        if let Some(m) = m {
            spec.catenary.sine_terms = m;
        }
        let cat = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
        let m = cat.sine_terms();
        if only.as_ref().is_some_and(|o| !o.contains(&m)) {
            continue;
        }
        let (k, mass) = energy_matrices(&cat);
        let mut t = vec![Vec::new(); 5];
        for _ in 0..batches {
            t[0].push(per_run(|| old_eigen(&k, &mass, m)));
            t[1].push(per_run(|| {
                black_box(modal_eigen(&k, &mass, m).unwrap());
            }));
            t[2].push(per_run(|| {
                black_box(Cholesky::new(k.clone()).unwrap());
            }));
            t[3].push(per_run(|| {
                black_box(StiffnessFactor::new(&k, m).unwrap());
            }));
            t[4].push(per_run(|| {
                black_box(Modes::compute(&cat).unwrap());
            }));
        }
        let ms: Vec<String> = t
            .into_iter()
            .map(|v| format!("{:.1}", 1e3 * median(v)))
            .collect();
        println!("{name} M = {m} | {}", ms.join(" | "));
    }
}
