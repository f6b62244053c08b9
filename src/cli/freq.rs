//! `pancat freq`: the frequency response and poles of a pantograph as a
//! linear system (thesis Section 2.3), from a pantograph or a system file.
//!
//! The computation is [`pancat_sim::linear::freq_report`] (shared with the
//! Python package); the model is [`pancat_sim::linear::LinearModel`]: stops and one-way
//! dampers are left out, feedback gains are folded in (unless
//! `--open-loop`). The response is to the catenary height y_cat: head and
//! frame displacement (m/m) and contact force (N/m, thesis eq. 2.10), as a
//! table (default), JSON or CSV, and optionally a Bode plot as SVG, drawn
//! by the studies' figure layer ([`pancat_studies::figures::bode`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use pancat_sim::linear::{
    freq_report, CatenarySpring, FreqReport, Frequencies, FrequencyResponse, LinearSource,
};
use pancat_sim::SimError;

/// Arguments of `pancat freq`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A pantograph description (JSON), or a system description whose first
    /// pantograph is used.
    pub file: PathBuf,
    /// Lowest frequency of a logarithmic range, Hz.
    #[arg(long, default_value_t = 0.5, conflicts_with = "at")]
    pub from: f64,
    /// Highest frequency of a logarithmic range, Hz.
    #[arg(long, default_value_t = 10.0, conflicts_with = "at")]
    pub to: f64,
    /// Number of frequencies in the range (≥ 2).
    #[arg(long, default_value_t = 40, conflicts_with = "at")]
    pub points: usize,
    /// Explicit frequencies instead of a range, Hz, comma-separated (e.g. 1,2,3,4).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub at: Option<Vec<f64>>,
    /// A catenary spring in series with the shoe spring, N/m, or `auto`: the
    /// average static stiffness of the system file's catenary over its
    /// middle span. docs/thesis.md: about 5450 reproduces the thesis's tables.
    /// Default: none (the wire is an imposed displacement through K_s).
    #[arg(long, value_name = "N/m|auto", allow_hyphen_values = true)]
    pub catenary_spring: Option<String>,
    /// Leave the pantograph's feedback gains out (passive response).
    #[arg(long)]
    pub open_loop: bool,
    /// Write JSON instead of a table.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Write CSV instead of a table.
    #[arg(long)]
    pub csv: bool,
    /// Also draw a Bode plot to this SVG file: |F/y_cat| (dB re 1 N/m), the
    /// masses' |y/y_cat| (dB re 1 m/m) and the unwrapped phases (deg)
    /// against frequency (Hz, log axis).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Overrides of the input file's fields.
    #[command(flatten)]
    pub overrides: super::Overrides,
}

/// The most frequencies one response may have (`--points`, `--at`).
pub const MAX_FREQUENCIES: usize = 100_000;

/// The highest frequency accepted, Hz (far above any mode of a pantograph).
pub const MAX_FREQUENCY_HZ: f64 = 1e9;

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let text = pancat_sim::input::read_text(&args.file)
        .with_context(|| format!("reading {}", args.file.display()))?;
    let text = args.overrides.apply(&args.file, text)?;
    let source =
        LinearSource::from_json(&text).with_context(|| format!("in {}", args.file.display()))?;
    let spring =
        match args.catenary_spring.as_deref() {
            None => CatenarySpring::None,
            Some("auto") => CatenarySpring::Auto,
            Some(v) => CatenarySpring::Value(v.trim().parse().with_context(|| {
                format!("--catenary-spring: expected N/m or `auto`, got `{v}`")
            })?),
        };
    let count = args.at.as_ref().map_or(args.points, Vec::len);
    let option = if args.at.is_some() {
        "--at"
    } else {
        "--points"
    };
    super::check_count(option, count, MAX_FREQUENCIES, "frequencies")?;
    let listed = args.at.clone().unwrap_or_default();
    for (option, f) in listed
        .iter()
        .map(|&f| ("--at", f))
        .chain([("--from", args.from), ("--to", args.to)])
    {
        if f.abs() > MAX_FREQUENCY_HZ {
            bail!("{option}: must be at most {MAX_FREQUENCY_HZ:e} Hz (2π f must stay finite in the response), got {f:e}");
        }
    }
    let frequencies = match &args.at {
        Some(list) => Frequencies::List(list.clone()),
        None => Frequencies::Log {
            from: args.from,
            to: args.to,
            points: args.points,
        },
    };
    let (report, _model) =
        freq_report(&source, spring, &frequencies, args.open_loop).map_err(flag_error)?;
    if let Some(p) = report
        .poles
        .iter()
        .filter(|p| p.re > 0.0)
        .max_by(|a, b| a.re.total_cmp(&b.re))
    {
        eprintln!(
            "warning: the {} is unstable (a pole at {:.4} {:+.4}i 1/s): the response below is not a steady state that a run would reach",
            if report.feedback { "closed loop" } else { "pantograph" },
            p.re,
            p.im
        );
    }

    if let Some(path) = &args.plot {
        bode_plot(&report, path).with_context(|| format!("writing {}", path.display()))?;
    }
    let out = if args.json {
        serde_json::to_string_pretty(&report)? + "\n"
    } else if args.csv {
        csv(&report.response)?
    } else {
        table(&report)
    };
    print!("{out}");
    Ok(())
}

