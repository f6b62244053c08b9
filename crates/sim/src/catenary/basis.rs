//! The kept modes' contact-wire shapes as sine series ([`ContactBasis`]),
//! evaluated exactly wherever the integrator needs them, and the block
//! layout of modal arrays in the hot loop.
//!
//! Modal arrays are processed [`LANES`] modes at a time, in [`Block`]s
//! padded with zeros past the last kept mode. A mode's contact-wire shape is
//! φ_i(x) = Σ_m B_mi sin(mπx/L) (M terms); [`ContactBasis`] evaluates all N
//! of them at a group of points in M·N multiply–adds per point, with the
//! sines from a rotation recurrence (started, and re-seeded every
//! [`RESEED`] terms, from fdlibm's polynomials for sine and cosine, a
//! group's points side by side), so
//! the values are those of the series to rounding (about 1e-15 of a mode's
//! amplitude) — no interpolation. The integrator evaluates them once per
//! point of a run's path ([`crate::path`]). Where the layout's symmetries
//! leave each shape with a few of the terms (the others' coefficients exact
//! zeros: a symmetric layout's parity, equal spans' classes), each is
//! summed over its own terms only ([`GATHER_COST`]): the same bits, in a
//! fraction of the multiply–adds (a third at the baseline's M = 20).

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use crate::arith::{MulAdd, Plain};

mod kernels;
#[cfg(target_arch = "x86_64")]
use kernels::{column_avx2, sines_avx2};
use kernels::{group_sums, sin_cos, sines_plain};

/// Modes are processed this many at a time (one vector register of f64 with AVX2).
pub const LANES: usize = 4;

/// `LANES` consecutive modes' values; modal arrays in the hot loop are
/// slices of blocks, padded with zeros past the last kept mode.
pub type Block = [f64; LANES];

/// Storage of the modal arrays the hot loops read, starting on a cache
/// line (64 bytes), so that no block (32 bytes) straddles two lines: the
/// processor takes two loads for a load that straddles lines, and the
/// allocator gives plain vectors 16-byte alignment only, so that half the
/// blocks of a plain vector may straddle (measured: a step at M = 100 15 %
/// slower).
pub type Aligned<T> = aligned_vec::AVec<T, aligned_vec::ConstAlign<64>>;

/// `n` copies of `v` in [`Aligned`] storage.
pub fn aligned<T: Clone>(v: T, n: usize) -> Aligned<T> {
    aligned_vec::avec![[64]| v; n]
}

/// Number of blocks that hold `n` modes.
pub fn blocks_for(n: usize) -> usize {
    n.div_ceil(LANES)
}

/// Points evaluated together by [`ContactBasis::eval_group`] (each point's
/// sums are its own, so a point's values do not depend on its group).
pub const GROUP: usize = 8;

/// Sine terms up to which the path takes two groups of points at a time
/// ([`ContactBasis::eval_points`]): their sines (M × 16 values, 16 KiB at
/// 128 terms) then stay in the first-level cache beside the coefficients
/// each column streams. Measured on an AMD EPYC (Zen 3, 32 KiB L1d;
/// alternating runs): a 3-s baseline path at M = 20 14 % faster in pairs,
/// M = 100 2 %, M = 400 7 % slower.
pub const PAIRS_UP_TO: usize = 128;

/// What regrouping one block of sums and gathering one back costs, in
/// terms of a block's sum (per point): the shapes are summed over their
/// own terms only (`SupportLayout`) where that saves more terms than
/// this many per regrouped and per output block (measured on an AMD EPYC,
/// alternating runs of a 3-s baseline path: the parity layout alone at
/// M = 20, 60 of 100 block-terms with 6 regrouped and 5 output blocks, was
/// as fast as the whole sums).
pub const GATHER_COST: usize = 4;

/// The sine recurrence restarts from `sin_cos` every this many terms.
pub const RESEED: usize = 64;

/// The kept modes' contact-wire sine coefficients, laid out for evaluating
/// all their shapes at a point at once; with a pre-sag, the static
/// contact-wire shape as one more column (the last block's first lane).
#[derive(Debug, Clone)]
pub struct ContactBasis {
    m_terms: usize,
    length: f64,
    modes: usize,
    /// Blocks per point: the kept modes', plus one with the static shape.
    width: usize,
    with_rest: bool,
    /// Block column b, term m at `cols[b * m_terms + m]`.
    cols: Aligned<Block>,
    /// The same columns regrouped by their terms, where their exact zeros
    /// save enough of the sums ([`GATHER_COST`]).
    support: Option<SupportLayout>,
}

