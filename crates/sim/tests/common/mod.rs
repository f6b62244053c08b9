//! Helpers shared by the integration tests (the reference problems
//! themselves, with their answers, are `pancat_sim::reference`).
#![allow(dead_code)]

use pancat_sim::pantograph::Stop;
use pancat_sim::system::ContactShapes;
use pancat_sim::{System, SystemSpec};

/// The thesis's system files shipped under `studies/systems/`
/// ([`pancat_sim::reference::system`]).
pub fn system(name: &str) -> SystemSpec {
    pancat_sim::reference::system(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Textbook RK4 on [`System::derivatives`], the reference for the fused
/// integrator: k1..k4 as whole vectors, stages `y + a·k`, update
/// `y + h/6·((k1 + 2(k2 + k3)) + k4)`, then the stops at the step's end.
pub struct TextbookRk4 {
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    phi: Vec<f64>,
    contacts: Vec<Option<(f64, f64)>>,
    shapes: [ContactShapes; 3],
    last_end: Option<f64>,
}

impl TextbookRk4 {
    pub fn new(sys: &System) -> Self {
        let n = sys.state_len();
        TextbookRk4 {
            k: std::array::from_fn(|_| vec![0.0; n]),
            stage: vec![0.0; n],
            phi: vec![0.0; sys.n_modes()],
            contacts: vec![None; sys.pantographs().len()],
            shapes: std::array::from_fn(|_| ContactShapes::new(sys)),
            last_end: None,
        }
    }

    /// One step from `t`; returns the contacts at `t` (stage 1).
    pub fn step(
        &mut self,
        sys: &System,
        t: f64,
        dt: f64,
        y: &mut [f64],
        stops: &mut [Stop],
    ) -> Vec<Option<(f64, f64)>> {
        let [k1, k2, k3, k4] = &mut self.k;
        let [start, middle, end] = &mut self.shapes;
        // The integrator reuses the previous step's end shapes, evaluated at
        // t_prev + dt, which may differ from t in the last bit.
        start.fill(sys, self.last_end.unwrap_or(t));
        self.last_end = Some(t + dt);
        middle.fill(sys, t + 0.5 * dt);
        end.fill(sys, t + dt);
        let c = &mut self.contacts;
        sys.derivatives(y, stops, start, k1, c);
        let at_start = c.clone();
        let h2 = 0.5 * dt;
        let axpy = |out: &mut [f64], y: &[f64], a: f64, k: &[f64]| {
            for i in 0..out.len() {
                out[i] = y[i] + a * k[i];
            }
        };
        axpy(&mut self.stage, y, h2, k1);
        sys.derivatives(&self.stage, stops, middle, k2, c);
        axpy(&mut self.stage, y, h2, k2);
        sys.derivatives(&self.stage, stops, middle, k3, c);
        axpy(&mut self.stage, y, dt, k3);
        sys.derivatives(&self.stage, stops, end, k4, c);
        let h6 = dt / 6.0;
        for i in 0..y.len() {
            y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        for (p, pant) in sys.pantographs().iter().enumerate() {
            if pant.stops().is_none() {
                continue;
            }
            if let Some((_, compression)) = sys.contact(p, t + dt, y, &mut self.phi) {
                let off = sys.pantograph_offset(p);
                let s = &mut y[off..off + pant.n_states()];
                stops[p] = pant.update_stops(s, compression.max(0.0), stops[p]);
            }
        }
        at_start
    }
}
