//! `pancat`: the command line. It parses arguments once, loads files, calls
//! one of the library crates and prints or writes what it returns.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use pancat_sim::{Catenary, Modes, RunOptions, SystemSpec};

mod cli;

/// Pantograph–catenary dynamics after the 1984 MIT thesis: simulate, analyse,
/// design controllers, optimise and reproduce the thesis's studies.
#[derive(Debug, Parser)]
#[command(name = "pancat", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Quiet: no `wrote FILE` lines on stderr and no progress bars.
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a time simulation of a system file and print its metrics.
    Simulate(SimulateArgs),
    /// List a catenary's natural frequencies and modal masses.
    Modes(ModesArgs),
    /// Print the static stiffness of the contact wire along the catenary.
    Stiffness(StiffnessArgs),
    /// Frequency response and poles of the linear pantograph.
    Freq(cli::freq::Args),
    /// The linear pantograph's state-space matrices A, B, C, D with names.
    Linear(cli::linear::Args),
    /// Design LQR and structured feedback gains, or solve a Riccati equation.
    Lqr(cli::lqr::Args),
    /// Search pantograph parameters for the least contact-force variation.
    Optimize(cli::optimize::Args),
    /// Run studies (one file or all) and write their results.
    Run(cli::studies::RunArgs),
    /// Merge the shard folders of `run --shard` into the results.
    Merge(cli::studies::MergeArgs),
    /// List the studies.
    List(cli::studies::ListArgs),
    /// Check a system's filtered contact-force statistics against a limits file.
    Check(cli::check::Args),
}

#[derive(Debug, clap::Args)]
struct SimulateArgs {
    /// System description (JSON).
    system: PathBuf,
    /// Train speed, km/h (overrides the file's `speed_kmh`).
    #[arg(long)]
    speed: Option<f64>,
    /// Print the metrics as one JSON object (SI units).
    #[arg(long)]
    json: bool,
    /// Write the time histories at the contact points to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    history: Option<PathBuf>,
    /// Record every k-th step in the history (K ≥ 1; needs --history).
    #[arg(long, default_value_t = 1, value_name = "K", requires = "history")]
    history_every: usize,
    /// Rerun at 2M sine terms and at dt/2 and report the change in ΔF.
    #[arg(long)]
    convergence: bool,
    /// Record the wire shapes at these times (s), e.g. `--shapes-at 0.5,1.0`.
    /// At most 1000 times; needs --shapes.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "T1,T2,...",
        requires = "shapes"
    )]
    shapes_at: Vec<f64>,
    /// Where to write the wire shapes (CSV: time, x, contact_wire, messenger).
    #[arg(long, value_name = "FILE.csv", requires = "shapes_at")]
    shapes: Option<PathBuf>,
    #[command(flatten)]
    overrides: cli::Overrides,
}

#[derive(Debug, clap::Args)]
struct ModesArgs {
    /// Catenary or system description (JSON).
    file: PathBuf,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
    /// Write the kept modes' shapes (mass-normalised) along the catenary to this CSV file:
    /// x, then messenger and contact-wire displacement of each mode.
    #[arg(long, value_name = "FILE.csv")]
    shapes: Option<PathBuf>,
    /// Number of positions in the shapes file (1 to 100000; needs --shapes).
    #[arg(long, default_value_t = 400, requires = "shapes")]
    points: usize,
    #[command(flatten)]
    overrides: cli::Overrides,
}

#[derive(Debug, clap::Args)]
struct StiffnessArgs {
    /// Catenary or system description (JSON).
    file: PathBuf,
    /// Number of positions along the catenary (1 to 1000000).
    #[arg(long, default_value_t = 50)]
    points: usize,
    /// Print as CSV (position m, stiffness N/m).
    #[arg(long)]
    csv: bool,
    #[command(flatten)]
    overrides: cli::Overrides,
}

fn main() {
    // Like other Unix filters, end quietly when the reader of our output goes
    // away (`pancat ... | head`) instead of panicking on a broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread
    // starts; no Rust invariant depends on it.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    cli::set_quiet(cli.quiet);
    if let Err(e) = dispatch(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Modes(a) => modes(a),
        Command::Stiffness(a) => stiffness(a),
        Command::Freq(a) => cli::freq::run(a),
        Command::Linear(a) => cli::linear::run(a),
        Command::Lqr(a) => cli::lqr::run(a),
        Command::Optimize(a) => cli::optimize::run(a),
        Command::Run(a) => cli::studies::run(a),
        Command::Merge(a) => cli::studies::merge(a),
        Command::List(a) => cli::studies::list(a),
        Command::Check(a) => cli::check::run(a),
    }
}

