//! Classical fixed-step RK4.
//!
//! [`Rk4`] holds only scratch space, sized once for a [`System`]; it steps a
//! plain state vector in place and never allocates. One step costs four
//! right-hand-side evaluations, each O(N) per pantograph (see
//! [`System::derivatives`]), plus O(state) vector updates: linear in the
//! number of modes.
//!
//! Discrete events are handled at step boundaries: the head–frame stops
//! engage and release there ([`crate::pantograph::Pantograph::update_stops`]);
//! the contact law is continuous and is evaluated inside every stage (see
//! [`crate::contact`] for why that is accurate enough).

use crate::pantograph::{Stop, PANTOGRAPH_STATES};
use crate::system::{ContactShapes, System};

/// Scratch space for RK4 on one system. The shapes it caches belong to the
/// system it was made for: use one `Rk4` per system.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
    phi: Vec<f64>,
    contacts: Vec<Option<(f64, f64)>>,
    start: ContactShapes,
    middle: ContactShapes,
    end: ContactShapes,
    /// Time at which `start` holds the shapes (the last step's end).
    start_time: Option<f64>,
}

impl Rk4 {
    /// Allocates scratch for `system`.
    pub fn new(system: &System) -> Self {
        let n = system.state_len();
        Rk4 {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            stage: vec![0.0; n],
            phi: vec![0.0; system.n_modes()],
            contacts: vec![None; system.pantographs.len()],
            start: ContactShapes::new(system),
            middle: ContactShapes::new(system),
            end: ContactShapes::new(system),
            start_time: None,
        }
    }

    /// Advances `y` from time `t` by `dt`, with the stop states `stops`
    /// (updated at the end of the step).
    pub fn step(&mut self, sys: &System, t: f64, dt: f64, y: &mut [f64], stops: &mut [Stop]) {
        self.begin(sys, t, y, stops);
        self.complete(sys, t, dt, y, stops);
    }

    /// First stage of a step from (`t`, `y`): evaluates k1 and returns each
    /// pantograph's (wire displacement, compression) at `t`, which the driver
    /// records as the sample at `t` without evaluating it again. Must be
    /// followed by [`Rk4::complete`] with the same arguments.
    #[inline(always)]
    pub fn begin(
        &mut self,
        sys: &System,
        t: f64,
        y: &[f64],
        stops: &[Stop],
    ) -> &[Option<(f64, f64)>] {
        // The previous step's last stage looked the shapes up at this time already.
        let cached = self
            .start_time
            .is_some_and(|s| (s - t).abs() <= 1e-12 * t.abs().max(1.0));
        if !cached {
            self.start.fill(sys, t);
        }
        sys.derivatives(y, stops, &self.start, &mut self.k1, &mut self.contacts);
        &self.contacts
    }

    /// The other three stages and the update of `y` to `t + dt`.
    #[inline(always)]
    pub fn complete(&mut self, sys: &System, t: f64, dt: f64, y: &mut [f64], stops: &mut [Stop]) {
        let h2 = 0.5 * dt;
        let c = &mut self.contacts;
        self.middle.fill(sys, t + h2);
        self.end.fill(sys, t + dt);
        axpy(&mut self.stage, y, h2, &self.k1);
        sys.derivatives(&self.stage, stops, &self.middle, &mut self.k2, c);
        axpy(&mut self.stage, y, h2, &self.k2);
        sys.derivatives(&self.stage, stops, &self.middle, &mut self.k3, c);
        axpy(&mut self.stage, y, dt, &self.k3);
        sys.derivatives(&self.stage, stops, &self.end, &mut self.k4, c);
        let h6 = dt / 6.0;
        let m = y.len();
        let (k1, k2, k3, k4) = (&self.k1[..m], &self.k2[..m], &self.k3[..m], &self.k4[..m]);
        for i in 0..m {
            y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        std::mem::swap(&mut self.start, &mut self.end);
        self.start_time = Some(t + dt);
        self.update_stops(sys, t + dt, y, stops);
    }

    #[inline(always)]
    fn update_stops(&mut self, sys: &System, t: f64, y: &mut [f64], stops: &mut [Stop]) {
        let n = sys.n_modes();
        for (p, pant) in sys.pantographs.iter().enumerate() {
            if pant.stops.is_none() {
                continue;
            }
            let Some((_, compression)) = sys.contact(p, t, y, &mut self.phi) else {
                continue;
            };
            let off = 2 * n + PANTOGRAPH_STATES * p;
            let force = crate::contact::contact_force(compression);
            stops[p] = pant.update_stops(&mut y[off..off + PANTOGRAPH_STATES], force, stops[p]);
        }
    }
}

/// out = y + a·k
#[inline(always)]
fn axpy(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let m = out.len();
    let (y, k) = (&y[..m], &k[..m]);
    for i in 0..m {
        out[i] = y[i] + a * k[i];
    }
}
