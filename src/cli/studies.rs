//! `pancat run` and `pancat list` (being written).

/// Arguments of `pancat run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {}

/// Arguments of `pancat list`.
#[derive(Debug, clap::Args)]
pub struct ListArgs {}

/// Runs studies.
pub fn run(_args: RunArgs) -> anyhow::Result<()> {
    anyhow::bail!("`pancat run` is not implemented yet")
}

/// Lists studies.
pub fn list(_args: ListArgs) -> anyhow::Result<()> {
    anyhow::bail!("`pancat list` is not implemented yet")
}