/// Reads a file to a string, naming it in the error.
pub(crate) fn read(path: &Path) -> Result<String> {
    pancat_sim::input::read_text(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Reads and parses a system file with `--set` overrides; errors name the file.
pub(crate) fn load_system(path: &Path, overrides: &cli::Overrides) -> Result<SystemSpec> {
    SystemSpec::from_json(&overrides.read(path)?).with_context(|| format!("{}", path.display()))
}

/// A catenary from a catenary file or from a system file's `catenary`,
/// with `--set` overrides.
fn load_catenary(path: &Path, overrides: &cli::Overrides) -> Result<Catenary> {
    Catenary::from_json_or_system(&overrides.read(path)?)
        .with_context(|| format!("{}", path.display()))
}

fn simulate(a: SimulateArgs) -> Result<()> {
    let mut spec = load_system(&a.system, &a.overrides)?;
    if let Some(v) = a.speed {
        spec.speed_kmh = v;
    }
    let ctx = || format!("{}", a.system.display());
    if a.convergence {
        let c = pancat_sim::convergence(&spec).with_context(ctx)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&c)?);
        } else {
            println!(
                "{:<28}{:>14}{:>14}{:>14}",
                "pantograph", "ΔF base (N)", "2M (N)", "dt/2 (N)"
            );
            for i in 0..c.delta_f.len() {
                println!(
                    "{:<28}{:>14.2}{:>14.2}{:>14.2}",
                    format!("pantographs[{i}]"),
                    c.delta_f[i],
                    c.delta_f_double_terms[i],
                    c.delta_f_half_step[i]
                );
                println!(
                    "  change: {:+.2}% with M = {}, {:+.3}% with dt = {:e} s",
                    100.0 * (c.delta_f_double_terms[i] / c.delta_f[i] - 1.0),
                    2 * c.base.0,
                    100.0 * (c.delta_f_half_step[i] / c.delta_f[i] - 1.0),
                    c.base.1 / 2.0
                );
            }
        }
        return Ok(());
    }
    if a.history.is_some() && a.history_every == 0 {
        anyhow::bail!("--history-every: must be at least 1 (1 records every step), got 0");
    }
    cli::check_count("--shapes-at", a.shapes_at.len(), MAX_SHAPE_TIMES, "times")?;
    let sys = pancat_sim::System::from_spec(&spec).with_context(ctx)?;
    for t in &a.shapes_at {
        if !(t.is_finite() && (0.0..=sys.duration()).contains(t)) {
            anyhow::bail!(
                "--shapes-at: {t} s lies outside the run (0 to {} s)",
                sys.duration()
            );
        }
    }
    let opts = RunOptions {
        history_every: a.history.as_ref().map(|_| a.history_every),
        snapshot_times: a.shapes_at.clone(),
        snapshot_points: 400,
        statistics: true,
    };
    let report = pancat_sim::simulate(&sys, &opts).with_context(ctx)?;
    if let (Some(path), Some(h)) = (&a.history, &report.history) {
        cli::write_atomic(path, h.to_csv().as_bytes())?;
    }
    if let Some(path) = &a.shapes {
        let rows = report.snapshots.iter().flat_map(|snap| {
            snap.x
                .iter()
                .zip(&snap.contact_wire)
                .zip(&snap.messenger)
                .map(|((x, c), m)| {
                    vec![
                        format!("{:.4}", snap.time),
                        format!("{x:.4}"),
                        format!("{c:.9}"),
                        format!("{m:.9}"),
                    ]
                })
        });
        let csv = cli::csv_text(&["t_s", "x_m", "contact_wire_m", "messenger_m"], rows)?;
        cli::write_atomic(path, csv.as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "{} at {:.1} km/h: {} steps of {} s, {} modes, status: {}",
        report.system,
        report.speed_kmh,
        report.steps,
        sys.time_step(),
        report.modes,
        match &report.status {
            pancat_sim::RunStatus::Completed => "completed".to_string(),
            pancat_sim::RunStatus::NonFinite { time, quantity } =>
                format!("stopped at {time} s: {quantity} became non-finite"),
        }
    );
    for m in &report.pantographs {
        println!(
            "\n{} (window {:.3}–{:.3} s)",
            m.pantograph, m.window.0, m.window.1
        );
        println!("  contact force variation ΔF   {:10.2} N", m.delta_f);
        println!(
            "  min / max contact force      {:10.2} / {:.2} N",
            m.min_force, m.max_force
        );
        println!(
            "  mean / std contact force     {:10.2} / {:.2} N",
            m.mean_force, m.std_force
        );
        println!(
            "  largest wire uplift          {:10.4} m at t = {:.3} s, x = {:.2} m",
            m.peak_uplift.displacement, m.peak_uplift.time, m.peak_uplift.position
        );
        let s = &m.separations;
        println!(
            "  losses of contact            {:10} (total {:.4} s, longest {:.4} s; <5 ms: {}, 5–20 ms: {}, >20 ms: {})",
            s.count,
            s.total_time,
            s.longest,
            s.by_duration.under_5ms,
            s.by_duration.from_5_to_20ms,
            s.by_duration.over_20ms
        );
        if let Some((lo, hi)) = m.actuator_force {
            println!("  actuator force min / max     {lo:10.2} / {hi:.2} N");
        }
        if let (Some(st), Some(d)) = (&m.statistics, &m.statistics_detail) {
            cli::check::print_statistics(st, d);
        } else if let Err(e) = sys.statistics() {
            println!("  statistics                   not available: {e}");
        }
    }
    Ok(())
}

