//! With feature `sdp`, clarabel's PSD cone calls BLAS/LAPACK through the
//! `blas`/`lapack` crates, which only declare the symbols. They are taken
//! from the system OpenBLAS (Debian: `libopenblas-dev`), linked dynamically;
//! set `PANCAT_BLAS_LIB` to link another library (e.g. `blas` + `lapack`
//! as `PANCAT_BLAS_LIB=lapack,blas`).
fn main() {
    println!("cargo:rerun-if-env-changed=PANCAT_BLAS_LIB");
    if std::env::var_os("CARGO_FEATURE_SDP").is_none() {
        return;
    }
    let libs = std::env::var("PANCAT_BLAS_LIB").unwrap_or_else(|_| "openblas".to_string());
    for lib in libs.split(',').map(str::trim).filter(|l| !l.is_empty()) {
        println!("cargo:rustc-link-lib=dylib={lib}");
    }
}
