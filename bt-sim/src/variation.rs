//! Seeded variations of a scene: the movable objects' start poses moved by
//! Gaussian noise (an object resting on another moving with it), so a tree can be scored over many scenes ([`bt_core::scenes::MultiSceneSimulator`]).

use crate::error::SimError;
use crate::scene::Scene;
use bt_core::scenes::Aggregate;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// How much the movable objects' start poses vary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    /// Standard deviation of each movable object's x and y, metres (0.03).
    pub position_sigma: f64,
    /// Standard deviation of its yaw, radians (0).
    #[serde(default)]
    pub yaw_sigma: f64,
}

impl Default for Variation {
    fn default() -> Self {
        Variation {
            position_sigma: 0.03,
            yaw_sigma: 0.0,
        }
    }
}

/// A scene's own request to be scored over variations of itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// How many variations (1 to 64).
    pub scenes: usize,
    /// Seed of the first; the others take the next seeds.
    #[serde(default)]
    pub seed: u64,
    /// How much each varies.
    pub variation: Variation,
    /// How their scores make one (`"mean"`, or `{ "quantile": 0.25 }`).
    pub aggregate: Aggregate,
}

impl Sampling {
    /// The numbers in range, or what is wrong.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=64).contains(&self.scenes) {
            return Err(format!("sampling scenes {} must be 1 to 64", self.scenes));
        }
        if let Aggregate::Quantile(q) = self.aggregate
            && !(q.is_finite() && (0.0..=1.0).contains(&q))
        {
            return Err(format!(
                "sampling quantile {q} must be a number from 0 to 1"
            ));
        }
        for (what, v) in [
            ("position_sigma", self.variation.position_sigma),
            ("yaw_sigma", self.variation.yaw_sigma),
        ] {
            if !v.is_finite() || !(0.0..=0.5).contains(&v) {
                return Err(format!(
                    "sampling {what} {v} must be a number from 0 to 0.5"
                ));
            }
        }
        Ok(())
    }
}

/// Draws of one variation before giving up on a scene whose objects keep overlapping.
const DRAWS: usize = 100;

impl Scene {
    /// The scene with each movable object's x, y (and yaw) moved by seeded Gaussian noise,
    /// redrawn until no two objects overlap at the start (at most 100 draws). The same
    /// `seed` gives the same scene; the variation's name is the scene's plus `#seed`.
    pub fn varied(&self, variation: Variation, seed: u64) -> Result<Scene, SimError> {
        let bad = |message: String| SimError::Scene {
            scene: self.name.clone(),
            message,
        };
        let normal = |sigma: f64, what: &str| {
            if !sigma.is_finite() || sigma < 0.0 {
                return Err(bad(format!(
                    "variation {what} {sigma} must be a finite number >= 0"
                )));
            }
            Normal::new(0.0, sigma).map_err(|e| bad(format!("variation {what}: {e}")))
        };
        let position = normal(variation.position_sigma, "position_sigma")?;
        let yaw = normal(variation.yaw_sigma, "yaw_sigma")?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut last = None;
        for _ in 0..DRAWS {
            let mut scene = self.clone();
            scene.name = format!("{}#{seed}", self.name);
            scene.sampling = None;
            // Lowest first, so an object resting on another moves with it (a stack stays
            // a stack) instead of drawing its own offset.
            let mut order: Vec<usize> = (0..scene.objects.len()).collect();
            order.sort_by(|&a, &b| {
                let z = |i: usize| scene.objects[i].position[2] + scene.objects[i].bottom_offset();
                z(a).total_cmp(&z(b)).then(a.cmp(&b))
            });
            let mut shift = vec![[0.0; 3]; scene.objects.len()];
            for &i in &order {
                let o = &self.objects[i];
                if !o.movable {
                    continue;
                }
                shift[i] = match resting_on(self, i) {
                    Some(below) => shift[below],
                    None => [
                        position.sample(&mut rng),
                        position.sample(&mut rng),
                        yaw.sample(&mut rng),
                    ],
                };
                let o = &mut scene.objects[i];
                o.position[0] += shift[i][0];
                o.position[1] += shift[i][1];
                o.yaw += shift[i][2];
            }
            match scene.check() {
                Ok(()) => return Ok(scene),
                Err(e) => last = Some(e),
            }
        }
        Err(bad(format!(
            "no variation with seed {seed} in {DRAWS} draws: {}",
            last.map_or_else(String::new, |e| e.to_string())
        )))
    }

    /// The scenes a tree is scored in: the [`Scene::sampling`] variations, or the scene
    /// alone.
    pub fn samples(&self) -> Result<Vec<Scene>, SimError> {
        match &self.sampling {
            None => Ok(vec![self.clone()]),
            Some(s) => (0..s.scenes as u64)
                .map(|i| self.varied(s.variation, s.seed.wrapping_add(i)))
                .collect(),
        }
    }
}

/// The movable object that object `i` rests on: its bottom within 1 cm of the other's top,
/// its centre over the other's footprint.
fn resting_on(scene: &Scene, i: usize) -> Option<usize> {
    let o = &scene.objects[i];
    let bottom = o.position[2] + o.bottom_offset();
    (0..scene.objects.len()).find(|&j| {
        let b = &scene.objects[j];
        let h = b.shape.half_extents();
        j != i
            && b.movable
            && (b.position[2] + b.top_offset() - bottom).abs() < 0.01
            && (0..2).all(|k| (o.position[k] - b.position[k]).abs() <= h[k])
    })
}
