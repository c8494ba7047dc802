//! A small, self-contained, seeded pseudo-random number generator.
//!
//! `xoshiro256**` (Blackman & Vigna, 2018) seeded through `splitmix64`, with Gaussian
//! samples by the Box-Muller transform. Every run of a scenario with the same seed
//! produces the same noise, on every platform. Real-time safe: yes (no allocation).

/// One step of `splitmix64`: advances `state` and returns the next output.
///
/// Used to expand a 64-bit seed into the 256-bit state of [`Rng`].
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `xoshiro256**` generator with a cached second Box-Muller sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// A generator whose 256-bit state is four successive `splitmix64` outputs of `seed`.
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Self { s, spare: None }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform sample in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform sample in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A standard normal sample (mean 0, standard deviation 1), Box-Muller transform.
    ///
    /// Each transform yields two independent samples; the second is cached and returned
    /// by the next call.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_reference_sequence_for_seed_zero() {
        // Reference outputs of Vigna's splitmix64.c for x = 0.
        let mut x = 0u64;
        assert_eq!(splitmix64(&mut x), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut x), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(&mut x), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn xoshiro_matches_its_definition_on_a_hand_set_state() {
        // With s = [1, 2, 3, 4] the first output is rotl(2 * 5, 7) * 9 = 1280 * 9.
        let mut r = Rng {
            s: [1, 2, 3, 4],
            spare: None,
        };
        assert_eq!(r.next_u64(), 11520);
        // State after one step, from the update rule written out by hand.
        assert_eq!(r.s, [7, 0, 262_146, 6u64 << 45]);
    }

    #[test]
    fn same_seed_gives_same_stream_and_different_seeds_differ() {
        let mut a = Rng::seed_from_u64(42);
        let mut b = Rng::seed_from_u64(42);
        let mut c = Rng::seed_from_u64(43);
        let va: Vec<u64> = (0..16).map(|_| a.next_u64()).collect();
        let vb: Vec<u64> = (0..16).map(|_| b.next_u64()).collect();
        let vc: Vec<u64> = (0..16).map(|_| c.next_u64()).collect();
        assert_eq!(va, vb);
        assert_ne!(va, vc);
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
        // Standard error of the mean: sqrt(1/12 / n) ≈ 6.5e-4.
        assert!((sum / n as f64 - 0.5).abs() < 4e-3);
    }

    #[test]
    fn gaussian_samples_have_zero_mean_unit_variance_and_normal_tails() {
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
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "variance {var}");
        // P(|Z| > 2) = 0.0455 for a standard normal.
        let p = beyond2 as f64 / n as f64;
        assert!((p - 0.0455).abs() < 0.003, "tail {p}");
    }
}
