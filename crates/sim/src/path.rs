//! The kept modes' contact-wire shapes at the points a run visits.
//!
//! At constant speed every pantograph's position at every RK4 stage is
//! known before the run: at step k (t = k·h) the stages sit at t, t + h/2
//! (twice) and t + h. Numbering these half-step points j = 0..=2·steps
//! (point 2k at k·h, point 2k + 1 at k·h + h/2), a run needs the shapes at
//! each point once, and the integrator streams them instead of evaluating
//! them at every stage. They are the sine series evaluated exactly
//! ([`crate::catenary::ContactBasis`]), so a run's modal forces and wire heights carry no
//! interpolation error.
//!
//! A path up to [`PATH_BYTES`] is evaluated whole and kept in its modes'
//! cache ([`PathCache`], up to [`CACHE_BYTES`]), so every system built on
//! the same modes at the same speed, time step, duration and start
//! positions (an optimisation's evaluations) shares it. A longer path is
//! evaluated [`CHUNK`] half-steps at a time as the run proceeds, so memory
//! stays bounded. Either way a point's values are the same bits (each
//! point's sums are its own).

use std::sync::{Arc, Mutex};

use crate::arith::MulAdd;
use crate::catenary::basis::{aligned, Aligned, Block, LANES};
use crate::system::System;

/// A run's path is evaluated whole (and cached) up to this size, bytes.
pub const PATH_BYTES: usize = 64 << 20;

/// The paths kept per set of modes, bytes in all (oldest evicted first).
pub const CACHE_BYTES: usize = 256 << 20;

/// Half-steps evaluated at a time for a path longer than [`PATH_BYTES`].
pub const CHUNK: usize = 256;

/// Time of half-step point `j` for time step `dt`, s: the times the
/// integrator's stages are at (k·h and k·h + h/2).
#[inline(always)]
pub fn point_time(j: usize, dt: f64) -> f64 {
    let t = (j / 2) as f64 * dt;
    if j % 2 == 1 {
        t + 0.5 * dt
    } else {
        t
    }
}

/// What a path depends on besides the modes.
#[derive(Debug, Clone, PartialEq, Eq)]
struct PathKey {
    starts: Vec<u64>,
    speed: u64,
    dt: u64,
    steps: usize,
}

impl PathKey {
    /// Whether this is `sys`'s key (allocation-free).
    fn is_of(&self, sys: &System) -> bool {
        self.speed == sys.speed.to_bits()
            && self.dt == sys.time_step.to_bits()
            && self.steps == sys.steps
            && self.starts.len() == sys.pantographs.len()
            && self
                .starts
                .iter()
                .zip(&sys.pantographs)
                .all(|(s, p)| *s == p.start_position.to_bits())
    }

    fn of(sys: &System) -> Self {
        PathKey {
            starts: sys
                .pantographs
                .iter()
                .map(|p| p.start_position.to_bits())
                .collect(),
            speed: sys.speed.to_bits(),
            dt: sys.time_step.to_bits(),
            steps: sys.steps,
        }
    }
}

/// The shapes at every point of a run's path: point j, pantograph p at
/// blocks `(j·P + p)·width ..` ([`crate::catenary::ContactBasis::width`] blocks each; the
/// position clamped to the catenary, so a pantograph off it gets the end
/// values 0 — it is not in contact there anyway).
#[derive(Debug)]
pub struct PathShapes {
    key: PathKey,
    data: Aligned<Block>,
    /// With one pantograph, each step's products of shapes alone and with
    /// the modes' sag terms (the one-pass step's φm·φ1, φe·(cφ1), φe·φm,
    /// φm·s3, φe·s4: `integrator/onepass.rs`), summed as the step's pass
    /// would sum them; empty otherwise.
    cross: Vec<[f64; 5]>,
    /// With two pantographs, each step's sixteen such products
    /// (`integrator::onepass::two_shape_products`, where the processor
    /// has FMA); empty otherwise.
    cross_two: Vec<[f64; 16]>,
}

impl PathShapes {
    /// Every point's shapes (layout above).
    #[inline(always)]
    pub(crate) fn data(&self) -> &[Block] {
        &self.data
    }

    /// Step k's products of shapes alone (one pantograph; see `cross`).
    #[inline(always)]
    pub(crate) fn cross(&self) -> &[[f64; 5]] {
        &self.cross
    }

    /// Step k's products of shapes alone (two pantographs; see `cross_two`).
    #[inline(always)]
    pub(crate) fn cross_two(&self) -> &[[f64; 16]] {
        &self.cross_two
    }

    fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<Block>()
            + self.cross.len() * std::mem::size_of::<[f64; 5]>()
            + self.cross_two.len() * std::mem::size_of::<[f64; 16]>()
    }
}

