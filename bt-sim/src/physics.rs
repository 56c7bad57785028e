//! The rigid-body world (rapier3d): floor, static obstacles and containers as fixed
//! colliders, movable objects as dynamic bodies. Physics is stepped only while some body is
//! awake; a held object is kinematic and follows the TCP.

use crate::scene::{ObjectSpec, Scene, Shape};
use crate::state::SimState;
use rapier3d::prelude::*;
use std::f32::consts::FRAC_PI_2;

/// Friction of every collider (our choice: enough for stacks to stay put).
const FRICTION: f32 = 0.8;
/// Density of movable objects, kg/m^3 (our choice).
const DENSITY: f32 = 500.0;
/// Wall thickness of bowls and bins, metres.
const WALL: f64 = 0.01;
/// A body that moves less than this over a tick (metres) counts as still...
const CALM_MOVE: f64 = 0.002;
/// ... when it also turns less than this (1 - |q1.q2|; 5e-3 is about 11 degrees). Measured:
/// a knife resting across the plate's rim rocks by 2 to 7 degrees per tick in rapier for
/// the rest of the episode (solver jitter of a 1 cm box on a cylinder edge), which kept
/// tableware stepping 440 of 700 possible steps; a toppling object turns far faster.
const CALM_TURN: f64 = 5e-3;
/// Segments of a bowl's wall.
const BOWL_SEGMENTS: usize = 16;

/// The physics half of the simulated world. Episodes rebuild it from the scene (which takes
/// microseconds); a clone is a snapshot an episode can resume from.
pub(crate) struct Physics {
    world: PhysicsWorld,
    bodies: Vec<Option<RigidBodyHandle>>,
    substeps: u32,
    time_until_sleep: f32,
    /// Still ticks in a row after which a free body no longer keeps physics stepping.
    calm_ticks: u8,
    /// See `Timing::settle_speed` (0: off).
    settle_speed: f32,
    /// Per body: consecutive ticks it ended nearly still.
    calm: Vec<u8>,
    /// Per body: its rotation (x, y, z, w) at the end of the last stepped tick.
    last: Vec<[f32; 4]>,
    /// Physics steps run so far (for benchmarks and tests).
    pub steps: u64,
}

/// A copy of every part of rapier's state that its snapshots keep (bodies, colliders,
/// joints, islands, broad and narrow phase with their contact caches), with fresh pipelines:
/// those hold only scratch memory, so the copy steps exactly as the original would
/// (`docs/resume.md`; tested over GP's children in `bt-gp/tests/resume.rs`).
impl Clone for Physics {
    fn clone(&self) -> Self {
        let w = &self.world;
        let mut world = PhysicsWorld::new();
        world.gravity = w.gravity;
        world.integration_parameters = w.integration_parameters;
        world.islands = w.islands.clone();
        world.broad_phase = w.broad_phase.clone();
        world.narrow_phase = w.narrow_phase.clone();
        world.bodies = w.bodies.clone();
        world.colliders = w.colliders.clone();
        world.impulse_joints = w.impulse_joints.clone();
        world.multibody_joints = w.multibody_joints.clone();
        world.soft_bodies = w.soft_bodies.clone();
        world.ccd_solver = w.ccd_solver.clone();
        Physics {
            world,
            bodies: self.bodies.clone(),
            substeps: self.substeps,
            time_until_sleep: self.time_until_sleep,
            calm_ticks: self.calm_ticks,
            settle_speed: self.settle_speed,
            calm: self.calm.clone(),
            last: self.last.clone(),
            steps: self.steps,
        }
    }
}

impl Physics {
    /// Heap bytes of this state, roughly: rapier's bodies, colliders and contact pairs by
    /// element (their manifolds by point), this module's per-body vectors.
    pub(crate) fn approximate_bytes(&self) -> usize {
        use std::mem::size_of;
        let w = &self.world;
        let contacts: usize = w
            .narrow_phase
            .contact_pairs()
            .map(|p| {
                size_of::<rapier3d::geometry::ContactPair>()
                    + p.manifolds()
                        .iter()
                        .map(|m| 64 + m.points.len() * 96)
                        .sum::<usize>()
            })
            .sum();
        w.bodies.len() * size_of::<rapier3d::dynamics::RigidBody>()
            + w.colliders.len() * size_of::<rapier3d::geometry::Collider>()
            + contacts
            + self.bodies.len() * size_of::<Option<RigidBodyHandle>>()
            + (self.calm.len() + self.last.len()) * 32
    }
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("steps", &self.steps)
            .finish()
    }
}

