//! Deterministic parallel Monte Carlo sums: samples indexed `0..n`, each with its own stream,
//! summed in fixed chunks in index order, so every mean and standard error is the same for any
//! thread count; [`sum_until`] grows the sample count in a fixed doubling schedule until a
//! precision target is met, which keeps that property. Used by `probe` and the photometry.

use rayon::prelude::*;

/// Samples per work item: fixed, so sums are formed in the same order for any thread count.
const CHUNK: u64 = 4096;

/// Running sums of `K` per-sample values and their squares.
#[derive(Clone, Copy, Debug)]
pub struct Sums<const K: usize> {
    pub n: u64,
    pub sum: [f64; K],
    pub sum_sq: [f64; K],
}

impl<const K: usize> Default for Sums<K> {
    fn default() -> Self {
        Sums {
            n: 0,
            sum: [0.0; K],
            sum_sq: [0.0; K],
        }
    }
}

/// A mean with its standard error.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Measure {
    pub mean: f64,
    pub stderr: f64,
}

impl Measure {
    /// Relative standard error (infinite for a zero mean with a non-zero error, 0 for 0 ± 0).
    pub fn relative(&self) -> f64 {
        if self.mean != 0.0 {
            (self.stderr / self.mean).abs()
        } else if self.stderr == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }
}

impl<const K: usize> Sums<K> {
    fn add(&mut self, v: &[f64; K]) {
        self.n += 1;
        for k in 0..K {
            self.sum[k] += v[k];
            self.sum_sq[k] += v[k] * v[k];
        }
    }

    fn merge(&mut self, o: &Sums<K>) {
        self.n += o.n;
        for k in 0..K {
            self.sum[k] += o.sum[k];
            self.sum_sq[k] += o.sum_sq[k];
        }
    }

    /// The mean and standard error of value `k`.
    pub fn measure(&self, k: usize) -> Measure {
        if self.n == 0 {
            return Measure::default();
        }
        let n = self.n as f64;
        let mean = self.sum[k] / n;
        let var = if self.n > 1 {
            ((self.sum_sq[k] - n * mean * mean) / (n - 1.0)).max(0.0)
        } else {
            0.0
        };
        Measure {
            mean,
            stderr: (var / n).sqrt(),
        }
    }

    /// The ratio `mean_a / (mean_a + mean_b)` of two values of the same samples and its standard
    /// error (delta method with their covariance, from value `cross`, which holds `a · b` per
    /// sample); `None` with fewer than two samples or when the sum is 0.
    pub fn share(&self, a: usize, b: usize, cross: usize) -> Option<Measure> {
        if self.n < 2 {
            return None;
        }
        let n = self.n as f64;
        let cov_ab = (self.sum[cross] / n - (self.sum[a] / n) * (self.sum[b] / n)) * n / (n - 1.0) / n;
        let (ma, mb) = (self.measure(a), self.measure(b));
        let t = ma.mean + mb.mean;
        (t > 0.0).then(|| {
            let r = ma.mean / t;
            // d r = (1 − r)/t · d a − r/t · d b.
            let (ga, gb) = ((1.0 - r) / t, -r / t);
            let var = ga * ga * ma.stderr.powi(2) + gb * gb * mb.stderr.powi(2) + 2.0 * ga * gb * cov_ab;
            Measure {
                mean: r,
                stderr: var.max(0.0).sqrt(),
            }
        })
    }
}

/// Chunks per parallel batch: what a sum holds at once (the chunks' starts and partial sums)
/// stays bounded for any sample count, up to 2⁴⁰ and beyond.
const BATCH_CHUNKS: u64 = 1 << 14;

/// Sums of samples `first..end` of `sample` (each index gets its own stream). The chunks run in
/// parallel batches of [`BATCH_CHUNKS`] and are merged in index order, so the sums do not
/// depend on the thread count or on the batching.
pub fn sum_samples<const K: usize>(first: u64, end: u64, sample: &(dyn Fn(u64) -> [f64; K] + Sync)) -> Sums<K> {
    let mut total = Sums::default();
    let mut at = first;
    while at < end {
        let batch_end = at.saturating_add(CHUNK * BATCH_CHUNKS).min(end);
        let chunks: Vec<u64> = (at..batch_end).step_by(CHUNK as usize).collect();
        let parts: Vec<Sums<K>> = chunks
            .into_par_iter()
            .map(|c| {
                let mut s = Sums::default();
                // An interruption abandons the chunks not yet started.
                if crate::interrupt::requested().is_none() {
                    for i in c..(c + CHUNK).min(batch_end) {
                        s.add(&sample(i));
                    }
                }
                s
            })
            .collect();
        for p in &parts {
            total.merge(p);
        }
        if crate::interrupt::requested().is_some() {
            break;
        }
        at = batch_end;
    }
    total
}

/// Samples `0..n` with `n` = `min`, `2·min`, `4·min`, … (at most `max`), stopping after the
/// first total whose value `key` has a relative standard error ≤ `rel_target` (and is
/// non-zero). The schedule depends only on the samples, never on timing or threads.
pub fn sum_until<const K: usize>(
    min: u64,
    max: u64,
    rel_target: f64,
    key: usize,
    sample: &(dyn Fn(u64) -> [f64; K] + Sync),
) -> Sums<K> {
    let min = min.clamp(2, max.max(2));
    let mut total = sum_samples(0, min, sample);
    loop {
        let m = total.measure(key);
        if (m.mean != 0.0 && m.relative() <= rel_target) || total.n >= max || crate::interrupt::requested().is_some() {
            return total;
        }
        let next = (total.n * 2).min(max);
        total.merge(&sum_samples(total.n, next, sample));
    }
}
