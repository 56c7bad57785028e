//! Seeded variations of a scene (issue 13): the movable objects' start poses moved by
//! Gaussian noise, so a tree can be scored over many scenes ([`bt_core::scenes::Scenes`]).

use crate::error::SimError;
use crate::scene::Scene;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// How much the movable objects' start poses vary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
            for o in scene.objects.iter_mut().filter(|o| o.movable) {
                o.position[0] += position.sample(&mut rng);
                o.position[1] += position.sample(&mut rng);
                o.yaw += yaw.sample(&mut rng);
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
}
