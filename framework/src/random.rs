//! Seeds: one number per run, and independent random streams derived from it.
//!
//! A run's randomness (a random switching schedule, sensor noise, packet loss and random
//! delays) comes from its [`RunSeed`]. Each part asks for its own stream by *purpose* and index
//! (`"schedule"`, 0; `"noise"`, agent 3), derived by hashing, so that adding a random part to a
//! spec does not change the draws of the others, and run k of a sweep draws the same numbers
//! whatever the other runs are ([`RunSeed::for_run`] depends on the sweep's seed and k only).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The seed of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RunSeed(pub u64);

impl RunSeed {
    /// The seed of run `index` of a sweep seeded with `sweep_seed` (below 2^63, so that it
    /// fits a signed 64-bit column of a results table).
    pub fn for_run(sweep_seed: u64, index: u64) -> RunSeed {
        RunSeed(mix(mix(sweep_seed ^ 0x5eed_5eed_5eed_5eed) ^ index) >> 1)
    }

    /// A number derived from the seed for one purpose and index (an agent's, an edge's).
    pub fn derive(self, purpose: &str, index: u64) -> u64 {
        let mut h = mix(self.0);
        h = mix(h ^ fnv1a(purpose.as_bytes()));
        mix(h ^ index)
    }

    /// The key of one node (an agent or a reference) for the draws of the parts that serve
    /// it: a function of the seed and the node's *name*, so that adding, removing or reordering
    /// other agents changes nobody's draws.
    pub fn node_key(self, name: &str) -> u64 {
        mix(self.derive("node", 0) ^ fnv1a(name.as_bytes()))
    }

    /// An independent random stream for one purpose and index.
    pub fn stream(self, purpose: &str, index: u64) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.derive(purpose, index))
    }
}

/// The key of the draws of one purpose (`"bearing noise"`) made for a node or an edge: from
/// the key of the node (or, for an edge i←j, of both ends; the order matters) and the purpose.
pub fn purpose_key(own: u64, other: u64, purpose: &str) -> u64 {
    mix(mix(own ^ fnv1a(purpose.as_bytes())) ^ other.rotate_left(17))
}

/// Draw `lane` of sample `k` of the stream `key`, as 64 random bits. A *counter-based* draw:
/// a pure function of its arguments, so that a part draws the same number whatever the
/// threads, the order of evaluation or the number of times it asks (no generator state to
/// keep in step with the integrator).
pub fn bits_at(key: u64, k: u64, lane: u64) -> u64 {
    mix(mix(mix(key) ^ k) ^ lane.wrapping_mul(0x2545_f491_4f6c_dd1d))
}

/// A uniform draw in the open interval (0, 1) (see [`bits_at`]).
pub fn uniform_at(key: u64, k: u64, lane: u64) -> f64 {
    ((bits_at(key, k, lane) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw N(0, 1) (Box–Muller on two uniform lanes, see [`bits_at`]).
pub fn normal_at(key: u64, k: u64, lane: u64) -> f64 {
    let u1 = uniform_at(key, k, 2 * lane);
    let u2 = uniform_at(key, k, 2 * lane + 1);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// SplitMix64's finaliser: a bijection of u64 whose outputs look independent.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// FNV-1a over bytes (stable across platforms and releases, unlike `std`'s hasher).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_by_run_purpose_and_index_and_repeat_exactly() {
        let a = RunSeed::for_run(7, 0);
        assert_eq!(a, RunSeed::for_run(7, 0));
        assert_ne!(a, RunSeed::for_run(7, 1));
        assert_ne!(a, RunSeed::for_run(8, 0));
        assert_ne!(a.derive("schedule", 0), a.derive("noise", 0));
        assert_ne!(a.derive("noise", 0), a.derive("noise", 1));
        // fixed values: a change here changes every sweep's draws
        assert_eq!(mix(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn node_keys_depend_on_the_name_only() {
        let s = RunSeed(3);
        assert_eq!(s.node_key("q1"), RunSeed(3).node_key("q1"));
        assert_ne!(s.node_key("q1"), s.node_key("q2"));
        assert_ne!(s.node_key("q1"), RunSeed(4).node_key("q1"));
        let (a, b) = (s.node_key("q1"), s.node_key("q2"));
        assert_ne!(purpose_key(a, b, "bearing"), purpose_key(b, a, "bearing"));
        assert_ne!(purpose_key(a, b, "bearing"), purpose_key(a, b, "loss"));
    }

    /// 10^6 draws: the sample mean and variance of the uniform and the normal draws are within
    /// 5 standard errors of 1/2, 1/12, 0 and 1 (a chance of 6·10^-7 each for a fair generator);
    /// the fourth moment of the normal is 3 within 5 standard errors (√96/√n).
    #[test]
    fn counter_based_draws_have_the_moments_of_their_laws() {
        let n = 1_000_000u64;
        let key = purpose_key(RunSeed(11).node_key("a"), 0, "test");
        let (mut su, mut suu, mut sn, mut snn, mut sn4) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..n {
            let u = uniform_at(key, k, 0);
            assert!(u > 0.0 && u < 1.0);
            su += u;
            suu += u * u;
            let z = normal_at(key, k, 1);
            sn += z;
            snn += z * z;
            sn4 += z * z * z * z;
        }
        let nf = n as f64;
        let (mu, vu) = (su / nf, suu / nf - (su / nf).powi(2));
        assert!((mu - 0.5).abs() < 5.0 * (1.0f64 / 12.0 / nf).sqrt(), "{mu}");
        assert!((vu - 1.0 / 12.0).abs() < 5.0 * (1.0f64 / 180.0 / nf).sqrt(), "{vu}");
        let (mn, vn) = (sn / nf, snn / nf);
        assert!(mn.abs() < 5.0 / nf.sqrt(), "{mn}");
        assert!((vn - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "{vn}");
        assert!((sn4 / nf - 3.0).abs() < 5.0 * (96.0 / nf).sqrt(), "{}", sn4 / nf);
        // lanes and samples are uncorrelated: the correlation of lane 0 and lane 1 is ~0
        let mut c = 0.0;
        for k in 0..100_000u64 {
            c += normal_at(key, k, 0) * normal_at(key, k, 1) + normal_at(key, k, 0) * normal_at(key, k + 1, 0);
        }
        assert!((c / 200_000.0f64).abs() < 5.0 / 200_000.0f64.sqrt());
    }
}