/// The most times `simulate --shapes-at` records.
const MAX_SHAPE_TIMES: usize = 1000;
/// The most positions of `modes --shapes` (`--points`).
const MAX_SHAPE_POINTS: usize = 100_000;
/// The most positions of `stiffness --points`.
const MAX_STIFFNESS_POINTS: usize = 1_000_000;
/// The most numbers `modes --shapes` writes (`--points` × 2 × modes), about
/// 1.6 GB of text.
const MAX_SHAPE_VALUES: usize = 100_000_000;

fn modes(a: ModesArgs) -> Result<()> {
    if a.points == 0 {
        anyhow::bail!("--points: must be at least 1, got 0");
    }
    cli::check_count("--points", a.points, MAX_SHAPE_POINTS, "positions")?;
    let cat = load_catenary(&a.file, &a.overrides)?;
    let modes = Modes::compute(&cat).with_context(|| format!("{}", a.file.display()))?;
    let info = modes.report();
    if let Some(path) = &a.shapes {
        let n = modes.n_modes();
        let values = (a.points + 1).saturating_mul(2 * n);
        if values > MAX_SHAPE_VALUES {
            anyhow::bail!(
                "--points: {} positions × {n} modes × 2 wires = {values} values (about {:.1} GB of CSV), more than the {MAX_SHAPE_VALUES} allowed",
                a.points,
                values as f64 * 17.0 / 1e9
            );
        }
        // Mass-normalised shapes (φᵀMφ = 1): units 1/√kg.
        let header: Vec<String> = std::iter::once("x_m".to_string())
            .chain((1..=n).flat_map(|i| {
                [
                    format!("messenger_{i}_per_sqrt_kg"),
                    format!("contact_wire_{i}_per_sqrt_kg"),
                ]
            }))
            .collect();
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let points = a.points;
        let rows = (0..=points).map(|j| {
            let x = j as f64 * cat.length() / points as f64;
            let mut z = vec![0.0; n];
            let mut row = Vec::with_capacity(1 + 2 * n);
            row.push(format!("{x:.6}"));
            for i in 0..n {
                z[i] = 1.0;
                row.push(format!("{:.9e}", modes.messenger_displacement(&z, x)));
                row.push(format!("{:.9e}", modes.contact_wire_displacement(&z, x)));
                z[i] = 0.0;
            }
            row
        });
        let csv = cli::csv_text(&header, rows)?;
        cli::write_atomic(path, csv.as_bytes())?;
    }
    if a.json {
        let out = serde_json::json!({
            "wave_speed": cat.wave_speed(),
            "sine_terms": cat.sine_terms(),
            "modes": info,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{} kept modes of {} (M = {}); wave speed sqrt(ΣT/Σρ) = {:.2} m/s ({:.1} km/h)",
        info.len(),
        2 * cat.sine_terms(),
        cat.sine_terms(),
        cat.wave_speed(),
        3.6 * cat.wave_speed()
    );
    println!(
        "{:>5}{:>14}{:>18}{:>16}",
        "mode", "freq (Hz)", "modal mass (kg)", "contact share"
    );
    for m in info {
        println!(
            "{:>5}{:>14.4}{:>18.3}{:>16.3}",
            m.index, m.frequency_hz, m.modal_mass, m.contact_wire_share
        );
    }
    println!("(modal mass for the shape scaled to a largest displacement of 1 m on either wire)");
    Ok(())
}

fn stiffness(a: StiffnessArgs) -> Result<()> {
    if a.points == 0 {
        anyhow::bail!("--points: must be at least 1, got 0");
    }
    cli::check_count("--points", a.points, MAX_STIFFNESS_POINTS, "positions")?;
    let cat = load_catenary(&a.file, &a.overrides)?;
    let modes = Modes::compute(&cat).with_context(|| format!("{}", a.file.display()))?;
    let n = a.points;
    if a.csv {
        println!("x_m,stiffness_N_per_m");
    } else {
        println!("{:>10}{:>18}", "x (m)", "stiffness (N/m)");
    }
    for i in 0..n {
        let x = (i as f64 + 0.5) / n as f64 * cat.length();
        let k = modes.static_stiffness(x);
        if a.csv {
            println!("{x},{k}");
        } else {
            println!("{x:>10.2}{k:>18.1}");
        }
    }
    Ok(())
}