/// Where the layout's symmetries split the eigenproblem into blocks
/// (`super::eigen::decoupled_blocks`: the two parities of a layout
/// symmetric about midspan, and within them the classes of equal spans),
/// each shape has the terms of its block only, the others' coefficients
/// exact zeros. Then the columns with the same terms (the support) are
/// regrouped into blocks of their own, and each block is summed over its
/// support only: the baseline at M = 20 has supports of 7 terms and of 1
/// (of 20). Skipping exact zeros leaves every sum's bits as they were (a
/// product with 0 adds ±0, which changes no sum; the terms are added in
/// the same order), so the values are those of the full sums; they are
/// gathered back into the modes' blocks.
#[derive(Debug, Clone)]
struct SupportLayout {
    /// Per regrouped block: where its coefficients and terms start in
    /// `cols` and `terms`, and how many terms it has.
    blocks: Vec<(usize, usize)>,
    /// The regrouped blocks' coefficients, term by term.
    cols: Aligned<Block>,
    /// Each of those coefficients' term (m from 0, ascending within a
    /// block; below M).
    terms: Vec<usize>,
    /// Per output value (block b, lane l at b·LANES + l), where its first
    /// point's value is in the regrouped sums (point p's is `p·LANES`
    /// further); the padding's point to the zeros after the sums. Every
    /// entry is below `blocks.len()·GROUP·LANES + LANES` (checked when
    /// the layout is made), so point p < GROUP's is inside the sums and
    /// their group of zeros, `(blocks.len() + 1)·GROUP·LANES` values.
    gather: Vec<usize>,
}

impl SupportLayout {
    /// From the columns (each `m_terms` coefficients; `None` past the
    /// last), where it saves more than it costs ([`GATHER_COST`]).
    fn new(columns: &[Option<Vec<f64>>], m_terms: usize) -> Option<Self> {
        // Columns by their support, in the order of its first appearance.
        let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for (slot, c) in columns.iter().enumerate() {
            let Some(c) = c else { continue };
            let support: Vec<usize> = (0..m_terms).filter(|&t| c[t] != 0.0).collect();
            match groups.iter_mut().find(|(s, _)| *s == support) {
                Some((_, slots)) => slots.push(slot),
                None => groups.push((support, vec![slot])),
            }
        }
        // Blocks of LANES columns of one support; the partial blocks left
        // packed together (first fit, the fullest first), each summed over
        // the union of its columns' supports: never more terms than apart,
        // and fewer blocks to regroup.
        let mut blocks: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        let mut partial = Vec::new();
        for (support, slots) in groups {
            for chunk in slots.chunks(LANES) {
                if chunk.len() == LANES {
                    blocks.push((support.clone(), chunk.to_vec()));
                } else {
                    partial.push((support.clone(), chunk.to_vec()));
                }
            }
        }
        partial.sort_by_key(|(_, slots)| std::cmp::Reverse(slots.len()));
        let packed_from = blocks.len();
        for (support, slots) in partial {
            match blocks[packed_from..]
                .iter_mut()
                .find(|(_, s)| s.len() + slots.len() <= LANES)
            {
                Some((union, s)) => {
                    union.extend(support);
                    union.sort_unstable();
                    union.dedup();
                    s.extend(slots);
                }
                None => blocks.push((support, slots)),
            }
        }
        let cost: usize = blocks.iter().map(|(support, _)| support.len()).sum();
        let width = columns.len().div_ceil(LANES);
        if cost + GATHER_COST * (blocks.len() + width) >= width * m_terms {
            return None;
        }
        let mut layout = SupportLayout {
            blocks: Vec::new(),
            cols: aligned([0.0; LANES], 0),
            terms: Vec::new(),
            gather: vec![blocks.len() * GROUP * LANES; columns.len()],
        };
        for (vb, (support, slots)) in blocks.iter().enumerate() {
            // The kernel's bounds check takes the last term as the largest.
            assert!(support.windows(2).all(|w| w[0] < w[1]));
            layout.blocks.push((layout.cols.len(), support.len()));
            for &t in support {
                let mut block = [0.0; LANES];
                for (l, &slot) in slots.iter().enumerate() {
                    block[l] = columns[slot].as_ref().map_or(0.0, |c| c[t]);
                }
                layout.cols.push(block);
                layout.terms.push(t);
            }
            for (l, &slot) in slots.iter().enumerate() {
                layout.gather[slot] = vb * GROUP * LANES + l;
            }
        }
        let end = layout.blocks.len() * GROUP * LANES + LANES;
        assert!(layout.gather.iter().all(|&g| g < end));
        Some(layout)
    }
}

