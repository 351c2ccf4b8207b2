//! Sweeping the robot along a motion: every step casts the moving pieces (base, torso,
//! fingers, palm, forearm and held objects), translating and turning, against every body with
//! parry's `cast_shapes` (`cast_shapes_nonlinear` for a piece that turns),
//! checks the guards' IR readings (one reading each step, or the mean of several sampled along
//! the way, `averaged_guard`), and starts pushes on contact with pushable bodies.

use interfaces::{Arm, Guard, IrSensor};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{self, ShapeCastOptions};
use parry3d::shape::SharedShape;

use super::ContactModel;
use super::averaged_guard::AveragedGuards;
use super::push::Push;
use crate::robot::Robot;
use crate::robot::hand::{body_pieces, hand_pieces};
use crate::robot::ir;
use crate::world::{BodyId, BodyState, World};

/// What a moving piece belongs to.
#[derive(Debug, Clone, PartialEq)]
pub enum PieceOwner {
    /// Base or torso.
    Body(&'static str),
    /// A piece of a hand.
    Hand(Arm, crate::robot::hand::HandPart),
    /// An object held by a gripper.
    Held(Arm, BodyId),
}

impl PieceOwner {
    /// Name for events: `right palm`, `base`, `cup held in the right gripper`.
    pub fn describe(&self, world: &World) -> String {
        match self {
            PieceOwner::Body(n) => (*n).to_owned(),
            PieceOwner::Hand(arm, part) => format!("{arm} {}", part.as_str()),
            PieceOwner::Held(arm, id) => {
                format!("{} held in the {arm} gripper", world.bodies[*id].name)
            }
        }
    }
}

/// One moving piece at one instant.
#[derive(Clone)]
pub struct Piece {
    /// Owner.
    pub owner: PieceOwner,
    /// Shape.
    pub shape: SharedShape,
    /// Pose in the map.
    pub pose: Iso,
}

impl std::fmt::Debug for Piece {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Piece")
            .field("owner", &self.owner)
            .field("pose", &self.pose)
            .finish()
    }
}

/// The robot's pieces in the map for a configuration.
pub fn robot_pieces(world: &World, robot: &Robot) -> Vec<Piece> {
    let base = robot.t_map_base();
    let mut out: Vec<Piece> = body_pieces(robot.torso_lift_m, robot.torso_yaw_rad)
        .into_iter()
        .map(|(n, shape, t)| Piece {
            owner: PieceOwner::Body(n),
            shape,
            pose: base * t,
        })
        .collect();
    for arm in [Arm::Right, Arm::Left] {
        let a = robot.arm(arm);
        let grasp = base * a.t_base_grasp_actual();
        for h in hand_pieces(&world.geometry.gripper, a.width_m) {
            out.push(Piece {
                owner: PieceOwner::Hand(arm, h.part),
                shape: h.shape,
                pose: grasp * h.t_grasp_part,
            });
        }
        if let Some(held) = &a.held {
            let t = grasp * held.t_grasp_body;
            for p in &world.bodies[held.body].parts {
                out.push(Piece {
                    owner: PieceOwner::Held(arm, held.body),
                    shape: p.shape.clone(),
                    pose: t * p.local,
                });
            }
        }
    }
    out
}

/// Why a sweep ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepStop {
    /// The motion ran to its end.
    Completed,
    /// A guard's sensor read below its threshold.
    Guard {
        /// The sensor.
        sensor: IrSensor,
        /// Its reading, metres.
        reading_m: f32,
    },
    /// A piece touched something it may not push.
    Collided {
        /// What was hit (`None`: the floor).
        body: Option<BodyId>,
        /// The piece, described.
        piece: String,
    },
}

/// The result of a sweep: where along the motion it stopped (0..1), why, and the pushes.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// Fraction of the motion done.
    pub s_stop: f32,
    /// Why it stopped.
    pub stop: SweepStop,
    /// Bodies pushed on the way.
    pub pushes: Vec<Push>,
}

