//! A sensor's pipeline: sample k, taken at t_k, is delivered at sample k + n (a camera that
//! exposes, reads out and processes a frame while the next ones are taken), and held until the
//! next delivery. `Noisy` puts it after the noise (`latency_frames: n`), and writes beside every
//! output the time its delivered sample was taken, `<signal>_taken`, so that an estimator can
//! fuse it at that time.
//!
//! The frames in flight are kept on the bus, n slots of the outputs and their time, slot k mod n
//! for sample k: delivering sample k − n and storing sample k swap one slot. When the pipeline
//! starts (the first sample, a new sender on the edge, or a sample missed), every slot is
//! filled with the sample just taken: the first n deliveries repeat it, with its time, as if the
//! scene had been still before.

use std::ops::Range;

/// The frames in flight of one sampled sensor.
pub(super) struct FramePipeline {
    /// n ≥ 1.
    frames: usize,
    /// The outputs' places on the bus.
    outputs: Vec<Range<usize>>,
    /// Where the n slots begin: each holds every output, then the time it was taken.
    slots: usize,
}

impl FramePipeline {
    /// The numbers the slots need on the bus for `frames` frames of outputs of `width` numbers.
    pub(super) fn slots_len(frames: usize, width: usize) -> usize {
        frames * (width + 1)
    }

    /// A pipeline of `frames` ≥ 1 frames of `outputs`, its slots at `slots`.
    pub(super) fn new(frames: usize, outputs: Vec<Range<usize>>, slots: usize) -> Self {
        debug_assert!(frames >= 1);
        FramePipeline { frames, outputs, slots }
    }

    fn width(&self) -> usize {
        self.outputs.iter().map(|r| r.len()).sum()
    }

    /// At sample k (taken at `taken`), with its outputs on the bus: stores them and puts sample
    /// k − n on the bus instead. `restart` fills every slot with sample k first. Returns the time
    /// the delivered sample was taken.
    pub(super) fn deliver(&self, bus: &mut [f64], k: u64, taken: f64, restart: bool) -> f64 {
        let stride = self.width() + 1;
        let slot = |s: usize| self.slots + s * stride;
        if restart {
            for s in 0..self.frames {
                self.swap(bus, slot(s), taken, false);
            }
            return taken;
        }
        self.swap(bus, slot((k % self.frames as u64) as usize), taken, true)
    }

    /// Writes the bus's outputs and `taken` into the slot at `at`; if `deliver`, puts what the
    /// slot held on the bus. Returns the time of the sample on the bus.
    fn swap(&self, bus: &mut [f64], at: usize, taken: f64, deliver: bool) -> f64 {
        let mut place = at;
        for r in &self.outputs {
            for o in r.clone() {
                let held = bus[place];
                bus[place] = bus[o];
                if deliver {
                    bus[o] = held;
                }
                place += 1;
            }
        }
        let held_time = bus[place];
        bus[place] = taken;
        if deliver { held_time } else { taken }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_k_is_delivered_at_sample_k_plus_n_with_its_time() {
        // two outputs (1 and 2 numbers) and a pipeline of 2 frames
        let outputs = vec![0..1, 1..3];
        let n = 2;
        let slots = 3;
        let mut bus = vec![0.0; slots + FramePipeline::slots_len(n, 3)];
        let p = FramePipeline::new(n, outputs, slots);
        let mut delivered = Vec::new();
        for k in 0..6u64 {
            let v = k as f64;
            bus[..3].copy_from_slice(&[v, 10.0 * v, 100.0 * v]);
            let taken = p.deliver(&mut bus, k, 0.5 * v, k == 0);
            delivered.push((bus[0], bus[1], bus[2], taken));
        }
        // the first frame is repeated until frame 0 comes out of the pipeline at sample 2
        assert_eq!(delivered[0], (0.0, 0.0, 0.0, 0.0));
        assert_eq!(delivered[1], (0.0, 0.0, 0.0, 0.0));
        for (k, d) in delivered.iter().enumerate().skip(2) {
            let v = (k - 2) as f64;
            assert_eq!(*d, (v, 10.0 * v, 100.0 * v, 0.5 * v), "sample {k}");
        }
    }
}