impl ContactBasis {
    /// From the mass-normalised amplitudes (column i: the messenger's M
    /// terms, then the contact wire's) and, with a pre-sag, the static
    /// contact-wire terms.
    pub(crate) fn new(
        amplitudes: &DMatrix<f64>,
        m_terms: usize,
        length: f64,
        rest: Option<&[f64]>,
    ) -> Self {
        let modes = amplitudes.ncols();
        let nb = blocks_for(modes);
        let width = nb + usize::from(rest.is_some());
        let mut cols = aligned([0.0; LANES], width * m_terms);
        for i in 0..modes {
            for m in 0..m_terms {
                cols[(i / LANES) * m_terms + m][i % LANES] = amplitudes[(m_terms + m, i)];
            }
        }
        if let Some(r) = rest {
            for m in 0..m_terms {
                cols[nb * m_terms + m][0] = r[m];
            }
        }
        // Every output value's coefficients (None: padding).
        let columns: Vec<Option<Vec<f64>>> = (0..width * LANES)
            .map(|slot| {
                let (b, l) = (slot / LANES, slot % LANES);
                let used = if rest.is_some() && b == nb {
                    l == 0
                } else {
                    b * LANES + l < modes
                };
                used.then(|| (0..m_terms).map(|m| cols[b * m_terms + m][l]).collect())
            })
            .collect();
        ContactBasis {
            m_terms,
            length,
            modes,
            width,
            with_rest: rest.is_some(),
            cols,
            support: SupportLayout::new(&columns, m_terms),
        }
    }

    /// Blocks per evaluated point: the kept modes' shapes, then (with a
    /// pre-sag) one block whose first lane is the static displacement.
    #[inline(always)]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Blocks holding the kept modes' shapes (the static block after them).
    #[inline(always)]
    pub fn mode_blocks(&self) -> usize {
        blocks_for(self.modes)
    }

    /// Whether the shapes are summed over their supports ([`SupportLayout`]).
    #[cfg(test)]
    pub(crate) fn has_support_layout(&self) -> bool {
        self.support.is_some()
    }

    /// Whether each point's last block holds the static shape.
    #[inline(always)]
    pub fn with_rest(&self) -> bool {
        self.with_rest
    }

    /// Scratch length [`ContactBasis::eval_group`] and
    /// [`ContactBasis::eval_points`] need.
    pub fn scratch_len(&self) -> usize {
        // Two groups' sines, then with the support layout its sums and a
        // group's zeros.
        let regrouped = self.support.as_ref().map_or(0, |p| p.blocks.len() + 1);
        self.m_terms * 2 * GROUP + regrouped * GROUP * LANES
    }

    /// The angles θ = πx/L of up to `N` points `xs` (m, in [0, L])
    /// and their sines and cosines; a group's padding past them θ = 0,
    /// whose sines stay exactly 0 through the recurrence and the re-seeds,
    /// so that every copy of a group's values is a whole group's (fixed
    /// length, no call to memcpy).
    #[inline(always)]
    fn seeds<F: MulAdd, const N: usize>(&self, xs: &[f64]) -> [[f64; N]; 3] {
        let mut theta = [0.0; N];
        let (mut s1, mut c1) = ([0.0; N], [1.0; N]);
        for (p, &x) in xs.iter().take(N).enumerate() {
            theta[p] = std::f64::consts::PI * x / self.length;
        }
        for p in 0..N {
            (s1[p], c1[p]) = sin_cos::<F>(theta[p]);
        }
        [theta, s1, c1]
    }

