//! `pancat studies` (being written).

/// Arguments of `pancat studies`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`pancat studies` is not implemented yet")
}