/// Recently used paths of one set of modes (empty when the modes are cloned).
#[derive(Default)]
pub struct PathCache(Mutex<Vec<Arc<PathShapes>>>);

impl Clone for PathCache {
    fn clone(&self) -> Self {
        PathCache::default()
    }
}

impl std::fmt::Debug for PathCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map_or(0, |c| c.len());
        write!(f, "PathCache({n} paths)")
    }
}

/// Bytes a whole path of `sys` takes.
fn path_bytes(sys: &System) -> usize {
    (2 * sys.steps + 1)
        .saturating_mul(sys.pantographs.len())
        .saturating_mul(sys.modes.basis().width())
        .saturating_mul(std::mem::size_of::<Block>())
}

/// Evaluates points `first..first + count` of `sys`'s path into `out`
/// (layout of [`PathShapes`], starting at point `first`); `xs` and
/// `sines` are scratch (`count·P` positions; [`crate::catenary::ContactBasis::scratch_len`]).
#[inline(always)]
pub(crate) fn fill<F: MulAdd>(
    sys: &System,
    first: usize,
    count: usize,
    xs: &mut [f64],
    sines: &mut [f64],
    out: &mut [Block],
) {
    let n_p = sys.pantographs.len();
    let l = sys.modes.catenary.length;
    for (i, at) in xs[..count * n_p].chunks_exact_mut(n_p).enumerate() {
        let t = point_time(first + i, sys.time_step);
        for (p, x) in at.iter_mut().enumerate() {
            *x = sys.position(p, t).clamp(0.0, l);
        }
    }
    let xs = &xs[..count * n_p];
    sys.modes.basis().eval_points::<F>(xs, sines, out);
}

/// Each step's products of one pantograph's shapes alone and with the
/// sag terms on the path `data` (see [`PathShapes`]): the sums of
/// `onepass::Sums::add`, block by block in order, then the lanes as
/// `onepass::Sums::finish` adds them, so the same bits as the step's own
/// pass.
#[inline(always)]
fn cross_products<F: MulAdd>(sys: &System, data: &[Block], out: &mut Vec<[f64; 5]>) {
    let w = sys.modes.basis().width();
    let nb = crate::catenary::basis::blocks_for(sys.n_modes());
    let c = &sys.damping[..nb];
    let sag = &sys.propagator.sag[..nb];
    #[cfg(target_arch = "x86_64")]
    if F::FUSED {
        for k in 0..sys.steps {
            let at = |i: usize| &data[(2 * k + i) * w..][..nb];
            // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
            out.push(unsafe { crate::integrator::one_shape_products(c, sag, at(0), at(1), at(2)) });
        }
        return;
    }
    let lanes = |b: Block| (b[0] + b[1]) + (b[2] + b[3]);
    for k in 0..sys.steps {
        let at = |i: usize| &data[(2 * k + i) * w..][..nb];
        let (p1, pm, pe) = (at(0), at(1), at(2));
        let mut s = [[0.0; LANES]; 5];
        for b in 0..nb {
            let cp1: Block = std::array::from_fn(|l| c[b][l] * p1[b][l]);
            s[0] = F::mul_add_block(pm[b], p1[b], s[0]);
            s[1] = F::mul_add_block(pe[b], cp1, s[1]);
            s[2] = F::mul_add_block(pe[b], pm[b], s[2]);
            s[3] = F::mul_add_block(pm[b], sag[b][0], s[3]);
            s[4] = F::mul_add_block(pe[b], sag[b][1], s[4]);
        }
        out.push(s.map(lanes));
    }
}

#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
unsafe fn fill_fused(
    sys: &System,
    count: usize,
    xs: &mut [f64],
    sines: &mut [f64],
    out: &mut [Block],
    cross: &mut Vec<[f64; 5]>,
    cross_two: &mut Vec<[f64; 16]>,
) {
    fill::<crate::arith::Fused>(sys, 0, count, xs, sines, out);
    match sys.pantographs.len() {
        1 => cross_products::<crate::arith::Fused>(sys, out, cross),
        #[cfg(target_arch = "x86_64")]
        2 => {
            let w = sys.modes.basis().width();
            let nb = crate::catenary::basis::blocks_for(sys.n_modes());
            let c = &sys.damping[..nb];
            // Point i, pantograph p's shapes.
            let at = |i: usize, p: usize| &out[(2 * i + p) * w..][..nb];
            for k in 0..sys.steps {
                let (j, m, e) = (2 * k, 2 * k + 1, 2 * k + 2);
                // SAFETY: this function runs with AVX2 and FMA.
                cross_two.push(unsafe {
                    crate::integrator::two_shape_products(
                        c,
                        &sys.propagator.sag[..nb],
                        [at(j, 0), at(j, 1)],
                        [at(m, 0), at(m, 1)],
                        [at(e, 0), at(e, 1)],
                    )
                });
            }
        }
        _ => {}
    }
}

