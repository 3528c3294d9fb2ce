//! Media: the fluids plants move through (air, water), each a velocity field w(t, ξ) in the
//! inertial frame, declared by name in the spec's `world.media`.
//!
//! The engine does nothing with a medium: it builds each declared one once, from its spec and the
//! run's seed, and hands it to the parts through [`crate::build::World::media`]. A plant that
//! feels the fluid (a vehicle through its drag) names the medium it is immersed in, keeps the
//! shared [`Medium`] and evaluates [`Medium::velocity`] at its own (t, ξ) in its derivative: a
//! pure, smooth function, so every stage of RK4 or Dormand–Prince sees one field, a run is
//! reproduced from its seed, and nothing is allocated while it runs.
//!
//! w(t, ξ) = W + u'(ξ − W t): a mean flow W and, optionally, gusts u' of frozen turbulence
//! ([`turbulence`]) carried along by the mean flow (Taylor's hypothesis). Without gusts the
//! medium is a uniform, steady flow.

pub mod turbulence;

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::random::{RunSeed, purpose_key};
use crate::spec::number::{Finite, NonNegative, Positive, finite_vector};
pub use turbulence::Turbulence;

/// A fluid, as the spec declares it: a mean flow and, optionally, gusts about it. `()` is a
/// fluid at rest.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MediumSpec {
    /// W: the mean velocity of the fluid (a steady wind or current), m/s, inertial frame.
    #[serde(default = "still")]
    pub mean: [Finite; 3],
    /// Gusts about the mean (frozen turbulence carried by the mean flow), or none for a steady,
    /// uniform flow.
    #[serde(default)]
    pub gusts: Option<GustSpec>,
}

fn still() -> [Finite; 3] {
    [const { Finite::of(0.0) }; 3]
}

/// Gusts: a seeded, frozen, isotropic, divergence-free turbulence with a von Kármán spectrum.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// σ: the standard deviation of each component of the gust velocity, m/s (over space and
    /// time; exactly σ² per component over all of space).
    pub intensity: NonNegative,
    /// L: the integral length scale of the turbulence, m (gusts are correlated over about L; the
    /// field's shortest waves are about L/6 long).
    pub length_scale: Positive,
    /// The seed of the gusts: the same seed gives the same field whatever the run's seed.
    /// Without one, the gusts are drawn from the run's seed and the medium's name (so each run of
    /// a sweep over seeds meets other gusts).
    #[serde(default)]
    pub seed: Option<u64>,
}

/// A built medium: the velocity field w(t, ξ) = W + u'(ξ − W t).
#[derive(Clone, Debug)]
pub struct Medium {
    mean: Vector3<f64>,
    gusts: Option<Turbulence>,
}

impl Medium {
    /// The medium `spec` declares under `name`, its gusts drawn from `run_seed` unless they
    /// have a seed of their own.
    pub fn new(name: &str, spec: &MediumSpec, run_seed: RunSeed) -> Medium {
        let gusts = spec.gusts.as_ref().map(|g| {
            let key = match g.seed {
                Some(seed) => RunSeed(seed).derive("medium gusts", 0),
                None => purpose_key(run_seed.derive("medium gusts", 0), 0, name),
            };
            Turbulence::new(g.intensity.get(), g.length_scale.get(), key)
        });
        Medium { mean: Vector3::from(finite_vector(spec.mean)), gusts }
    }

    /// A uniform, steady flow of velocity `mean`.
    pub fn uniform(mean: Vector3<f64>) -> Medium {
        Medium { mean, gusts: None }
    }

    /// W, m/s.
    pub fn mean(&self) -> Vector3<f64> {
        self.mean
    }

    /// The gusts, if any.
    pub fn gusts(&self) -> Option<&Turbulence> {
        self.gusts.as_ref()
    }

    /// w(t, ξ), m/s, inertial: the fluid's velocity at time t and position ξ.
    #[inline]
    pub fn velocity(&self, t: f64, position: &Vector3<f64>) -> Vector3<f64> {
        match &self.gusts {
            None => self.mean,
            Some(gusts) => self.mean + gusts.velocity(&(position - self.mean * t)),
        }
    }
}

/// The media of a world, by name (empty: every plant moves through fluid at rest).
#[derive(Clone, Debug, Default)]
pub struct Media {
    by_name: BTreeMap<String, Arc<Medium>>,
}

impl Media {
    /// Builds every medium the spec declares.
    pub fn new(specs: &BTreeMap<String, MediumSpec>, run_seed: RunSeed) -> Media {
        Media {
            by_name: specs
                .iter()
                .map(|(name, spec)| (name.clone(), Arc::new(Medium::new(name, spec, run_seed))))
                .collect(),
        }
    }

    /// Media from built ones (for tests and programs that build a world by hand).
    pub fn from_media(media: impl IntoIterator<Item = (String, Medium)>) -> Media {
        Media { by_name: media.into_iter().map(|(name, m)| (name, Arc::new(m))).collect() }
    }

    /// Whether the world declares no medium.
    pub fn is_empty(&self) -> bool {
        self.by_name.is_empty()
    }

