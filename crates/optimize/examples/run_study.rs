//! Runs an optimisation file and prints its report (for use without the
//! `pancat` binary):
//! `cargo run --release -p pancat-optimize --example run_study -- FILE.json [--markdown|--json] [--history OUT.csv]`.

use pancat_optimize::progress::TerminalProgress;
use pancat_optimize::Study;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: run_study OPTIMISATION.json [--markdown|--json] [--history OUT.csv]")?;
    let study = Study::from_file(path.as_ref())?;
    let outcome = study.run(&TerminalProgress::new(false))?;
    if let Some(i) = args.iter().position(|a| a == "--history") {
        let out = args.get(i + 1).ok_or("--history needs a file")?;
        std::fs::write(out, outcome.history_csv())?;
    }
    if args.iter().any(|a| a == "--markdown") {
        print!("{}", outcome.report.to_markdown());
    } else if args.iter().any(|a| a == "--json") {
        println!("{}", serde_json::to_string_pretty(&outcome.report)?);
    } else {
        print!("{}", outcome.report.to_text());
    }
    Ok(())
}
