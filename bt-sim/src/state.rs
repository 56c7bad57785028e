//! The state both worlds share: base pose, TCP, held object, object poses, and the geometry
//! queries skills need (reach, blocking, supports, base collisions with parry3d).

use crate::scene::{ObjectSpec, RobotParams, Scene, Shape};
use bt_core::observation::{ObjectState, WorldState};
use parry3d::math::{Pose, Vector};
use parry3d::shape::{Ball, Cuboid, Shape as ParryShape};

/// A static obstacle's footprint for base collision queries.
#[derive(Clone)]
pub(crate) struct Obstacle {
    pub name: String,
    pub shape: Cuboid,
    pub round: Option<Ball>,
    pub pose: Pose,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .finish()
    }
}

/// Robot and object state; the world half of an observation.
#[derive(Debug, Clone)]
pub struct SimState {
    /// Base, objects and held object, as observations report them.
    pub world: WorldState,
    /// TCP in the base frame.
    pub tcp: [f64; 3],
    /// Index of the held object.
    pub held: Option<usize>,
    /// Held object's yaw relative to the base.
    pub held_yaw: f64,
    /// TCP travel this tick (base frame), metres.
    pub tcp_travel: f64,
    /// Base travel this tick, metres.
    pub base_travel: f64,
    /// Objects released this tick (physics must wake them).
    pub released: Vec<usize>,
}

/// Scene geometry, computed once.
#[derive(Debug, Clone)]
pub(crate) struct Geometry {
    pub specs: Vec<ObjectSpec>,
    pub robot: RobotParams,
    pub obstacles: Vec<Obstacle>,
    pub base_box: Cuboid,
    /// `robot near` distance, metres.
    pub near: f64,
    /// Seconds per tick.
    pub tick: f64,
}

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

impl Geometry {
    pub(crate) fn new(scene: &Scene) -> Self {
        let obstacles = scene
            .objects
            .iter()
            .filter(|o| o.obstacle)
            .map(|o| {
                let h = o.shape.half_extents();
                let cz = if o.shape.placed_by_base() {
                    o.position[2] + h[2]
                } else {
                    o.position[2]
                };
                let round = matches!(o.shape, Shape::Cylinder { .. } | Shape::OpenCylinder { .. })
                    .then(|| Ball::new(h[0] as f32));
                Obstacle {
                    name: o.name.clone(),
                    shape: Cuboid::new(v(h[0], h[1], h[2])),
                    round,
                    pose: Pose::new(v(o.position[0], o.position[1], cz), v(0.0, 0.0, o.yaw)),
                }
            })
            .collect();
        let f = scene.robot.footprint;
        Geometry {
            specs: scene.objects.clone(),
            robot: scene.robot.clone(),
            obstacles,
            base_box: Cuboid::new(v(f[0] / 2.0, f[1] / 2.0, f[2] / 2.0)),
            near: scene.conditions.near,
            tick: scene.timing.tick,
        }
    }

    /// The obstacle the base footprint at `pose` (x, y, yaw) would hit, if any.
    pub(crate) fn base_collision(&self, pose: [f64; 3]) -> Option<&str> {
        let half_z = self.robot.footprint[2] / 2.0;
        let base = Pose::new(v(pose[0], pose[1], half_z), v(0.0, 0.0, pose[2]));
        self.obstacles
            .iter()
            .find(|o| {
                let shape: &dyn ParryShape = match &o.round {
                    // Round obstacles: the ball only decides in the plane, so flatten the query.
                    Some(ball) => ball,
                    None => &o.shape,
                };
                let pose = match o.round {
                    Some(_) => Pose::new(
                        v(
                            o.pose.translation.x as f64,
                            o.pose.translation.y as f64,
                            half_z,
                        ),
                        v(0.0, 0.0, 0.0),
                    ),
                    None => o.pose,
                };
                parry3d::query::intersection_test(&base, &self.base_box, &pose, shape)
                    .is_ok_and(|r| r.intersecting)
            })
            .map(|o| o.name.as_str())
    }

    pub(crate) fn half_height(&self, i: usize) -> f64 {
        self.specs[i].shape.half_extents()[2]
    }
}

/// A point in the base frame of `base` (x, y, yaw).
pub(crate) fn to_base(base: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let (s, c) = base[2].sin_cos();
    let (dx, dy) = (p[0] - base[0], p[1] - base[1]);
    [c * dx + s * dy, -s * dx + c * dy, p[2]]
}

/// A base-frame point in the world.
pub(crate) fn to_world(base: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let (s, c) = base[2].sin_cos();
    [
        base[0] + c * p[0] - s * p[1],
        base[1] + s * p[0] + c * p[1],
        p[2],
    ]
}