/// Names the command-line flag for the library's field names.
fn flag_error(e: SimError) -> anyhow::Error {
    match e {
        SimError::Invalid { field, rule } => {
            let flag = match field.split('[').next().unwrap_or("") {
                "catenary_spring" => "catenary-spring",
                "from" | "to" | "points" | "at" => field.as_str(),
                _ => return anyhow::anyhow!("{field}: {rule}"),
            };
            anyhow::anyhow!("--{flag}: {rule}")
        }
        other => other.into(),
    }
}

fn table(r: &FreqReport) -> String {
    let mut s = String::new();
    let kc = match r.catenary_spring {
        None => "none".to_string(),
        Some(k) => format!("{k:.0} N/m"),
    };
    let _ = writeln!(
        s,
        "pantograph: {}   states: {}",
        r.pantograph,
        r.states.join(", ")
    );
    let _ = writeln!(
        s,
        "catenary spring: {kc}   k_eff (head to catenary height): {:.0} N/m   feedback: {}",
        r.response.effective_stiffness,
        if r.feedback { "on" } else { "off" }
    );
    if let Some(c) = &r.catenary_stiffness {
        let _ = writeln!(
            s,
            "  (auto: mean static stiffness over the span {:.2}–{:.2} m, {} points; harmonic mean {:.0}, min {:.0}, max {:.0} N/m)",
            c.from, c.to, c.points, c.harmonic_mean, c.min, c.max
        );
    }
    let _ = writeln!(s, "poles:");
    for p in &r.poles {
        if p.im < 0.0 {
            continue; // one line per conjugate pair
        }
        let zeta = p
            .damping_ratio
            .map_or_else(|| "-".to_string(), |z| format!("{z:.4}"));
        let _ = writeln!(
            s,
            "  {:>+11.4} {:>+11.4}j 1/s   f_n {:>8.4} Hz   zeta {zeta}",
            p.re, p.im, p.natural_frequency_hz
        );
    }
    // Chains of more than two masses: the masses below the frame last.
    let extra = r
        .response
        .rows
        .first()
        .map_or(0, |row| row.masses.len().saturating_sub(2));
    let mut header = format!(
        "{:>10}  {:>11} {:>8}  {:>11} {:>8}  {:>12} {:>8}",
        "f (Hz)", "|y_h/y_cat|", "deg", "|y_f/y_cat|", "deg", "|F/y_cat| N/m", "deg"
    );
    for k in 0..extra {
        let _ = write!(
            header,
            "  {:>11} {:>8}",
            format!("|y_{}/y_cat|", k + 3),
            "deg"
        );
    }
    let _ = writeln!(s, "{header}");
    for row in &r.response.rows {
        let _ = write!(
            s,
            "{:>10.4}  {:>11.4} {:>8.1}  {:>11.4} {:>8.1}  {:>13.1} {:>8.1}",
            row.frequency_hz,
            row.head.magnitude,
            row.head.phase_deg,
            row.frame.magnitude,
            row.frame.phase_deg,
            row.contact_force.magnitude,
            row.contact_force.phase_deg
        );
        for g in row.masses.iter().skip(2) {
            let _ = write!(s, "  {:>11.4} {:>8.1}", g.magnitude, g.phase_deg);
        }
        let _ = writeln!(s);
    }
    s
}

/// The response as CSV: frequency, then magnitude and phase of each
/// mass's displacement per catenary height (m/m) and of the contact force
/// per catenary height (N/m).
fn csv(r: &FrequencyResponse) -> anyhow::Result<String> {
    let extra = r
        .rows
        .first()
        .map_or(0, |row| row.masses.len().saturating_sub(2));
    let mut header: Vec<String> = [
        "frequency_Hz",
        "head_magnitude_m_per_m",
        "head_phase_deg",
        "frame_magnitude_m_per_m",
        "frame_phase_deg",
        "contact_force_magnitude_N_per_m",
        "contact_force_phase_deg",
    ]
    .map(String::from)
    .to_vec();
    for k in 0..extra {
        header.push(format!("mass_{}_magnitude_m_per_m", k + 3));
        header.push(format!("mass_{}_phase_deg", k + 3));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let rows = r.rows.iter().map(|row| {
        let mut v = vec![
            row.frequency_hz,
            row.head.magnitude,
            row.head.phase_deg,
            row.frame.magnitude,
            row.frame.phase_deg,
            row.contact_force.magnitude,
            row.contact_force.phase_deg,
        ];
        for g in row.masses.iter().skip(2) {
            v.extend([g.magnitude, g.phase_deg]);
        }
        v.into_iter().map(|x| x.to_string()).collect::<Vec<_>>()
    });
    super::csv_text(&header, rows)
}

/// The Bode figure ([`pancat_studies::figures::bode`], the drawing the
/// studies' Bode figures use): |F/y_cat| and the masses' |y/y_cat| in dB,
/// and the unwrapped phases, written by the CLI's safe writer.
fn bode_plot(r: &FreqReport, path: &Path) -> anyhow::Result<()> {
    let rows = &r.response.rows;
    if rows.len() < 2 {
        bail!("--plot needs at least two frequencies");
    }
    let bode = pancat_studies::figures::bode::freq_report_bode(r);
    let svg = pancat_studies::figures::bode::bode_svg(&bode)
        .map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    super::write_atomic(path, svg.as_bytes())
}