/// A motion to sweep: the robot configuration along `s ∈ [0, 1]`, the largest displacement
/// of any piece, and the guards of one arm.
pub struct Motion<'a> {
    /// Configuration at `s`.
    pub at: &'a dyn Fn(f32) -> Robot,
    /// Largest distance any piece travels, metres (sets the step count).
    pub travel_m: f32,
    /// Guards and the arm whose sensors they watch.
    pub guards: Option<(Arm, &'a [Guard])>,
    /// Travel between two IR samples of a guard that averages several, metres.
    pub ir_sample_m: f32,
}

impl std::fmt::Debug for Motion<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Motion")
            .field("travel_m", &self.travel_m)
            .finish()
    }
}

/// The first contact of a moving piece within one step.
struct Contact {
    toi: f32,
    piece: usize,
    body: Option<BodyId>,
    /// Displacement over the step of the piece's point that touched.
    point_vel: Vector,
    /// That point in the piece's frame.
    point_local: Vector,
}

/// A piece's motion over one step: the translation of its origin and its rotation (axis ×
/// angle, map frame) about its origin.
fn step_motion(a: &Piece, b: &Piece) -> (Vector, Vector) {
    let lin = b.pose.translation - a.pose.translation;
    let (axis, angle) = (b.pose.rotation * a.pose.rotation.inverse()).to_axis_angle();
    let ang = if angle.abs() < 1e-6 {
        Vector::ZERO
    } else {
        axis * angle
    };
    (lin, ang)
}

/// Casts a moving piece over one step (translating and turning) against a static part, up to
/// `limit` of the step: the time of impact (fraction of the step) and the touching point in
/// the piece's frame.
fn cast_piece(
    a: &Piece,
    lin: Vector,
    ang: Vector,
    part_pose: &Iso,
    part: &dyn parry3d::shape::Shape,
    limit: f32,
) -> Option<(f32, Vector)> {
    // A piece touching a part while it slides along it (within 0.6°) or moves away (a finger
    // beside an object it let go of, lifted) does not run into it.
    let grazing = |normal1: Vector, witness1: Vector| {
        let n = a.pose.rotation * normal1;
        let v = lin + ang.cross(a.pose.rotation * witness1);
        n.dot(v) <= 0.01 * v.length()
    };
    if ang == Vector::ZERO {
        let opts = ShapeCastOptions {
            max_time_of_impact: limit,
            stop_at_penetration: false,
            ..Default::default()
        };
        let hit = query::cast_shapes(
            &a.pose,
            lin,
            a.shape.as_ref(),
            part_pose,
            Vector::ZERO,
            part,
            opts,
        )
        .ok()??;
        return (!grazing(hit.normal1, hit.witness1)).then_some((hit.time_of_impact, hit.witness1));
    }
    let m1 = query::NonlinearRigidMotion::new(a.pose, Vector::ZERO, lin, ang);
    let m2 = query::NonlinearRigidMotion::constant_position(*part_pose);
    let hit = query::cast_shapes_nonlinear(&m1, a.shape.as_ref(), &m2, part, 0.0, limit, false)
        .ok()??;
    (!grazing(hit.normal1, hit.witness1)).then_some((hit.time_of_impact, hit.witness1))
}

