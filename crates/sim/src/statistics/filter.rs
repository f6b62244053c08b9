//! The statistics' low-pass filter: a 4th-order Butterworth low-pass in
//! second-order sections, applied forward and backward (zero phase).
//!
//! Design and filtering are `sci-rs`'s ports of SciPy's `butter(4, fc,
//! output="sos", fs=fs)` and `sosfiltfilt`, with SciPy's default padding:
//! an odd extension of `3 × (2 × sections + 1)` = 15 samples at each end
//! (`padtype="odd"`, `padlen=None`), and each pass started from the
//! sections' steady state for the first (forward) or last (backward)
//! sample (`sosfilt_zi`). A record must be longer than the padding.

use sci_rs::signal::filter::design::{
    butter_dyn, DigitalFilter, FilterBandType, FilterOutputType, Sos,
};
use sci_rs::signal::filter::sosfiltfilt_dyn;

/// Order of the Butterworth filter.
pub const ORDER: usize = 4;

/// Samples of odd extension at each end of the record (SciPy's default
/// `padlen` for `ORDER / 2` second-order sections).
pub const PADDING: usize = 3 * (2 * (ORDER / 2) + 1);

/// How many designs [`LowPass::new`] keeps.
const DESIGNS_KEPT: usize = 16;

/// A designed zero-phase low-pass filter.
#[derive(Debug, Clone)]
pub struct LowPass {
    sos: Vec<Sos<f64>>,
    cutoff_hz: f64,
}

impl LowPass {
    /// The 4th-order Butterworth low-pass of cut-off `cutoff_hz` for
    /// samples `time_step` s apart. The caller checks 0 < cutoff < Nyquist.
    ///
    /// Every system checks its statistics' settings when it is built, and a
    /// search builds one per candidate with the same cut-off and time step:
    /// the last 16 designs are kept and handed out again
    /// (the same sections: the design is a function of the two numbers).
    pub fn new(cutoff_hz: f64, time_step: f64) -> Self {
        use std::sync::Mutex;
        static DESIGNS: Mutex<Vec<((u64, u64), LowPass)>> = Mutex::new(Vec::new());
        let key = (cutoff_hz.to_bits(), time_step.to_bits());
        let designs = || DESIGNS.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, f)) = designs().iter().find(|(k, _)| *k == key) {
            return f.clone();
        }
        let f = Self::design(cutoff_hz, time_step);
        let mut d = designs();
        if d.len() == DESIGNS_KEPT {
            d.remove(0);
        }
        d.push((key, f.clone()));
        f
    }

    /// [`LowPass::new`], designed.
    fn design(cutoff_hz: f64, time_step: f64) -> Self {
        let fs = 1.0 / time_step;
        let filter = butter_dyn(
            ORDER,
            vec![cutoff_hz],
            Some(FilterBandType::Lowpass),
            Some(false),
            Some(FilterOutputType::Sos),
            Some(fs),
        );
        let DigitalFilter::Sos(sos) = filter else {
            unreachable!("butter_dyn returns the output type asked for")
        };
        LowPass {
            sos: sos.sos,
            cutoff_hz,
        }
    }

    /// The cut-off, Hz.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The sections as SciPy writes them: `[b0, b1, b2, a0, a1, a2]` each.
    pub fn sections(&self) -> Vec<[f64; 6]> {
        self.sos
            .iter()
            .map(|s| [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]])
            .collect()
    }

    /// The record filtered forward and backward (zero phase), or `None`
    /// when it has no more samples than [`PADDING`].
    pub fn filtfilt(&self, x: &[f64]) -> Option<Vec<f64>> {
        if x.len() <= PADDING {
            return None;
        }
        Some(sosfiltfilt_dyn(x.iter(), &self.sos))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kept_design_is_the_design() {
        let cases = (0..2 * DESIGNS_KEPT).map(|i| (20.0 + i as f64, 1e-3 / (1 + i % 3) as f64));
        for _ in 0..2 {
            for (fc, h) in cases.clone() {
                let (kept, fresh) = (LowPass::new(fc, h), LowPass::design(fc, h));
                assert_eq!(kept.cutoff_hz(), fc);
                let bits = |f: &LowPass| -> Vec<u64> {
                    f.sections().iter().flatten().map(|v| v.to_bits()).collect()
                };
                assert_eq!(bits(&kept), bits(&fresh), "{fc} Hz, {h} s");
            }
        }
        let (a, b) = (LowPass::new(20.0, 1e-3), LowPass::new(30.0, 1e-3));
        assert_ne!(a.sections(), b.sections());
    }
}