fn vec3(p: [f64; 3]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

fn upright_cylinder(half_height: f64, radius: f64) -> ColliderBuilder {
    ColliderBuilder::cylinder(half_height as f32, radius as f32)
        .rotation(Vector::new(FRAC_PI_2, 0.0, 0.0))
}

/// Colliders of one object, in the body's frame.
fn colliders(o: &ObjectSpec) -> Vec<ColliderBuilder> {
    let h = o.shape.half_extents();
    match o.shape {
        Shape::Box { .. } => vec![ColliderBuilder::cuboid(
            h[0] as f32,
            h[1] as f32,
            h[2] as f32,
        )],
        Shape::Cylinder { .. } | Shape::Disc { .. } => vec![upright_cylinder(h[2], h[0])],
        Shape::Sphere { .. } => vec![ColliderBuilder::ball(h[0] as f32)],
        Shape::Capsule { .. } => vec![ColliderBuilder::capsule_x(
            (h[0] - h[1]) as f32,
            h[1] as f32,
        )],
        Shape::OpenCylinder { diameter, height } => {
            let r = diameter / 2.0;
            let mut v =
                vec![upright_cylinder(WALL / 2.0, r).translation(vec3([0.0, 0.0, WALL / 2.0]))];
            let seg = std::f64::consts::TAU * r / BOWL_SEGMENTS as f64;
            for k in 0..BOWL_SEGMENTS {
                let a = k as f64 * std::f64::consts::TAU / BOWL_SEGMENTS as f64;
                let c = ColliderBuilder::cuboid(
                    (WALL / 2.0) as f32,
                    (seg / 2.0 + 0.002) as f32,
                    (height / 2.0) as f32,
                )
                .translation(vec3([
                    (r - WALL / 2.0) * a.cos(),
                    (r - WALL / 2.0) * a.sin(),
                    height / 2.0,
                ]))
                .rotation(Vector::new(0.0, 0.0, a as f32));
                v.push(c);
            }
            v
        }
        Shape::OpenBox { size, height } => {
            let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
            let wall = |x: f64, y: f64, ex: f64, ey: f64| {
                ColliderBuilder::cuboid(ex as f32, ey as f32, (height / 2.0) as f32)
                    .translation(vec3([x, y, height / 2.0]))
            };
            vec![
                ColliderBuilder::cuboid(hx as f32, hy as f32, (WALL / 2.0) as f32)
                    .translation(vec3([0.0, 0.0, WALL / 2.0])),
                wall(hx - WALL / 2.0, 0.0, WALL / 2.0, hy),
                wall(-hx + WALL / 2.0, 0.0, WALL / 2.0, hy),
                wall(0.0, hy - WALL / 2.0, hx, WALL / 2.0),
                wall(0.0, -hy + WALL / 2.0, hx, WALL / 2.0),
            ]
        }
        Shape::Area { .. } => vec![],
    }
}

impl Physics {
    /// Builds the world of `scene`; movable objects start asleep at their rest poses.
    pub(crate) fn new(scene: &Scene) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt =
            (scene.timing.tick / scene.timing.substeps.max(1) as f64) as f32;
        // Zero CCD substeps is rapier's switch for all of its CCD (docs/tasks.md "Physics").
        world.integration_parameters.max_ccd_substeps = usize::from(scene.timing.ccd);
        world.integration_parameters.num_solver_iterations =
            scene.timing.solver_iterations.max(1) as usize;
        let floor = world.bodies.insert(RigidBodyBuilder::fixed());
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(50.0, 50.0, 0.05)
                .translation(Vector::new(0.0, 0.0, -0.05))
                .friction(FRICTION),
            floor,
            &mut world.bodies,
        );
        let time_until_sleep = scene.timing.time_until_sleep as f32;
        let mut bodies = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let builder = if o.movable {
                RigidBodyBuilder::dynamic().sleeping(true).can_sleep(true)
            } else {
                RigidBodyBuilder::fixed()
            };
            let handle =
                world
                    .bodies
                    .insert(builder.translation(vec3(o.position)).rotation(Vector::new(
                        0.0,
                        0.0,
                        o.yaw as f32,
                    )));
            if let Some(b) = world.bodies.get_mut(handle) {
                b.activation_mut().time_until_sleep = time_until_sleep;
            }
            for c in colliders(o) {
                world.colliders.insert_with_parent(
                    c.friction(FRICTION).restitution(0.0).density(DENSITY),
                    handle,
                    &mut world.bodies,
                );
            }
            bodies.push(o.movable.then_some(handle));
        }
        let calm = vec![0; bodies.len()];
        let last = scene
            .objects
            .iter()
            .map(|o| {
                let (s, c) = ((o.yaw / 2.0).sin() as f32, (o.yaw / 2.0).cos() as f32);
                [0.0, 0.0, s, c]
            })
            .collect();
        Physics {
            world,
            bodies,
            substeps: scene.timing.substeps.max(1),
            time_until_sleep,
            calm_ticks: u8::try_from(scene.timing.calm_ticks.max(1)).unwrap_or(u8::MAX),
            settle_speed: scene.timing.settle_speed.max(0.0) as f32,
            calm,
            last,
            steps: 0,
        }
    }

    /// Applies this tick's grasps and releases, steps physics if anything is awake, and
    /// reads the new poses into `state`.
    pub(crate) fn sync(&mut self, state: &mut SimState) {
        for (i, handle) in self.bodies.iter().enumerate() {
            let Some(h) = *handle else { continue };
            let Some(body) = self.world.bodies.get_mut(h) else {
                continue;
            };
            let o = &state.world.objects[i];
            let pose = Pose::new(vec3(o.position), Vector::new(0.0, 0.0, o.yaw as f32));
            if state.held == Some(i) {
                if body.body_type() != RigidBodyType::KinematicPositionBased {
                    body.set_body_type(RigidBodyType::KinematicPositionBased, true);
                }
                body.set_position(pose, false);
            } else if state.released.contains(&i) {
                body.set_body_type(RigidBodyType::Dynamic, true);
                body.set_position(pose, true);
                body.set_linvel(Vector::ZERO, true);
                body.set_angvel(Vector::ZERO, true);
                body.activation_mut().time_until_sleep = self.time_until_sleep;
                body.wake_up(true);
                self.calm[i] = 0;
                let (sin, cos) = ((o.yaw / 2.0).sin() as f32, (o.yaw / 2.0).cos() as f32);
                self.last[i] = [0.0, 0.0, sin, cos];
            }
        }
        state.released.clear();
        if !self.awake(state) {
            return;
        }
        // Two slow steps in a row, so that a body just starting to move (a topple from
        // rest) is seen accelerating before the tick is cut short.
        let (mut slow_steps, mut settled) = (0, false);
        for _ in 0..self.substeps {
            self.world.step();
            self.steps += 1;
            if self.settle_speed > 0.0 {
                slow_steps = if self.settled(state) {
                    slow_steps + 1
                } else {
                    0
                };
                if slow_steps == 2 {
                    settled = true;
                    break;
                }
            }
        }
        for (i, handle) in self.bodies.iter().enumerate() {
            let Some(h) = *handle else { continue };
            if state.held == Some(i) {
                continue;
            }
            if let Some(body) = self.world.bodies.get(h) {
                let t = body.translation();
                let [x, y, z, w] = body.rotation().to_array();
                let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
                let o = &mut state.world.objects[i];
                let new = [t.x as f64, t.y as f64, t.z as f64];
                // A body that moved less than CALM_MOVE and turned less than CALM_TURN over
                // `calm_ticks` ticks in a row no longer keeps physics stepping. Rapier's own rule waits
                // for stillness measured per step, and a fork resting across the plate's rim
                // jitters above its thresholds for the rest of the episode. (Putting single
                // bodies to sleep instead breaks rapier's islands: a cube then fell through
                // the sleeping cube below it.)
                let moved = crate::state::dist(o.position, new);
                let q = self.last[i];
                let turned = f64::from(1.0 - (w * q[3] + x * q[0] + y * q[1] + z * q[2]).abs());
                self.last[i] = [x, y, z, w];
                let still = moved < CALM_MOVE && turned < CALM_TURN;
                self.calm[i] = if settled {
                    self.calm_ticks
                } else if still {
                    self.calm[i].saturating_add(1)
                } else {
                    0
                };
                o.position = new;
                o.yaw = yaw as f64;
            }
        }
    }

    /// Whether every free body that keeps physics stepping moves slower than
    /// `settle_speed` at every point within 10 cm of its centre.
    fn settled(&self, state: &SimState) -> bool {
        self.bodies.iter().enumerate().all(|(i, h)| {
            state.held == Some(i)
                || self.calm[i] >= self.calm_ticks
                || h.and_then(|h| self.world.bodies.get(h)).is_none_or(|b| {
                    b.is_sleeping()
                        || b.linvel().length() + 0.1 * b.angvel().length() < self.settle_speed
                })
        })
    }

    /// Whether a free (not held) movable body is awake. The held object alone does not
    /// make physics step: it follows the TCP kinematically and does not push others while
    /// nothing else moves (our simplification; the study's gripper had no friction model).
    pub(crate) fn awake(&self, state: &SimState) -> bool {
        self.bodies.iter().enumerate().any(|(i, h)| {
            state.held != Some(i)
                && self.calm[i] < self.calm_ticks
                && h.and_then(|h| self.world.bodies.get(h))
                    .is_some_and(|b| !b.is_sleeping())
        })
    }
}