    /// The declared media's names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.by_name.keys().map(String::as_str)
    }

    /// The medium declared as `name`.
    pub fn get(&self, name: &str) -> Option<&Arc<Medium>> {
        self.by_name.get(name)
    }

    /// The declared media that nothing but this world holds: once a model's parts are built from
    /// it, the media that no part feels (no plant names them, or those that do have no drag).
    pub fn unfelt(&self) -> Vec<String> {
        self.by_name.iter().filter(|(_, m)| Arc::strong_count(m) == 1).map(|(n, _)| n.clone()).collect()
    }

    /// What a part immersed in `name` moves through: `None` (fluid at rest) in a world that
    /// declares no medium; the medium in a world that declares it; an error, which says what the
    /// world declares, in a world that declares media but not this one (a misspelt name would
    /// otherwise leave the part in still fluid without a word).
    pub fn immersed_in(&self, name: &str) -> Result<Option<Arc<Medium>>, String> {
        if self.is_empty() {
            return Ok(None);
        }
        match self.get(name) {
            Some(m) => Ok(Some(Arc::clone(m))),
            None => Err(format!(
                "names the medium `{name}`, which `world.media` does not declare (it declares {}); declare it \
                 (`\"{name}\": ()` for a fluid at rest) or name one of those",
                self.names().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::uniform_at;

    fn gusty(mean: [f64; 3], seed: Option<u64>) -> MediumSpec {
        MediumSpec {
            mean: mean.map(Finite::of),
            gusts: Some(GustSpec { intensity: NonNegative::of(0.5), length_scale: Positive::of(20.0), seed }),
        }
    }

    /// Sampled at 10⁵ (t, ξ) over 10⁵ s and 10⁴ L, w has the asked mean and, per component,
    /// the asked standard deviation (standard errors 0.0016 and 0.0011 m/s).
    #[test]
    fn the_field_has_the_asked_mean_and_deviation_over_times_and_places() {
        let mean = Vector3::new(1.0, -0.5, 0.2);
        let medium = Medium::new("air", &gusty([1.0, -0.5, 0.2], Some(3)), RunSeed(0));
        let n = 100_000;
        let (mut sum, mut squares) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..n as u64 {
            let t = 1e5 * uniform_at(1, k, 3);
            let x = Vector3::from_fn(|i, _| 2e5 * (uniform_at(1, k, i as u64) - 0.5));
            let w = medium.velocity(t, &x);
            sum += w;
            squares += w.component_mul(&w);
        }
        let (m, s) = (sum / n as f64, squares / n as f64);
        for i in 0..3 {
            let std = (s[i] - m[i] * m[i]).sqrt();
            assert!((m[i] - mean[i]).abs() < 0.01, "component {i}: mean {} vs {}", m[i], mean[i]);
            assert!((std - 0.5).abs() < 0.01, "component {i}: deviation {std}");
        }
    }

    /// The gusts are frozen in the mean flow: what passes a point at t passed the point W t
    /// upstream at 0.
    #[test]
    fn gusts_are_carried_by_the_mean_flow() {
        let medium = Medium::new("water", &gusty([0.7, 0.0, -0.1], Some(4)), RunSeed(0));
        let x = Vector3::new(3.0, 1.0, -2.0);
        for t in [0.5, 3.0, 40.0] {
            let upstream = x - medium.mean() * t;
            let (now, then) = (medium.velocity(t, &x), medium.velocity(0.0, &upstream));
            assert!((now - then).norm() < 1e-12, "t = {t}: {now} vs {then}");
        }
    }

    #[test]
    fn a_seed_reproduces_its_gusts_and_other_seeds_give_others() {
        let x = Vector3::new(10.0, -3.0, 5.0);
        let at = |spec: &MediumSpec, name: &str, run: u64| Medium::new(name, spec, RunSeed(run)).velocity(2.0, &x);
        let seeded = gusty([0.0; 3], Some(3));
        // a seed of its own: the same field whatever the run's seed and the medium's name
        assert_eq!(at(&seeded, "air", 1), at(&seeded, "water", 2));
        assert!((at(&seeded, "air", 1) - at(&gusty([0.0; 3], Some(4)), "air", 1)).norm() > 1e-3);
        // without one: from the run's seed and the name
        let drawn = gusty([0.0; 3], None);
        assert_eq!(at(&drawn, "air", 1), at(&drawn, "air", 1));
        assert!((at(&drawn, "air", 1) - at(&drawn, "air", 2)).norm() > 1e-3);
        assert!((at(&drawn, "air", 1) - at(&drawn, "water", 1)).norm() > 1e-3);
    }

    #[test]
    fn a_steady_medium_is_its_mean_everywhere_and_a_world_checks_the_names_plants_give() {
        let media = Media::new(
            &[("water".to_string(), MediumSpec { mean: [0.3, 0.0, 0.0].map(Finite::of), gusts: None })]
                .into_iter()
                .collect(),
            RunSeed(0),
        );
        let water = media.immersed_in("water").unwrap().unwrap();
        assert_eq!(water.velocity(12.0, &Vector3::new(1e3, -4.0, 2.0)), Vector3::new(0.3, 0.0, 0.0));
        let message = media.immersed_in("watr").unwrap_err();
        assert!(message.contains("`watr`") && message.contains("`water`"), "{message}");
        assert!(Media::default().immersed_in("air").unwrap().is_none());
    }
}
