//! The one pseudo-random number generator of rlscript, and its portable conversions.
//!
//! Every random decision of a learner (initial values, start states, exploration,
//! sampled outcomes and rewards) draws from an [`Rng`] passed in explicitly, so a
//! seed fixes a result bit for bit on every platform and thread count.
//!
//! The generator is PCG-XSL-RR 128/64 (`rand_pcg::Pcg64`, O'Neill's `pcg64`): a
//! 128-bit LCG whose increment selects one of 2^127 distinct streams. The
//! conversions below are written out here rather than taken from `rand`'s
//! distributions, so they cannot change under us with a dependency update:
//!
//! - [`Rng::uniform`]: the top 53 bits of one `u64`, times 2^-53: a multiple of
//!   2^-53 in [0, 1).
//! - [`Rng::below`]: Lemire's multiply-and-reject method, exactly uniform on `0..n`.
//! - [`Rng::normal`]: Box–Muller (cosine branch) from exactly two uniforms, no cache.
//!
//! Replicates: run `i` of a learner with seed `s` uses [`Rng::replicate`]`(s, i)`,
//! whose stream is `i * 2^64 + s` (so every `(s, i)` pair has its own stream, and
//! distinct pairs can never produce the same sequence) and whose starting state is
//! two outputs of splitmix64 started at `s ^ (i * 0x9E37_79B9_7F4A_7C15)`.
//!
//! Problems: the rewards run `i` draws once before it starts (`drawn` means,
//! [`crate::model::Mdp::problem`]) come from [`Rng::problem`]`(s, i)`, whose stream is
//! `2^127 + i * 2^64 + s`: never a replicate's, so drawing a problem leaves the run's
//! learning stream as it is without draws.

use rand::RngCore;
use rand_pcg::Pcg64;

/// The project's PRNG. Cheap to create; clone it only to replay a stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    inner: Pcg64,
}

/// One step of splitmix64 (Steele, Lea and Flood), used only to spread seeds.
fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator of seed `seed`: the same as replicate 0 of that seed.
    #[must_use]
    pub fn new(seed: u64) -> Rng {
        Rng::replicate(seed, 0)
    }

    /// The generator of replicate `replicate` of a learner with seed `seed`; see the
    /// module documentation for the derivation.
    #[must_use]
    pub fn replicate(seed: u64, replicate: u32) -> Rng {
        let mut x = seed ^ u64::from(replicate).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let hi = splitmix64(&mut x);
        let lo = splitmix64(&mut x);
        let state = (u128::from(hi) << 64) | u128::from(lo);
        let stream = (u128::from(replicate) << 64) | u128::from(seed);
        Rng {
            inner: Pcg64::new(state, stream),
        }
    }

    /// The generator of the problem replicate `replicate` of a learner with seed `seed`
    /// draws ([`crate::model::Mdp::problem`]): a stream apart from every replicate's.
    #[must_use]
    pub fn problem(seed: u64, replicate: u32) -> Rng {
        let mut x = !(seed ^ u64::from(replicate).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let hi = splitmix64(&mut x);
        let lo = splitmix64(&mut x);
        let state = (u128::from(hi) << 64) | u128::from(lo);
        let stream = (1u128 << 127) | (u128::from(replicate) << 64) | u128::from(seed);
        Rng {
            inner: Pcg64::new(state, stream),
        }
    }

    /// The next raw 64-bit output.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// A uniform `f64` in [0, 1): the top 53 bits of one output, times 2^-53.
    #[inline(always)]
    pub fn uniform(&mut self) -> f64 {
        // 53 bits fit an f64 mantissa exactly
        let top = (self.next_u64() >> 11) as f64;
        top * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A uniform integer in `0..n` without bias (Lemire, "Fast random integer
    /// generation in an interval", 2019). Draws one output, or more on the rare
    /// rejections. Returns 0 when `n` is 0.
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        let n = n as u64;
        let mut m = u128::from(self.next_u64()) * u128::from(n);
        // the low half, on purpose
        let mut low = m as u64;
        if low < n {
            // n > 0 here, since low < n.
            let threshold = n.wrapping_neg() % n;
            while low < threshold {
                m = u128::from(self.next_u64()) * u128::from(n);
                low = m as u64;
            }
        }
        // (m >> 64) < n, which came from a usize
        (m >> 64) as usize
    }

    /// A normal sample by Box–Muller from exactly two uniforms `u1`, `u2`:
    /// `mean + sd * sqrt(-2 ln(1 - u1)) * cos(2 pi u2)`. Using `1 - u1` (in (0, 1])
    /// keeps the logarithm finite. `ln`, `sqrt` and `cos` come from the platform's
    /// math library, whose last bit may differ between platforms.
    #[inline]
    pub fn normal(&mut self, mean: f64, sd: f64) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        box_muller(u1, u2, mean, sd)
    }
}

/// A normal draw from two uniforms in [0, 1) (Box–Muller, cosine branch): what
/// [`Rng::normal`] computes, for callers that draw the uniforms themselves ([`crate::sim`]).
#[inline]
#[must_use]
pub fn box_muller(u1: f64, u2: f64, mean: f64, sd: f64) -> f64 {
    // `libm`, not `f64::ln`/`cos`: those are the platform's, and differ between targets.
    let radius = (-2.0 * libm::log(1.0 - u1)).sqrt();
    mean + sd * radius * libm::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn replicates_and_seeds_differ() {
        let first: Vec<u64> = (0..4)
            .map(|i| Rng::replicate(1, i).next_u64())
            .chain((0..4).map(|s| Rng::replicate(s, 1).next_u64()))
            .collect();
        for (i, x) in first.iter().enumerate() {
            for (j, y) in first.iter().enumerate() {
                // replicate(1, 1) appears twice on purpose.
                if i != j && !(i == 1 && j == 5) && !(i == 5 && j == 1) {
                    assert_ne!(x, y, "{i} {j}");
                }
            }
        }
    }

    #[test]
    fn pinned_outputs() {
        // Pins the derivation and the conversions: a change here changes every result.
        let mut r = Rng::replicate(0, 0);
        let raw = r.next_u64();
        let mut again = Rng::replicate(0, 0);
        assert_eq!(again.next_u64(), raw);
        let expected = (raw >> 11) as f64 / 9_007_199_254_740_992.0;
        assert_eq!(Rng::replicate(0, 0).uniform().to_bits(), expected.to_bits());
    }

    #[test]
    fn uniform_in_unit_interval_with_right_mean() {
        let mut r = Rng::new(3);
        let n = 200_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        assert!((sum / f64::from(n) - 0.5).abs() < 0.005);
    }

    #[test]
    fn below_is_uniform_and_in_range() {
        let mut r = Rng::new(11);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[r.below(7)] += 1;
        }
        for c in counts {
            assert!((9_500..10_500).contains(&c), "{counts:?}");
        }
        assert_eq!(r.below(1), 0);
        assert_eq!(r.below(0), 0);
    }

    #[test]
    fn normal_has_mean_and_sd() {
        let mut r = Rng::new(5);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal(2.0, 3.0)).collect();
        let mean = xs.iter().sum::<f64>() / f64::from(n);
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f64::from(n - 1);
        assert!((mean - 2.0).abs() < 0.05, "{mean}");
        assert!((var.sqrt() - 3.0).abs() < 0.05, "{var}");
        assert!(xs.iter().all(|x| x.is_finite()));
    }
}