/// `sys`'s whole path from its modes' cache, evaluated (and cached) if not
/// there; `None` if it is longer than [`PATH_BYTES`].
pub(crate) fn shared(sys: &System) -> Option<Arc<PathShapes>> {
    let bytes = path_bytes(sys);
    if bytes > PATH_BYTES {
        return None;
    }
    let key = PathKey::of(sys);
    let cache = &sys.modes.paths.0;
    if let Ok(c) = cache.lock() {
        if let Some(p) = c.iter().find(|p| p.key == key) {
            return Some(p.clone());
        }
    }
    let points = 2 * sys.steps + 1;
    let n_p = sys.pantographs.len();
    let basis = sys.modes.basis();
    let mut data = aligned([0.0; LANES], points * n_p * basis.width());
    let mut xs = vec![0.0; points * n_p];
    let mut sines = vec![0.0; basis.scratch_len()];
    // (Reserved: a run allocates as often whatever its length.)
    let mut cross = Vec::with_capacity(if n_p == 1 { sys.steps } else { 0 });
    let mut cross_two = Vec::with_capacity(if n_p == 2 { sys.steps } else { 0 });
    if crate::arith::has_fma() {
        // SAFETY: the processor has what `fill_fused` is compiled for.
        unsafe {
            fill_fused(
                sys,
                points,
                &mut xs,
                &mut sines,
                &mut data,
                &mut cross,
                &mut cross_two,
            )
        };
    } else {
        fill::<crate::arith::Plain>(sys, 0, points, &mut xs, &mut sines, &mut data);
        if n_p == 1 {
            cross_products::<crate::arith::Plain>(sys, &data, &mut cross);
        }
    }
    let path = Arc::new(PathShapes {
        key,
        data,
        cross,
        cross_two,
    });
    if let Ok(mut c) = cache.lock() {
        if !c.iter().any(|p| p.key == path.key) {
            c.push(path.clone());
            let mut total: usize = c.iter().map(|p| p.bytes()).sum();
            while total > CACHE_BYTES && c.len() > 1 {
                total -= c.remove(0).bytes();
            }
        }
    }
    Some(path)
}

/// The integrator's access to the path: the cached whole path, or a chunk
/// evaluated as the run proceeds.
#[derive(Debug, Clone)]
pub(crate) struct PathCursor {
    shared: Option<Arc<PathShapes>>,
    /// First point held in `chunk` (usize::MAX: none yet).
    first: usize,
    chunk: Aligned<Block>,
    xs: Vec<f64>,
    sines: Vec<f64>,
    /// Blocks per point (all pantographs).
    stride: usize,
    points: usize,
}

impl PathCursor {
    pub(crate) fn new(sys: &System) -> Self {
        let shared = shared(sys);
        let stride = sys.pantographs.len() * sys.modes.basis().width();
        let n_p = sys.pantographs.len();
        let (chunk, xs, sines) = if shared.is_some() {
            (aligned([0.0; LANES], 0), Vec::new(), Vec::new())
        } else {
            (
                aligned([0.0; LANES], (CHUNK + 1) * stride),
                vec![0.0; (CHUNK + 1) * n_p],
                vec![0.0; sys.modes.basis().scratch_len()],
            )
        };
        PathCursor {
            shared,
            first: usize::MAX,
            chunk,
            xs,
            sines,
            stride,
            points: 2 * sys.steps + 1,
        }
    }

    /// Whether `sys` is the system this path was made for.
    pub(crate) fn fits(&self, sys: &System) -> bool {
        self.points == 2 * sys.steps + 1 && self.shared.as_ref().is_none_or(|p| p.key.is_of(sys))
    }

    /// Points j, j + 1, j + 2 (a step's start, middle and end) and, where
    /// the path has them, j + 3 and j + 4 (the next step's middle and end),
    /// each [`PathCursor::stride`] blocks; `None` past the path's end.
    #[inline(always)]
    pub(crate) fn step_points<F: MulAdd>(&mut self, sys: &System, j: usize) -> Option<&[Block]> {
        if j + 2 >= self.points {
            return None;
        }
        let s = self.stride;
        let n = (self.points - j).min(5);
        if let Some(p) = &self.shared {
            return Some(&p.data[j * s..(j + n) * s]);
        }
        if self.first == usize::MAX || j < self.first || j + n > self.first + CHUNK + 1 {
            let count = (CHUNK + 1).min(self.points - j);
            fill::<F>(
                sys,
                j,
                count,
                &mut self.xs,
                &mut self.sines,
                &mut self.chunk,
            );
            self.first = j;
        }
        let o = (j - self.first) * s;
        Some(&self.chunk[o..o + n * s])
    }

