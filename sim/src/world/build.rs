//! Building a world from a scenario: walls with doors, furniture, containers, people, objects
//! and the robot at its start pose.

use std::collections::BTreeSet;

use interfaces::{Pose2, RobotGeometry};
use parry3d::math::{Pose as Iso, Rotation, Vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::shapes::{
    container_parts, furniture_parts, object_parts, person_hand_local, person_parts, wall_part,
};
use super::{Body, BodyKind, BodyState, Door, Person, Room, World, WorldError};
use crate::robot::Robot;
use crate::scenario::{
    ContainerSpec, DEFAULT_FRICTION, DoorSpec, FurnitureSpec, ObjectSpec, Pose2Spec, RoomSpec,
    Scenario, WallSide,
};

/// Torso lift the robot starts with, metres.
pub const START_LIFT_M: f32 = 0.60;
/// How far beyond a person's hand point an object held out by one end begins, metres.
const FINGERTIPS_M: f32 = 0.04;

fn pose2(p: &Pose2Spec) -> Pose2 {
    Pose2::new(p.x_m, p.y_m, p.yaw_deg.to_radians())
}

fn label_or_name(label: &str, name: &str) -> String {
    if label.is_empty() {
        name.to_owned()
    } else {
        label.to_owned()
    }
}

impl World {
    /// Builds the world of a checked scenario; `seed` draws the random placements and the
    /// initial localisation error.
    pub fn build(scenario: &Scenario, seed: u64) -> Result<World, WorldError> {
        let f = &scenario.file;
        let start = pose2(&f.scenario.start);
        let mut world = World {
            bodies: Vec::new(),
            people: Vec::new(),
            rooms: Vec::new(),
            doors: Vec::new(),
            robot: Robot::new(start, START_LIFT_M),
            geometry: RobotGeometry::cosero().with_lift(f64::from(START_LIFT_M)),
            events: Vec::new(),
            doors_passed: BTreeSet::new(),
            time_s: 0.0,
            ir_noise: (
                f.sim.execution_error().ir_sigma_m as f32,
                seed ^ 0x1E5E_9503,
            ),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for room in &f.rooms {
            world.add_room(room);
        }
        for fu in &f.furniture {
            world.add_furniture(fu)?;
        }
        for c in &f.containers {
            world.add_container(c, &mut rng)?;
        }
        world.add_people(scenario)?;
        for o in &f.objects {
            world.add_object(scenario, o, &mut rng)?;
        }
        world.place_robot(
            &mut rng,
            f.sim.localisation_error_m as f32,
            f.sim.localisation_error_deg as f32,
        )?;
        Ok(world)
    }

    fn add_furniture(&mut self, fu: &FurnitureSpec) -> Result<(), WorldError> {
        let (parts, surfaces) = furniture_parts(fu);
        let body = Body {
            name: fu.name.clone(),
            label: fu.name.clone(),
            kind: BodyKind::Furniture { surfaces },
            parts,
            pose: Iso::from_parts(
                Vector::new(fu.center_m[0] as f32, fu.center_m[1] as f32, 0.0),
                Rotation::from_rotation_z((fu.yaw_deg as f32).to_radians()),
            ),
            colour: fu.colour,
            mass_kg: 0.0,
            friction: DEFAULT_FRICTION as f32,
            deformable: false,
            depth_invisible: false,
            state: BodyState::Upright,
        };
        if let Some(other) = self.first_overlap(&body, &body.pose, None) {
            return Err(WorldError::Overlap {
                a: fu.name.clone(),
                b: self.bodies[other].name.clone(),
            });
        }
        self.bodies.push(body);
        Ok(())
    }

    fn add_container(&mut self, c: &ContainerSpec, rng: &mut ChaCha8Rng) -> Result<(), WorldError> {
        let (parts, opening) = container_parts(c);
        let body = Body {
            name: c.name.clone(),
            label: label_or_name(&c.label, &c.name),
            kind: BodyKind::Container(opening),
            parts,
            pose: Iso::IDENTITY,
            colour: c.colour,
            mass_kg: c.mass_kg as f32,
            friction: c.friction as f32,
            deformable: false,
            depth_invisible: false,
            state: BodyState::Upright,
        };
        self.place(body, &c.on, &c.placement, rng)?;
        Ok(())
    }

    fn add_object(
        &mut self,
        scenario: &Scenario,
        o: &ObjectSpec,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), WorldError> {
        let body = Body {
            name: o.name.clone(),
            label: label_or_name(&o.label, &o.name),
            kind: BodyKind::Object,
            parts: object_parts(&o.name, &o.shape, &scenario.meshes)?,
            pose: Iso::IDENTITY,
            colour: o.colour,
            mass_kg: o.mass_kg as f32,
            friction: o.friction as f32,
            deformable: o.deformable,
            depth_invisible: o.depth_invisible,
            state: BodyState::Upright,
        };
        match (&o.on, &o.placement) {
            (Some(on), Some(placement)) => self.place(body, on, placement, rng).map(|_| ()),
            _ => self.give_to_person(scenario, body),
        }
    }

    fn add_room(&mut self, room: &RoomSpec) {
        let (t, h) = (room.wall_thickness_m as f32, room.wall_height_m as f32);
        let [x0, y0] = room.min_m.map(|v| v as f32);
        let [x1, y1] = room.max_m.map(|v| v as f32);
        let half = t / 2.0;
        let sides = [
            (WallSide::South, [x0 - t, y0 - half], [x1 + t, y0 - half]),
            (WallSide::North, [x0 - t, y1 + half], [x1 + t, y1 + half]),
            (WallSide::West, [x0 - half, y0], [x0 - half, y1]),
            (WallSide::East, [x1 + half, y0], [x1 + half, y1]),
        ];
        for (side, a, b) in sides {
            let along_x = matches!(side, WallSide::North | WallSide::South);
            let k = usize::from(!along_x);
            let mut doors: Vec<&DoorSpec> = room.doors.iter().filter(|d| d.wall == side).collect();
            doors.sort_by(|p, q| p.center_m.total_cmp(&q.center_m));
            let mut cursor = a[k];
            let mut parts = Vec::new();
            for d in doors {
                let (lo, hi) = (
                    (d.center_m - d.width_m / 2.0) as f32,
                    (d.center_m + d.width_m / 2.0) as f32,
                );
                let (mut pa, mut pb) = (a, b);
                pa[k] = cursor;
                pb[k] = lo;
                if lo > cursor + 1e-3 {
                    parts.push(wall_part(pa, pb, t, h));
                }
                let (mut da, mut db) = (a, a);
                da[k] = lo;
                db[k] = hi;
                self.doors.push(Door {
                    name: d.name.clone(),
                    a_m: da,
                    b_m: db,
                });
                cursor = hi;
            }
            if b[k] > cursor + 1e-3 {
                let mut pa = a;
                pa[k] = cursor;
                parts.push(wall_part(pa, b, t, h));
            }
            let name = format!("{}_wall_{}", room.name, format!("{side:?}").to_lowercase());
            self.bodies.push(Body {
                label: name.clone(),
                name,
                kind: BodyKind::Wall,
                parts,
                pose: Iso::IDENTITY,
                colour: room.colour,
                mass_kg: 0.0,
                friction: DEFAULT_FRICTION as f32,
                deformable: false,
                depth_invisible: false,
                state: BodyState::Upright,
            });
        }
        self.rooms.push(Room {
            name: room.name.clone(),
            min_m: [x0, y0],
            max_m: [x1, y1],
        });
    }

    fn add_people(&mut self, scenario: &Scenario) -> Result<(), WorldError> {
        for (i, p) in scenario.file.people.iter().enumerate() {
            let pose = pose2(&p.pose);
            let body = Body {
                name: p.name.clone(),
                label: "person".to_owned(),
                kind: BodyKind::Person(i),
                parts: person_parts(p.height_m as f32),
                pose: crate::convert::iso_from_pose2(&pose),
                colour: p.colour,
                mass_kg: 0.0,
                friction: DEFAULT_FRICTION as f32,
                deformable: false,
                depth_invisible: false,
                state: BodyState::Upright,
            };
            if let Some(other) = self.first_overlap(&body, &body.pose, None) {
                return Err(WorldError::Overlap {
                    a: p.name.clone(),
                    b: self.bodies[other].name.clone(),
                });
            }
            self.bodies.push(body);
            self.people.push(Person {
                name: p.name.clone(),
                body: self.bodies.len() - 1,
                pose,
                height_m: p.height_m as f32,
                reach_m: p.reach_m as f32,
                takes: p.takes,
                holds: None,
                grabbing: None,
            });
        }
        Ok(())
    }

    /// Puts a body into the hand of the person whose `holds` names it.
    fn give_to_person(&mut self, scenario: &Scenario, mut body: Body) -> Result<(), WorldError> {
        let name = body.name.clone();
        let holder = scenario
            .file
            .people
            .iter()
            .position(|p| p.holds.as_deref() == Some(name.as_str()));
        let Some(pi) = holder else {
            return Err(WorldError::RestsOnNothing {
                body: name,
                support: "nothing (no `on`, and no person holds it)".to_owned(),
                x_m: 0.0,
                y_m: 0.0,
            });
        };
        let person = &self.people[pi];
        let hand =
            crate::convert::iso_from_pose2(&person.pose) * person_hand_local(person.height_m);
        // Held out by one end in the fingertips: centred at the hand's height, just beyond
        // the hand along the person's facing (clear of the forearm).
        let local = body.local_aabb();
        let yaw = person.pose.yaw_rad as f32;
        let ahead = FINGERTIPS_M + (local.maxs.x - local.mins.x) / 2.0;
        let facing = Vector::new(yaw.cos(), yaw.sin(), 0.0);
        let centre_z = -(local.mins.z + local.maxs.z) / 2.0;
        body.pose = Iso::from_parts(
            hand + facing * ahead + Vector::new(0.0, 0.0, centre_z),
            Rotation::from_rotation_z(yaw),
        );
        body.state = BodyState::HeldByPerson(pi);
        self.bodies.push(body);
        let id = self.bodies.len() - 1;
        self.people[pi].holds = Some(id);
        Ok(())
    }

    /// Draws the initial localisation error and checks the robot stands free.
    fn place_robot(
        &mut self,
        rng: &mut ChaCha8Rng,
        error_m: f32,
        error_deg: f32,
    ) -> Result<(), WorldError> {
        self.robot.localisation_error = draw_localisation_error(rng, error_m, error_deg);
        let base = self.robot.t_map_base();
        for (name, shape, t_base_part) in
            crate::robot::hand::body_pieces(self.robot.torso_lift_m, 0.0)
        {
            let probe = Body {
                name: name.to_owned(),
                label: name.to_owned(),
                kind: BodyKind::Wall,
                parts: vec![super::Part {
                    shape,
                    local: t_base_part,
                }],
                pose: base,
                colour: [0; 3],
                mass_kg: 0.0,
                friction: DEFAULT_FRICTION as f32,
                deformable: false,
                depth_invisible: false,
                state: BodyState::Upright,
            };
            if let Some(other) = self.first_overlap(&probe, &base, None) {
                return Err(WorldError::Overlap {
                    a: format!("robot {name} at the start pose"),
                    b: self.bodies[other].name.clone(),
                });
            }
        }
        Ok(())
    }
}

/// A localisation error drawn uniformly within the bounds: `[-error_m, error_m]` in x and y,
/// `[-error_deg, error_deg]` in heading.
pub fn draw_localisation_error(rng: &mut ChaCha8Rng, error_m: f32, error_deg: f32) -> Pose2 {
    let mut u = |b: f64| {
        if b > 0.0 {
            rng.random_range(-b..=b)
        } else {
            0.0
        }
    };
    Pose2::new(
        u(f64::from(error_m)),
        u(f64::from(error_m)),
        u(f64::from(error_deg)).to_radians(),
    )
}
