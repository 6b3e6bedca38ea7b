//! Seeded randomness for the fire, the smoke, the generated scene and compare's variations.
//!
//! One generator everywhere: [`SimRng`] is `rand_chacha`'s ChaCha8, whose output for a seed is
//! documented as portable and value-stable (the same on every platform and in every release of
//! the 0.9 line), and `seed_from_u64` expands a `u64` the same way everywhere. So the same seed
//! gives the same run on every machine; `tests` pins a short stream so that a change of crate
//! version that changed it would fail. Draws go through `rand`'s `Rng` methods (unbiased
//! integer ranges) and `rand_distr` (normal, log-normal).

use rand::SeedableRng as _;

pub use rand::Rng;

/// The generator behind every seeded draw.
pub type SimRng = rand_chacha::ChaCha8Rng;

/// A generator for `seed`.
pub fn seeded(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

/// The seed of an independent sub-stream of `seed`, named by `stream` (so the fire, the smoke
/// and each compare run draw from streams that do not overlap however they are seeded).
pub fn substream(seed: u64, stream: u64) -> u64 {
    let mut rng = SimRng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng.random()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream every seeded run is built on: if a dependency update changes it, every
    /// recorded figure changes too, and this says so first.
    #[test]
    fn a_seed_gives_a_pinned_stream() {
        let mut rng = seeded(42);
        let first: Vec<u64> = (0..3).map(|_| rng.random()).collect();
        assert_eq!(first, PINNED_42);
        let mut again = seeded(42);
        let repeat: Vec<u64> = (0..3).map(|_| again.random()).collect();
        assert_eq!(repeat, first);
        assert_ne!(seeded(43).random::<u64>(), PINNED_42[0]);
    }

    #[test]
    fn substreams_differ_from_each_other_and_from_the_seed() {
        let a = substream(7, 1);
        let b = substream(7, 2);
        assert_ne!(a, b);
        assert_eq!(a, substream(7, 1));
        assert_ne!(a, seeded(7).random::<u64>());
    }

    #[test]
    fn integer_ranges_cover_both_ends_without_bias() {
        let mut rng = seeded(1);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            let v: i64 = rng.random_range(-3..=3);
            counts[(v + 3) as usize] += 1;
        }
        // Each of 7 values expects 10 000; 5 σ is about 475.
        for c in counts {
            assert!((9_500..=10_500).contains(&c), "{counts:?}");
        }
    }

    const PINNED_42: [u64; 3] = [
        12_578_764_544_318_200_737,
        17_529_487_244_874_322_312,
        7_886_285_670_807_131_020,
    ];
}
