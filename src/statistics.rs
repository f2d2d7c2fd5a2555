//! Statistics over a run's samples, and the randomised tests' fixed stream of values.

/// Values in [0, 1) from a linear congruential generator (Knuth's MMIX constants), the top
/// 53 bits of its state: a fixed, reproducible fill for the randomised tests.
#[cfg(test)]
pub(crate) fn uniform_values(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Running mean and variance (Welford's algorithm, numerically stable).
#[derive(Debug, Clone, Copy, Default)]
pub struct Running {
    count: u64,
    mean: f64,
    m2: f64,
}

impl Running {
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (x - self.mean);
    }

    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Population standard deviation (0 with fewer than two samples).
    pub fn std(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            (self.m2 / self.count as f64).sqrt()
        }
    }

    pub fn count(&self) -> u64 {
        self.count
    }
}