    /// The shapes at up to [`GROUP`] points `xs` (m, in [0, L]): point j's
    /// [`ContactBasis::width`] blocks at `out[j * width..]`; `sines` is
    /// scratch of [`ContactBasis::scratch_len`]. M·N multiply–adds per
    /// point; allocation-free.
    #[inline(always)]
    pub fn eval_group<F: MulAdd>(&self, xs: &[f64], sines: &mut [f64], out: &mut [Block]) {
        let (mt, w) = (self.m_terms, self.width);
        let np = xs.len().min(GROUP);
        let (sines, regrouped) = sines.split_at_mut(mt * GROUP);
        // The points' recurrences side by side (independent chains, so they
        // pipeline); each point's arithmetic is its own.
        let [theta, s1, c1] = self.seeds::<F, GROUP>(xs);
        #[cfg(target_arch = "x86_64")]
        if F::FUSED {
            // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
            unsafe { sines_avx2(&theta, &s1, &c1, sines) };
        } else {
            sines_plain::<F>(&theta, &s1, &c1, sines);
        }
        #[cfg(not(target_arch = "x86_64"))]
        sines_plain::<F>(&theta, &s1, &c1, sines);
        self.sums::<F>(sines, 1, regrouped, &mut out[..np * w]);
    }

    /// Two whole groups' shapes (points `xs`, layout of
    /// [`ContactBasis::eval_group`]), their sines side by side: the same
    /// operations on each point as `eval_group`, so the same bits.
    ///
    /// # Safety
    /// The processor must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn eval_pair(&self, xs: &[f64], sines: &mut [f64], out: &mut [Block]) {
        type Fused = crate::arith::Fused;
        let (mt, w) = (self.m_terms, self.width);
        let (sines, regrouped) = sines.split_at_mut(mt * 2 * GROUP);
        let [theta, s1, c1] = self.seeds::<Fused, { 2 * GROUP }>(xs);
        // SAFETY: the caller's processor has AVX2.
        unsafe { sines_avx2(&theta, &s1, &c1, sines) };
        let (first, second) = out[..2 * GROUP * w].split_at_mut(GROUP * w);
        self.sums::<Fused>(sines, 2, regrouped, first);
        self.sums::<Fused>(&sines[GROUP..], 2, regrouped, second);
    }

    /// A group's shapes into `out` (its points' blocks, `out.len() / width`
    /// points) from its sines `sines` (term m's at `m·spread·GROUP + p`);
    /// `regrouped` is the support layout's scratch.
    #[inline(always)]
    fn sums<F: MulAdd>(
        &self,
        sines: &[f64],
        spread: usize,
        regrouped: &mut [f64],
        out: &mut [Block],
    ) {
        let (mt, w) = (self.m_terms, self.width);
        let np = out.len() / w;
        if let Some(pl) = &self.support {
            let nvb = pl.blocks.len();
            let regrouped = &mut regrouped[..(nvb + 1) * GROUP * LANES];
            let (sums, zeros) = regrouped.split_at_mut(nvb * GROUP * LANES);
            let (groups, _) = sums.as_chunks_mut::<{ GROUP * LANES }>();
            for (&(start, len), acc) in pl.blocks.iter().zip(groups) {
                let col = &pl.cols[start..start + len];
                let terms = &pl.terms[start..start + len];
                let (acc, _) = acc.as_chunks_mut::<LANES>();
                let acc: &mut [Block; GROUP] = acc.try_into().unwrap();
                group_sums::<F>(col, |t| terms[t] * spread * GROUP, sines, acc);
            }
            zeros.fill(0.0);
            // Block by block (one wide store of four gathered values, not
            // four narrow ones), unchecked: the layout's bound on its
            // indices (`SupportLayout::gather`) keeps them in `r`.
            let gather = &pl.gather[..w * LANES];
            for p in 0..np.min(GROUP) {
                let r = &regrouped[p * LANES..];
                for (blk, g) in out[p * w..(p + 1) * w]
                    .iter_mut()
                    .zip(gather.chunks_exact(LANES))
                {
                    // SAFETY: g[l] < (nvb + 1)·GROUP·LANES − (GROUP − 1)·LANES
                    // ≤ r.len(), as p < GROUP.
                    *blk = unsafe {
                        [
                            *r.get_unchecked(g[0]),
                            *r.get_unchecked(g[1]),
                            *r.get_unchecked(g[2]),
                            *r.get_unchecked(g[3]),
                        ]
                    };
                }
            }
            return;
        }
        for b in 0..w {
            let col = &self.cols[b * mt..(b + 1) * mt];
            #[cfg(target_arch = "x86_64")]
            if F::FUSED {
                // Straight into the points' blocks.
                // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
                unsafe { column_avx2(col, sines, spread, &mut out[b..], w, np) };
                continue;
            }
            let mut acc = [[0.0; LANES]; GROUP];
            group_sums::<F>(col, |t| t * spread * GROUP, sines, &mut acc);
            for p in 0..np {
                out[p * w + b] = acc[p];
            }
        }
    }

    /// [`ContactBasis::eval_group`] over any number of points (fused and up
    /// to [`PAIRS_UP_TO`] terms: two groups at a time,
    /// their sines side by side).
    #[inline(always)]
    pub fn eval_points<F: MulAdd>(&self, xs: &[f64], sines: &mut [f64], out: &mut [Block]) {
        let w = self.width;
        for (g, chunk) in xs.chunks(2 * GROUP).enumerate() {
            let out = &mut out[g * 2 * GROUP * w..];
            #[cfg(target_arch = "x86_64")]
            if F::FUSED && chunk.len() == 2 * GROUP && self.m_terms <= PAIRS_UP_TO {
                // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
                unsafe { self.eval_pair(chunk, sines, out) };
                continue;
            }
            for (h, half) in chunk.chunks(GROUP).enumerate() {
                self.eval_group::<F>(half, sines, &mut out[h * GROUP * w..]);
            }
        }
    }

    /// [`ContactBasis::eval_group`] at the single point `x`, fused where the
    /// processor has FMA ([`crate::arith`]): the values the integrator uses
    /// on this processor. Allocation-free.
    pub fn eval_at(&self, x: f64, sines: &mut [f64], out: &mut [Block]) {
        if crate::arith::has_fma() {
            // SAFETY: the processor has what `eval_fused` is compiled for.
            unsafe { eval_fused(self, x, sines, out) };
        } else {
            self.eval_group::<Plain>(&[x], sines, out);
        }
    }

    /// Every kept mode's shape at `x` (m per unit modal displacement) and,
    /// with a pre-sag, the static displacement there (m; else 0): the
    /// values the integrator uses, on this processor. Allocates; not for
    /// the hot loop.
    pub fn at(&self, x: f64) -> (Vec<f64>, f64) {
        let mut sines = vec![0.0; self.scratch_len()];
        let mut out = vec![[0.0; LANES]; self.width];
        self.eval_at(x, &mut sines, &mut out);
        let phi = out.as_flattened()[..self.modes].to_vec();
        let rest = if self.with_rest {
            out[self.width - 1][0]
        } else {
            0.0
        };
        (phi, rest)
    }

    /// max over x of Σφ_i(x)² (1/kg: the wire's largest inverse effective
    /// mass at a point), over the grid x_j = jL/(32M), j = 0..=32M.
    ///
    /// With s_m = sin(mθ), θ = πx/L, and mode i's contact-wire terms
    /// B_mi, Σ_i φ_i² = Σ_i Σ_m Σ_n B_mi B_ni s_m s_n is the cosine series
    /// Σ_k a_k cos(kθ), k = 0..2M (sin(mθ) sin(nθ) = ½(cos((m − n)θ) −
    /// cos((m + n)θ))), each mode's products taken over its nonzero terms
    /// only (a symmetric layout's or equal spans' modes have a few: the
    /// long section's at M = 1500 about 75); the series is evaluated at the
    /// grid's nodes by `grid_max`.
    pub fn max_sum_of_squares(&self, amplitudes: &DMatrix<f64>) -> f64 {
        let mt = self.m_terms;
        let mut a = vec![0.0; 2 * mt + 1];
        let mut support = Vec::with_capacity(mt);
        for column in amplitudes.column_iter() {
            let b = &column.as_slice()[mt..2 * mt];
            support.clear();
            support.extend((0..mt).filter(|&m| b[m] != 0.0));
            for &m in &support {
                for &n in &support {
                    // Terms m + 1 and n + 1.
                    let v = 0.5 * b[m] * b[n];
                    a[m.abs_diff(n)] += v;
                    a[m + n + 2] -= v;
                }
            }
        }
        grid_max(&a, 32 * mt.max(4))
    }
}

