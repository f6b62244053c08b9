//! `pancat optimize` (being written).

/// Arguments of `pancat optimize`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`pancat optimize` is not implemented yet")
}
