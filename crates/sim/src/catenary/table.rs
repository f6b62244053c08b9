//! The kept modes' contact-wire shapes, tabulated for the integrator, and
//! the block layout of modal arrays in the hot loop.
//!
//! Modal arrays are processed [`LANES`] modes at a time, in [`Block`]s
//! padded with zeros past the last kept mode; [`ShapeTable`] gives all N
//! shapes at a point in 4N multiply–adds by cubic Hermite interpolation,
//! whatever the number of sine terms M.

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

/// Modes are processed this many at a time (one vector register of f64 with AVX2).
pub const LANES: usize = 4;

/// `LANES` consecutive modes' values; modal arrays in the hot loop are
/// slices of blocks, padded with zeros past the last kept mode.
pub type Block = [f64; LANES];

/// Number of blocks that hold `n` modes.
pub fn blocks_for(n: usize) -> usize {
    n.div_ceil(LANES)
}

/// The contact-wire shapes φ_i(x) of the kept modes on a uniform grid, with
/// their slopes, for cubic Hermite interpolation.
///
/// The grid has 32·M cells (64 points per wavelength of the shortest sine
/// term), so the interpolation error is below (2π/64)⁴/384 ≈ 2.4·10⁻⁷ of a
/// mode's amplitude; evaluating all N modes at a point costs 4N
/// multiply-adds, whatever M is.
#[derive(Debug, Clone)]
pub struct ShapeTable {
    modes: usize,
    blocks: usize,
    cells: usize,
    step: f64,
    inv_step: f64,
    /// Row j: φ_0..φ_{N-1} at x_j, then h·φ'_0..h·φ'_{N-1}, each padded
    /// with zeros to whole blocks.
    data: Vec<f64>,
}

impl ShapeTable {
    /// The cell of `x` and its four Hermite weights.
    #[inline(always)]
    fn weights(&self, x: f64) -> (usize, [f64; 4]) {
        // x ≥ 0, so truncation is floor (and avoids a libm call).
        let u = (x * self.inv_step).max(0.0);
        let j = (u as usize).min(self.cells - 1);
        let s = u - j as f64;
        let s2 = s * s;
        let s3 = s2 * s;
        (
            j,
            [
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                -2.0 * s3 + 3.0 * s2,
                s3 - s2,
            ],
        )
    }

    /// Writes φ_i(x) of every kept mode into `out` (length N) and returns
    /// Σ φ_i(x)·z_i, the contact-wire displacement for modal displacements
    /// `z` (length N). `x` must lie in [0, L].
    #[inline]
    pub fn eval_dot(&self, x: f64, z: &[f64], out: &mut [f64]) -> f64 {
        self.eval(x, out);
        dot(&out[..self.modes], z)
    }

    /// Writes φ_i(x) of every kept mode into `out` (length N). `x` must lie in [0, L].
    pub fn eval(&self, x: f64, out: &mut [f64]) {
        let mut blocks = [[0.0; LANES]; 1];
        for (b, chunk) in out[..self.modes].chunks_mut(LANES).enumerate() {
            self.eval_range(x, b, &mut blocks);
            chunk.copy_from_slice(&blocks[0][..chunk.len()]);
        }
    }

    /// Writes φ_i(x) of every kept mode into `out`, in blocks (length
    /// [`ShapeTable::blocks`]; the padding comes out zero). `x` must lie in [0, L].
    #[inline(always)]
    pub fn eval_blocks(&self, x: f64, out: &mut [Block]) {
        self.eval_range(x, 0, out);
    }

    /// Blocks `first..first + out.len()` of the shapes at `x`.
    #[inline(always)]
    fn eval_range(&self, x: f64, first: usize, out: &mut [Block]) {
        let nb = self.blocks;
        let (j, [h00, h10, h01, h11]) = self.weights(x);
        let row = self.data[j * 2 * nb * LANES..(j + 2) * 2 * nb * LANES]
            .as_chunks::<LANES>()
            .0;
        let (p0, d0, p1, d1) = (
            &row[..nb],
            &row[nb..2 * nb],
            &row[2 * nb..3 * nb],
            &row[3 * nb..],
        );
        let m = out.len();
        let (p0, d0, p1, d1) = (
            &p0[first..first + m],
            &d0[first..first + m],
            &p1[first..first + m],
            &d1[first..first + m],
        );
        for b in 0..m {
            for l in 0..LANES {
                out[b][l] = h00 * p0[b][l] + h10 * d0[b][l] + h01 * p1[b][l] + h11 * d1[b][l];
            }
        }
    }