/// Series of more terms than this are evaluated on the grid by a DCT
/// ([`grid_values_by_dct`]) instead of term by term.
const DCT_FROM: usize = 129;

/// Σ_k a_k cos(πkj/cells), j = 0..=cells (`a.len()` ≤ cells), by the
/// type-1 DCT of rustdct (an FFT of 2·cells points: O(cells·log cells),
/// against (cells + 1)·`a.len()` term by term; equal to rounding, the
/// test `grid_max_by_dct_is_the_sums_to_rounding`).
fn grid_values_by_dct(a: &[f64], cells: usize) -> Vec<f64> {
    // rustdct's DCT-I of x_0..x_cells: ½(x_0 + (−1)^j x_cells) +
    // Σ_{0<k<cells} x_k cos(πkj/cells); here x_cells = 0 and x_0 = 2a_0.
    let mut x = vec![0.0; cells + 1];
    x[..a.len()].copy_from_slice(a);
    x[0] *= 2.0;
    rustdct::DctPlanner::new()
        .plan_dct1(cells + 1)
        .process_dct1(&mut x);
    x
}

/// One period of cos(πr/cells), r = 0..2·cells, by the path's
/// branch-free kernel (within an ulp of the library's `cos`, and several
/// times faster: the library's was a fortieth of a whole M = 20 run).
fn cosine_wave(cells: usize) -> Vec<f64> {
    (0..2 * cells)
        .map(|r| kernels::sin_cos::<Plain>(std::f64::consts::PI * r as f64 / cells as f64).1)
        .collect()
}

