//! `pancat lqr` (being written).

/// Arguments of `pancat lqr`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`pancat lqr` is not implemented yet")
}
