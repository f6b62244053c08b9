//! The model revision: a number that changes whenever the model's numbers
//! change, so that anything computed by an older model (a study's cache
//! of finished points) can be recognised as stale.
//!
//! `crates/sim/tests/revision.rs` computes a digest of the full histories
//! of the thesis systems (the bits of every sample, FNV-1a) and checks it
//! against the last entry of [`MODEL_DIGESTS`], whose revision must be
//! [`MODEL_REVISION`]. A change to the physics or the numerics that moves
//! any number fails that test until a new entry `(MODEL_REVISION + 1,
//! new digest)` is appended and [`MODEL_REVISION`] is bumped; the commit
//! then says which numbers moved (and `results/` is regenerated).

/// The revision of the model's numbers (see the module docs).
pub const MODEL_REVISION: u32 = 8;

/// Every revision with the digest of its histories, oldest first; the last
/// entry is the current model ([`MODEL_REVISION`]). Digests are those of
/// an x86-64 Linux build on a processor with FMA (the test says how to
/// refresh them; it is skipped on processors without FMA, whose fused
/// multiply–adds round differently: [`crate::arith`]). Revision 2: exact
/// mode shapes along the path instead of interpolated ones, fused
/// multiply–adds, one pass over the modes per step, faer's eigen-solver
/// (issue 15). Revision 3: the pantograph's accelerations as net force
/// times 1/m instead of net force / m, and the series joint's rate as
/// (K_sf / B_sf)·Δy instead of K_sf·Δy / B_sf (last-bit changes; issue
/// 15); its digest also covers the ideal, active and three-mass systems.
/// Revision 4: RK4's step on the modes in closed form
/// (`integrator/propagator.rs`: the same method, rounding-level
/// changes; issue 15). Revision 5: each stage's wire height from one dot
/// product of the shapes with the stage's displacement in closed form,
/// instead of its moments (four sums per pantograph and step, not eight;
/// rounding-level changes; issue 15). Revision 6: the closed form's
/// forcing weights from the stages' displacement coefficients (W_1 e₂'s
/// first entry h/6 S4ZD, W_2 e₂'s h/3 S3ZD, W_3 e₂'s second 2/3 S3ZD) on
/// the stage forces scaled once per step, eight coefficients per mode
/// instead of eleven (rounding-level changes; issue 15). Revision 7: the
/// seeds of the path's sine recurrence (a point's sin(πx/L) and cos(πx/L),
/// and from 65 sine terms the re-seeds) from fdlibm's polynomials, a
/// group's points side by side, instead of the library's `sin_cos` one
/// point at a time (within an ulp of it; rounding-level changes; issue
/// 15). Revision 8: the eigenproblem solved on every independent block
/// that the layout's symmetries leave (the classes of equal spans within
/// each parity), not on the two parity blocks only, so that mode shapes
/// are exact zeros outside their block instead of rounding there
/// (rounding-level changes; issue 15).
pub const MODEL_DIGESTS: &[(u32, u64)] = &[
    (1, 0xbb43_c968_9f66_7859),
    (2, 0x1800_a60d_1097_9776),
    (3, 0xcc2b_536c_ca6a_fa41),
    (4, 0x98ff_e0e0_63f3_93ef),
    (5, 0xc398_8478_64af_98ec),
    (6, 0xac59_6b1b_01da_f31f),
    (7, 0x05c0_9618_fb27_ccc4),
    (8, 0xbcbc_4d45_084b_1830),
];