/// max(0, max over j = 0..=cells of Σ_k a_k cos(πkj/cells)): term by
/// term, the cosines from one period ([`cosine_wave`]), or from
/// [`DCT_FROM`] terms by [`grid_values_by_dct`].
fn grid_max(a: &[f64], cells: usize) -> f64 {
    if a.len() >= DCT_FROM && a.len() <= cells {
        return grid_values_by_dct(a, cells).into_iter().fold(0.0, f64::max);
    }
    let period = 2 * cells;
    let wave = cosine_wave(cells);
    let mut best = 0.0f64;
    // Four nodes at a time: their sums are independent chains, which
    // pipeline (each node's terms are still added in order).
    const NODES: usize = 4;
    for j0 in (0..=cells).step_by(NODES) {
        let n = (cells + 1 - j0).min(NODES);
        // (Past the last node: the last node again.)
        let js: [usize; NODES] = std::array::from_fn(|i| j0 + i.min(n - 1));
        let mut r = [0usize; NODES];
        let mut f = [0.0; NODES];
        for ak in a {
            for i in 0..NODES {
                f[i] += ak * wave[r[i]];
                // r + j < period + cells < 2·period: one subtraction is
                // the remainder.
                r[i] += js[i];
                if r[i] >= period {
                    r[i] -= period;
                }
            }
        }
        for &fi in &f[..n] {
            best = best.max(fi);
        }
    }
    best
}

/// [`ContactBasis::eval_group`] at one point, fused.
///
/// # Safety
/// The processor must have what [`crate::arith::has_fma`] checks.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
unsafe fn eval_fused(basis: &ContactBasis, x: f64, sines: &mut [f64], out: &mut [Block]) {
    basis.eval_group::<crate::arith::Fused>(&[x], sines, out);
}

/// Σ a_i b_i over blocks, lane by lane, then the lanes in a fixed order:
/// the same operations, in the same order, as [`dot`] on the unpadded
/// slices (the padding adds exact zeros).
#[inline(always)]
pub fn dot_blocks(a: &[Block], b: &[Block]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; LANES];
    for i in 0..n {
        for k in 0..LANES {
            acc[k] += a[i][k] * b[i][k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Σ a_i b_i with four partial sums (breaks the dependency chain of the
/// additions; the order is fixed, so results are reproducible).
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    for k in 0..ra.len() {
        acc[k] += ra[k] * rb[k];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// An `rows` × `cols` matrix of zeros (from zeroed memory: nalgebra's
/// `zeros` fills element by element, several times slower).
pub(crate) fn zeros(rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_vec(rows, cols, vec![0.0; rows * cols])
}

#[cfg(test)]
mod tests;