/// Sweeps the motion through the world, moving pushed bodies as it goes.
pub fn sweep(
    world: &mut World,
    motion: &Motion<'_>,
    model: &ContactModel,
    ir_range_m: f32,
) -> SweepOutcome {
    let steps = ((motion.travel_m / model.step_m).ceil() as usize).clamp(1, 20_000);
    let mut pushes: Vec<Push> = Vec::new();
    let mut prev_robot = (motion.at)(0.0);
    let mut prev_reading = guard_readings(world, &prev_robot, motion, ir_range_m);
    if let Some((sensor, reading_m)) = fired(motion, &prev_reading) {
        return SweepOutcome {
            s_stop: 0.0,
            stop: SweepStop::Guard { sensor, reading_m },
            pushes,
        };
    }
    let mut averaged = AveragedGuards::new(world, motion, ir_range_m);
    for i in 0..steps {
        let (s0, s1) = (i as f32 / steps as f32, (i + 1) as f32 / steps as f32);
        // An averaged guard firing within the step ends the step there.
        let averaged_fired = averaged.sample_until(world, motion, s1);
        let s1 = averaged_fired.map_or(s1, |f| f.s.max(s0));
        let robot1 = (motion.at)(s1);
        let p0 = robot_pieces(world, &prev_robot);
        let p1 = robot_pieces(world, &robot1);
        if let Some(stop) = contact_in_step(world, &p0, &p1, &mut pushes) {
            let (s_c, stop) = stop;
            let s_back = (s0 + s_c * (s1 - s0) - 0.001 / motion.travel_m.max(1e-3)).max(0.0);
            return SweepOutcome {
                s_stop: s_back,
                stop,
                pushes,
            };
        }
        for k in 0..pushes.len() {
            let delta = piece_delta(&p0, &p1, &pushes[k].pusher, pushes[k].pusher_point);
            if let Some(blocker) = pushes[k].advance(world, delta) {
                // The pushed body met something it cannot push: it stops, and so does the
                // robot where this step began.
                let piece = format!(
                    "{} pushed by the {}",
                    world.bodies[pushes[k].body].name,
                    pushes[k].pusher.describe(world)
                );
                return SweepOutcome {
                    s_stop: s0,
                    stop: SweepStop::Collided {
                        body: Some(blocker),
                        piece,
                    },
                    pushes,
                };
            }
        }
        if let Some(f) = averaged_fired {
            return SweepOutcome {
                s_stop: s1,
                stop: SweepStop::Guard {
                    sensor: f.sensor,
                    reading_m: f.mean_m,
                },
                pushes,
            };
        }
        let reading = guard_readings(world, &robot1, motion, ir_range_m);
        if let Some((sensor, r1)) = fired(motion, &reading) {
            let r0 = prev_reading
                .iter()
                .find(|(s, _)| *s == sensor)
                .map_or(r1, |(_, r)| *r);
            let threshold = motion
                .guards
                .and_then(|(_, g)| g.iter().find(|g| g.sensor == sensor && g.samples <= 1))
                .map_or(r1, |g| g.below_m as f32);
            let frac = if r0 > r1 {
                ((r0 - threshold) / (r0 - r1)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let stop = SweepStop::Guard {
                sensor,
                reading_m: r1.min(threshold),
            };
            return SweepOutcome {
                s_stop: s0 + frac * (s1 - s0),
                stop,
                pushes,
            };
        }
        prev_robot = robot1;
        prev_reading = reading;
    }
    SweepOutcome {
        s_stop: 1.0,
        stop: SweepStop::Completed,
        pushes,
    }
}

/// Handles the first contact of one step: a pushable body hit sideways starts a push; anything
/// else stops the motion, returned with the fraction of the step at contact.
fn contact_in_step(
    world: &World,
    p0: &[Piece],
    p1: &[Piece],
    pushes: &mut Vec<Push>,
) -> Option<(f32, SweepStop)> {
    let c = first_contact(world, p0, p1, pushes)?;
    let vel = c.point_vel;
    let sideways = vel.z.abs() < vel.truncate().length();
    match c.body {
        Some(b) if sideways && world.bodies[b].is_pushable() => {
            let aabb = p0[c.piece].shape.compute_aabb(&p0[c.piece].pose);
            pushes.push(Push::start(
                world,
                b,
                p0[c.piece].owner.clone(),
                c.point_local,
                &aabb,
                vel,
            ));
            None
        }
        body => Some((
            c.toi,
            SweepStop::Collided {
                body,
                piece: p0[c.piece].owner.describe(world),
            },
        )),
    }
}

/// How far the point `local` (in the piece's frame) of the piece owned by `owner` moved.
fn piece_delta(p0: &[Piece], p1: &[Piece], owner: &PieceOwner, local: Vector) -> Vector {
    p0.iter()
        .zip(p1)
        .find(|(a, _)| &a.owner == owner)
        .map_or(Vector::ZERO, |(a, b)| b.pose * local - a.pose * local)
}

/// The earliest contact of any moving piece with any body (or the floor) in this step; the
/// pieces' translations and rotations are both swept.
fn first_contact(world: &World, p0: &[Piece], p1: &[Piece], pushes: &[Push]) -> Option<Contact> {
    let mut best: Option<Contact> = None;
    let aabbs = world.aabbs();
    for (i, (a, b)) in p0.iter().zip(p1).enumerate() {
        let (lin, ang) = step_motion(a, b);
        if lin.length_squared() < 1e-14 && ang.length_squared() < 1e-12 {
            // Pieces that do not move this step touch nothing new (a resting arm stays put).
            continue;
        }
        let box0 = a.shape.compute_aabb(&a.pose);
        let box1 = b.shape.compute_aabb(&b.pose);
        let swept = box0.merged(&box1);
        let point_vel = |p: Vector| lin + ang.cross(p - a.pose.translation);
        if box1.mins.z < -1e-3 && box0.mins.z >= -1e-3 {
            let toi = (box0.mins.z / (box0.mins.z - box1.mins.z)).clamp(0.0, 1.0);
            if best.as_ref().is_none_or(|c| toi < c.toi) {
                best = Some(Contact {
                    toi,
                    piece: i,
                    body: None,
                    point_vel: lin,
                    point_local: Vector::ZERO,
                });
            }
        }
        for (id, body) in world.bodies.iter().enumerate() {
            if skip_body(world, id, &a.owner, pushes) || !intersects(&swept, &aabbs[id]) {
                continue;
            }
            for part in &body.parts {
                let limit = best.as_ref().map_or(1.0, |c| c.toi);
                let part_pose = body.part_pose(part);
                if let Some((toi, local)) =
                    cast_piece(a, lin, ang, &part_pose, part.shape.as_ref(), limit)
                    && best.as_ref().is_none_or(|c| toi < c.toi)
                {
                    best = Some(Contact {
                        toi,
                        piece: i,
                        body: Some(id),
                        point_vel: point_vel(a.pose * local),
                        point_local: local,
                    });
                }
            }
        }
    }
    best
}

fn intersects(a: &Aabb, b: &Aabb) -> bool {
    a.intersects(b)
}

/// Bodies a piece does not collide with: what the robot holds, what is already being pushed,
/// what a person holds (the person gives way), and the held object's own body.
fn skip_body(world: &World, id: BodyId, owner: &PieceOwner, pushes: &[Push]) -> bool {
    let body = &world.bodies[id];
    matches!(
        body.state,
        BodyState::HeldByRobot(_) | BodyState::HeldByPerson(_)
    ) || pushes.iter().any(|p| p.moved_bodies().any(|b| b == id))
        || matches!(owner, PieceOwner::Held(_, b) if *b == id)
}

fn guard_readings(
    world: &World,
    robot: &Robot,
    motion: &Motion<'_>,
    range_m: f32,
) -> Vec<(IrSensor, f32)> {
    let Some((arm, guards)) = motion.guards else {
        return Vec::new();
    };
    let a = robot.arm(arm);
    let grasp = robot.t_map_base() * a.t_base_grasp_actual();
    guards
        .iter()
        .filter(|g| g.samples <= 1)
        .map(|g| {
            (
                g.sensor,
                ir::reading(
                    world,
                    &world.geometry.gripper,
                    &grasp,
                    a.width_m,
                    g.sensor,
                    range_m,
                ),
            )
        })
        .collect()
}

fn fired(motion: &Motion<'_>, readings: &[(IrSensor, f32)]) -> Option<(IrSensor, f32)> {
    let (_, guards) = motion.guards?;
    guards.iter().filter(|g| g.samples <= 1).find_map(|g| {
        readings
            .iter()
            .find(|(s, r)| *s == g.sensor && f64::from(*r) < g.below_m)
            .map(|(s, r)| (*s, *r))
    })
}
