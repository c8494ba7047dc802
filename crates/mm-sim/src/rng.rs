//! The seeded pseudo-random number generator of the simulator.
//!
//! `xoshiro256**` (Blackman & Vigna, 2018) from `rand_xoshiro`, seeded through
//! `splitmix64` (`Xoshiro256StarStar::seed_from_u64`), with standard normal samples from
//! `rand_distr` (ziggurat method). Every run of a scenario with the same seed produces the
//! same noise, on every platform. Real-time safe: yes (no allocation).

use rand_distr::{Distribution, StandardNormal, StandardUniform};
use rand_xoshiro::rand_core::{Rng as _, SeedableRng};
use rand_xoshiro::Xoshiro256StarStar;

/// A seeded `xoshiro256**` generator with uniform and Gaussian samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Rng {
    inner: Xoshiro256StarStar,
}

impl Rng {
    /// A generator whose 256-bit state is four successive `splitmix64` outputs of `seed`.
    pub fn seed_from_u64(seed: u64) -> Self {
        Self {
            inner: Xoshiro256StarStar::seed_from_u64(seed),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// A uniform sample in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        StandardUniform.sample(&mut self.inner)
    }

    /// A uniform sample in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A standard normal sample (mean 0, standard deviation 1).
    pub fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published definitions of `splitmix64` and `xoshiro256**`, written out as the
    /// test oracle of the seeding and the stream.
    fn reference_stream(seed: u64, n: usize) -> Vec<u64> {
        let mut x = seed;
        let mut splitmix = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let mut s = [splitmix(), splitmix(), splitmix(), splitmix()];
        (0..n)
            .map(|_| {
                let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
                let t = s[1] << 17;
                s[2] ^= s[0];
                s[3] ^= s[1];
                s[1] ^= s[2];
                s[0] ^= s[3];
                s[2] ^= t;
                s[3] = s[3].rotate_left(45);
                result
            })
            .collect()
    }

    #[test]
    fn stream_is_xoshiro256starstar_seeded_by_splitmix64() {
        for seed in [0, 42, u64::MAX] {
            let mut r = Rng::seed_from_u64(seed);
            let got: Vec<u64> = (0..64).map(|_| r.next_u64()).collect();
            assert_eq!(got, reference_stream(seed, 64), "seed {seed}");
        }
    }

    #[test]
    fn same_seed_gives_same_uniform_and_gaussian_sequences_and_different_seeds_differ() {
        let draw = |seed| {
            let mut r = Rng::seed_from_u64(seed);
            (0..64)
                .map(|k| {
                    if k % 2 == 0 {
                        r.gaussian()
                    } else {
                        r.next_f64()
                    }
                })
                .collect::<Vec<f64>>()
        };
        assert_eq!(draw(42), draw(42));
        assert_ne!(draw(42), draw(43));
        // A clone continues the same stream.
        let mut a = Rng::seed_from_u64(9);
        a.gaussian();
        let mut b = a.clone();
        assert_eq!(a, b);
        assert_eq!(a.gaussian().to_bits(), b.gaussian().to_bits());
    }

    #[test]
    fn uniform_samples_lie_in_range_with_mean_one_half() {
        let mut r = Rng::seed_from_u64(7);
        let n = 200_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.next_f64();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Standard error of the mean: sqrt(1/12 / n) ≈ 6.5e-4; the bound is 6 of them.
        assert!((sum / n as f64 - 0.5).abs() < 4e-3);
        let x = r.uniform(-2.0, 3.0);
        assert!((-2.0..3.0).contains(&x));
    }

    #[test]
    fn gaussian_samples_have_zero_mean_unit_variance_and_normal_tails() {
        // Fixed seed: deterministic; the bounds are > 6 standard errors of each statistic,
        // so they would hold for any seed except with negligible probability.
        let mut r = Rng::seed_from_u64(11);
        let n = 200_000;
        let (mut s1, mut s2, mut beyond2) = (0.0, 0.0, 0usize);
        for _ in 0..n {
            let z = r.gaussian();
            assert!(z.is_finite());
            s1 += z;
            s2 += z * z;
            if z.abs() > 2.0 {
                beyond2 += 1;
            }
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // SE(mean) = 1/√n ≈ 2.2e-3; SE(var) = √(2/n) ≈ 3.2e-3.
        assert!(mean.abs() < 0.015, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "variance {var}");
        // P(|Z| > 2) = 0.0455 for a standard normal; SE ≈ 4.7e-4.
        let p = beyond2 as f64 / n as f64;
        assert!((p - 0.0455).abs() < 0.003, "tail {p}");
    }
}