    /// φ_0..φ_{N-1} at grid node `j` (x = j·[`ShapeTable::step`]), exactly
    /// as tabulated.
    pub fn node(&self, j: usize) -> &[f64] {
        let width = 2 * self.blocks * LANES;
        &self.data[j * width..j * width + self.modes]
    }

    /// Number of grid cells (the nodes are 0..=cells).
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Grid spacing, m.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Number of blocks that hold the kept modes.
    pub fn blocks(&self) -> usize {
        self.blocks
    }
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

pub(crate) fn build_table(amplitudes: &DMatrix<f64>, m_terms: usize, length: f64) -> ShapeTable {
    use std::f64::consts::PI;
    let n = amplitudes.ncols();
    let nb = blocks_for(n);
    let np = nb * LANES;
    let cells = 32 * m_terms.max(4);
    let step = length / cells as f64;
    // The contact-wire amplitudes, one row per mode, padded with zero rows.
    let mut b = zeros(np, m_terms);
    b.rows_mut(0, n)
        .copy_from(&amplitudes.rows(m_terms, m_terms).transpose());
    // Columns 2j and 2j + 1 of `grid`: sin(mπx_j/L) and
    // h·(mπ/L)·cos(mπx_j/L), m = 1..M, so that the product's columns are
    // the table's rows. A chunk of grid points at a time keeps the
    // scratch small (no large temporary to allocate and page in).
    //
    // The angles mπx_j/L = π(m·j)/cells are multiples of π/cells, so every
    // sine and cosine needed is an entry of one period of sin(πk/cells),
    // itself built by symmetry from a quarter wave of `sin` calls: exact
    // to rounding, and a look-up per value.
    let period = 2 * cells;
    let quarter: Vec<f64> = (0..=cells / 2)
        .map(|i| (PI * i as f64 / cells as f64).sin())
        .collect();
    let wave: Vec<f64> = (0..period)
        .map(|k| {
            let (r, sign) = if k < cells {
                (k, 1.0)
            } else {
                (k - cells, -1.0)
            };
            sign * quarter[r.min(cells - r)]
        })
        .collect();
    let k_step: Vec<f64> = (1..=m_terms)
        .map(|m| m as f64 * PI / length * step)
        .collect();
    const CHUNK: usize = 128;
    let mut grid = zeros(m_terms, 2 * CHUNK);
    let mut table = zeros(np, 2 * (cells + 1));
    for first in (0..=cells).step_by(CHUNK) {
        let points = (cells + 1 - first).min(CHUNK);
        for (jj, col) in grid
            .as_mut_slice()
            .chunks_exact_mut(2 * m_terms)
            .take(points)
            .enumerate()
        {
            let j = first + jj;
            let (sines, slopes) = col.split_at_mut(m_terms);
            // k = m·j and m·j + cells/2 (the cosine), kept modulo the period.
            let (mut ks, mut kc) = (j % period, (j + cells / 2) % period);
            for ((s, d), k) in sines.iter_mut().zip(slopes.iter_mut()).zip(&k_step) {
                *s = wave[ks];
                *d = k * wave[kc];
                ks += j;
                kc += j;
                while ks >= period {
                    ks -= period;
                }
                while kc >= period {
                    kc -= period;
                }
            }
        }
        table
            .columns_mut(2 * first, 2 * points)
            .gemm(1.0, &b, &grid.columns(0, 2 * points), 0.0);
    }
    ShapeTable {
        modes: n,
        blocks: nb,
        cells,
        step,
        inv_step: 1.0 / step,
        data: table.data.into(),
    }
}