    /// The whole path, when it is held whole (not a chunk at a time).
    pub(crate) fn whole(&self) -> Option<Arc<PathShapes>> {
        self.shared.clone()
    }

    /// Blocks per point.
    #[inline(always)]
    pub(crate) fn stride(&self) -> usize {
        self.stride
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arrays the one pass reads start on cache lines, so that no
    /// block straddles two ([`crate::catenary::basis::Aligned`]).
    #[test]
    fn the_hot_arrays_start_on_cache_lines() {
        let spec = crate::reference::system("baseline").unwrap();
        let sys = System::from_spec(&spec).unwrap();
        let on_line = |p: *const Block| (p as usize).is_multiple_of(64);
        let path = shared(&sys).unwrap();
        let p = &sys.propagator;
        for (what, at) in [
            ("the path", path.data().as_ptr()),
            ("the coefficients", p.blocks.as_ptr().cast()),
            ("the wire coefficients", p.wire.as_ptr().cast()),
            ("the sag terms", p.sag.as_ptr().cast()),
            ("the damping", sys.damping.as_ptr()),
            ("the stiffness", sys.stiffness.as_ptr()),
            ("the sag forces", sys.sag_force.as_ptr()),
        ] {
            assert!(on_line(at), "{what} at {at:p}");
        }
        // A path held a chunk at a time.
        let mut cursor = PathCursor::new(&sys);
        cursor.shared = None;
        cursor.chunk = aligned([0.0; LANES], (CHUNK + 1) * cursor.stride);
        cursor.xs = vec![0.0; (CHUNK + 1) * sys.pantographs.len()];
        cursor.sines = vec![0.0; sys.modes.basis().scratch_len()];
        let points = cursor.step_points::<crate::arith::Plain>(&sys, 0).unwrap();
        assert!(on_line(points.as_ptr()), "a chunk at {:p}", points.as_ptr());
    }

    /// A path held a chunk at a time (a long run's) gives every point the
    /// bits of the path held whole: a point's values are its own, whatever
    /// its group, pair of groups or chunk (the chunks start at every
    /// step's point, not at multiples of a pair); one and two
    /// pantographs, with and without the support layout (an asymmetric
    /// layout's shapes have every term) and the pairs
    /// ([`crate::catenary::basis::PAIRS_UP_TO`]), a pre-sag.
    #[test]
    fn chunks_give_the_whole_paths_bits() {
        for (name, m) in [
            ("baseline", 20),
            ("baseline", 100),
            ("baseline", 140),
            ("baseline-two-pantographs", 40),
            ("modern-high-speed", 0),
            ("asymmetric", 40),
        ] {
            let mut spec = if name == "asymmetric" {
                // The baseline with its droppers off the spans' middles.
                let mut spec = crate::reference::system("baseline").unwrap();
                let layout = spec.catenary.layout.as_mut().unwrap();
                layout.dropper_offsets = Some(vec![3.0, 10.0, 18.0, 29.0, 40.0, 52.0]);
                spec
            } else {
                crate::reference::system(name).unwrap()
            };
            if m > 0 {
                spec.catenary.sine_terms = m;
            }
            let m = spec.catenary.sine_terms;
            spec.duration = spec.duration.min(4.0);
            let sys = System::from_spec(&spec).unwrap();
            let support = sys.modes.basis().has_support_layout();
            assert_eq!(support, name != "asymmetric", "{name}");
            let whole = shared(&sys).unwrap();
            let mut cursor = PathCursor::new(&sys);
            cursor.shared = None;
            cursor.chunk = aligned([0.0; LANES], (CHUNK + 1) * cursor.stride);
            cursor.xs = vec![0.0; (CHUNK + 1) * sys.pantographs.len()];
            cursor.sines = vec![0.0; sys.modes.basis().scratch_len()];
            let s = cursor.stride;
            for k in 0..sys.steps {
                let j = 2 * k;
                let got = if crate::arith::has_fma() {
                    cursor.step_points::<crate::arith::Fused>(&sys, j)
                } else {
                    cursor.step_points::<crate::arith::Plain>(&sys, j)
                };
                let got = got.unwrap();
                let want = &whole.data()[j * s..j * s + got.len()];
                for (g, w) in got.as_flattened().iter().zip(want.as_flattened()) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{name}, M = {m}, point {j}");
                }
            }
        }
    }
}
