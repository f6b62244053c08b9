//! `pancat freq` (being written).

/// Arguments of `pancat freq`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`pancat freq` is not implemented yet")
}