pub(crate) fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl SimState {
    /// The start state of `scene`.
    pub fn new(scene: &Scene) -> Self {
        let objects = scene
            .objects
            .iter()
            .map(|o| ObjectState {
                name: o.name.clone(),
                position: o.position,
                yaw: o.yaw,
            })
            .collect();
        SimState {
            world: WorldState {
                base: scene.base_start.into(),
                objects,
                held: None,
            },
            tcp: scene.robot.tuck,
            held: None,
            held_yaw: 0.0,
            tcp_travel: 0.0,
            base_travel: 0.0,
            released: Vec::new(),
        }
    }

    /// Index of object `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.world.objects.iter().position(|o| o.name == name)
    }

    pub(crate) fn pos(&self, i: usize) -> [f64; 3] {
        self.world.objects[i].position
    }

    /// TCP in the world frame.
    pub fn tcp_world(&self) -> [f64; 3] {
        to_world(self.world.base.to_array(), self.tcp)
    }

    /// Whether a world point is within the arm's reach from the current base.
    pub(crate) fn reachable(&self, g: &Geometry, p: [f64; 3]) -> bool {
        let b = to_base(self.world.base.to_array(), p);
        let horizontal = b[0].hypot(b[1]);
        let d = (horizontal.powi(2) + (b[2] - g.robot.shoulder_height).powi(2)).sqrt();
        d <= g.robot.reach && horizontal >= g.robot.min_reach
    }

    /// The movable object resting on top of object `i`, if any.
    pub(crate) fn on_top_of(&self, g: &Geometry, i: usize) -> Option<usize> {
        let p = self.pos(i);
        let h = g.specs[i].shape.half_extents();
        let top = p[2] + h[2];
        (0..self.world.objects.len()).find(|&j| {
            if j == i || !g.specs[j].movable || self.held == Some(j) {
                return false;
            }
            let q = self.pos(j);
            let bottom = q[2] - g.half_height(j);
            (q[0] - p[0]).abs() < h[0].max(h[1])
                && (q[1] - p[1]).abs() < h[0].max(h[1])
                && (bottom - top).abs() < 0.025
        })
    }

    /// A movable object (not held) lying across container `c`'s opening: at least as wide
    /// as the opening both ways (so it cannot drop in, unlike what was just placed in), its
    /// bottom at the container's top and its centre over the container's footprint.
    pub(crate) fn covering(&self, g: &Geometry, c: usize) -> Option<usize> {
        let p = self.pos(c);
        let h = g.specs[c].shape.half_extents();
        let top = p[2] + g.specs[c].top_offset();
        (0..self.world.objects.len()).find(|&j| {
            if j == c || !g.specs[j].movable || self.held == Some(j) {
                return false;
            }
            let hj = g.specs[j].shape.half_extents();
            let q = self.pos(j);
            let bottom = q[2] - g.half_height(j);
            hj[0] >= h[0]
                && hj[1] >= h[1]
                && (q[0] - p[0]).abs() < h[0]
                && (q[1] - p[1]).abs() < h[1]
                && (bottom - top).abs() < 0.025
        })
    }

    /// Height of the highest surface under object `a` placed at (x, y) with `yaw`: its
    /// centre and the corners of its footprint are sampled.
    pub(crate) fn support_under(&self, g: &Geometry, a: usize, x: f64, y: f64, yaw: f64) -> f64 {
        let h = g.specs[a].shape.half_extents();
        let (s, c) = yaw.sin_cos();
        [
            (0.0, 0.0),
            (h[0], h[1]),
            (h[0], -h[1]),
            (-h[0], h[1]),
            (-h[0], -h[1]),
        ]
        .iter()
        .map(|(dx, dy)| self.support_top(g, x + c * dx - s * dy, y + s * dx + c * dy, a))
        .fold(0.0, f64::max)
    }

    /// Height of the highest surface under the point (x, y), ignoring object `except`.
    pub(crate) fn support_top(&self, g: &Geometry, x: f64, y: f64, except: usize) -> f64 {
        let mut top: f64 = 0.0;
        for (j, o) in self.world.objects.iter().enumerate() {
            let spec = &g.specs[j];
            if j == except || self.held == Some(j) || matches!(spec.shape, Shape::Area { .. }) {
                continue;
            }
            let h = spec.shape.half_extents();
            let local = to_base([o.position[0], o.position[1], o.yaw], [x, y, 0.0]);
            let inside = match spec.shape {
                Shape::Cylinder { .. }
                | Shape::OpenCylinder { .. }
                | Shape::Disc { .. }
                | Shape::Sphere { .. } => local[0].hypot(local[1]) <= h[0],
                _ => local[0].abs() <= h[0] && local[1].abs() <= h[1],
            };
            if inside {
                // Open containers support from their floor, not their rim.
                let t = if spec.shape.placed_by_base() {
                    o.position[2] + 0.01
                } else {
                    o.position[2] + h[2]
                };
                top = top.max(t);
            }
        }
        top
    }

    /// Moves the held object with the TCP.
    pub(crate) fn carry(&mut self) {
        if let Some(i) = self.held {
            let p = self.tcp_world();
            let yaw = self.world.base.yaw + self.held_yaw;
            let o = &mut self.world.objects[i];
            o.position = p;
            o.yaw = yaw;
        }
    }
}
