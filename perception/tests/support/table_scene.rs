//! Table-top scenes for tests: boxes and cylinders standing on a table top above a floor, seen
//! by the simulator's depth camera ([`sim::DepthCamera`]: its ray caster and Kinect-like noise
//! model, or exact depth).

use interfaces::DepthFrame;

/// A solid standing on the table top.
#[derive(Debug, Clone, Copy)]
pub enum Solid {
    /// A box `length × width × height` centred at `(x, y)`, turned by `yaw_rad`.
    Box {
        x: f64,
        y: f64,
        yaw_rad: f64,
        length: f64,
        width: f64,
        height: f64,
    },
    /// A vertical cylinder.
    Cylinder {
        x: f64,
        y: f64,
        radius: f64,
        height: f64,
    },
}

impl Solid {
    /// Centre of the solid, base frame, for a table top at `table_m`.
    #[allow(dead_code)] // Not every test crate that includes this module uses it.
    pub fn centre(&self, table_m: f64) -> [f64; 3] {
        match *self {
            Solid::Box { x, y, height, .. } | Solid::Cylinder { x, y, height, .. } => {
                [x, y, table_m + height / 2.0]
            }
        }
    }

    /// Extents `[long side, short side, height]`.
    #[allow(dead_code)]
    pub fn extents(&self) -> [f64; 3] {
        match *self {
            Solid::Box {
                length,
                width,
                height,
                ..
            } => [length.max(width), length.min(width), height],
            Solid::Cylinder { radius, height, .. } => [2.0 * radius, 2.0 * radius, height],
        }
    }

    /// The solid as a scenario's `[[object]]` table named `name` on the table.
    fn scenario_object(&self, name: &str) -> String {
        let (shape, [x, y], yaw_rad) = match *self {
            Solid::Box {
                x,
                y,
                yaw_rad,
                length,
                width,
                height,
            } => (
                format!("{{ box = {{ size_m = [{length}, {width}, {height}] }} }}"),
                [x, y],
                yaw_rad,
            ),
            Solid::Cylinder {
                x,
                y,
                radius,
                height,
            } => (
                format!("{{ cylinder = {{ radius_m = {radius}, height_m = {height} }} }}"),
                [x, y],
                0.0,
            ),
        };
        format!(
            "[[object]]\nname = \"{name}\"\nshape = {shape}\nmass_kg = 0.2\ncolour = [200, 60, 40]\n\
             on = \"table\"\nplacement = {{ fixed = {{ x_m = {x}, y_m = {y}, yaw_deg = {} }} }}\n",
            yaw_rad.to_degrees()
        )
    }
}

/// A table-top scene and the camera looking at it.
#[derive(Debug, Clone)]
pub struct TableScene {
    /// Height of the table top, metres.
    pub table_m: f64,
    /// The table top's extent `[x_min, x_max, y_min, y_max]` in the base frame.
    pub table_xy: [f64; 4],
    /// Objects on it.
    pub solids: Vec<Solid>,
    /// Camera height above the floor, metres.
    pub camera_height_m: f64,
    /// Camera pitch below horizontal, radians.
    pub pitch_rad: f64,
}

impl TableScene {
    /// The tests' table: top at 0.74 m over `x` 0.35–1.3 m, `y` ±0.7 m, seen by a camera 1.35 m
    /// high pitched 45° down, with `solids` on it.
    pub fn dining_table(solids: Vec<Solid>) -> Self {
        TableScene {
            table_m: 0.74,
            table_xy: [0.35, 1.3, -0.7, 0.7],
            camera_height_m: 1.35,
            pitch_rad: 45f64.to_radians(),
            solids,
        }
    }

    /// The simulator's depth camera at `width × height`: at `(0, 0, height)` looking along +x,
    /// pitched down (the scene's base frame is the simulator's map).
    fn camera(&self, width: u32, height: u32) -> sim::DepthCamera {
        let h = self.camera_height_m;
        let target = [self.pitch_rad.tan().recip() * h, 0.0, 0.0];
        sim::DepthCamera::looking_at([0.0, 0.0, h], target, (width, height))
            .expect("the camera looks down at the table")
    }

    /// The world of the simulator: the table, the solids on it, the floor.
    fn world(&self) -> sim::World {
        let [x0, x1, y0, y1] = self.table_xy;
        let mut toml = format!(
            "[scenario]\nname = \"table\"\ntree = \"none.xml\"\ntime_limit_s = 60\n\
             start = {{ x_m = -1.0, y_m = 0.0, yaw_deg = 0.0 }}\n\
             [[furniture]]\nname = \"table\"\nkind = \"table\"\ncenter_m = [{}, {}]\n\
             size_m = [{}, {}]\nheight_m = {}\n",
            (x0 + x1) / 2.0,
            (y0 + y1) / 2.0,
            x1 - x0,
            y1 - y0,
            self.table_m
        );
        for (k, solid) in self.solids.iter().enumerate() {
            toml.push_str(&solid.scenario_object(&format!("solid{k}")));
        }
        let scenario = sim::Scenario::parse(&toml).unwrap_or_else(|e| panic!("{e}\n{toml}"));
        sim::World::build(&scenario, 1).unwrap_or_else(|e| panic!("{e}\n{toml}"))
    }

    /// Renders a `width × height` depth frame with the simulator's Kinect-like noise from
    /// `seed`.
    pub fn render(&self, width: u32, height: u32, seed: u64) -> DepthFrame {
        self.camera(width, height).render(&self.world(), seed).frame
    }
}
