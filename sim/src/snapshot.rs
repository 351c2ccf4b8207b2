//! Snapshots for offline perception tests and data sets: the current depth frame as a 16-bit
//! PNG with its intrinsics, the colour image, the camera pose, and the ground truth (every
//! body with its pose, and per-pixel body ids as a 16-bit PNG).
//!
//! Files written into the directory:
//! - `depth.png`: 16-bit grey, millimetres, 0 = no reading
//! - `intrinsics.toml`: `width`, `height`, `fx`, `fy`, `cx`, `cy`, `depth_scale = 1000.0`
//!   (raw value / depth_scale = metres)
//! - `rgb.png`: 8-bit RGB registered to the depth
//! - `camera.toml`: `t_base_camera`, `t_map_base` (as localisation believes it),
//!   `t_map_base_true`, `t_map_camera_true`, each `{ position = [x, y, z], orientation = [x, y, z, w] }`
//!   ([`read_camera_pose`] reads `t_base_camera` back)
//! - `ids.png`: 16-bit grey, body id + 1 per pixel, 65535 = floor, 0 = nothing
//! - `ground_truth.json`: the bodies (`id` as in `ids.png`, name, label, kind, state, map and
//!   camera-frame poses, map bounding box, colour, visible pixel count)

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use interfaces::Pose;
use serde::Serialize;

use crate::convert::pose_from_iso;
use crate::render::{FLOOR_ID, Rendered};
use crate::simulation::Simulation;
use crate::world::{BodyKind, BodyState, World};

/// A snapshot that could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SnapshotError {
    /// A file could not be created or written.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// A snapshot's file could not be read or is not what a snapshot holds.
    #[error("cannot read {}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What failed, with the line and column of a TOML error.
        message: String,
    },
}

/// Largest `camera.toml` [`read_camera_pose`] reads, bytes (a snapshot's is under 1 KiB).
const MAX_CAMERA_FILE_BYTES: u64 = 64 * 1024;

/// The part of `camera.toml` a reader needs: the camera's pose in the base frame, as the
/// robot's driver reported it with the frame.
#[derive(serde::Deserialize)]
struct CameraPose {
    t_base_camera: Pose,
}

/// The camera's pose in the base frame recorded in the snapshot directory `dir`
/// (`camera.toml`'s `t_base_camera`, a regular file of at most 64 KiB); `None` when the
/// directory has no `camera.toml`.
pub fn read_camera_pose(dir: &Path) -> Result<Option<Pose>, SnapshotError> {
    use std::io::Read as _;
    let path = dir.join("camera.toml");
    let read_err = |message: String| SnapshotError::Read {
        path: path.clone(),
        message,
    };
    match std::fs::metadata(&path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => {
            return Err(read_err(
                "not a regular file; a snapshot's camera.toml is read from a regular file only"
                    .into(),
            ));
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(read_err(e.to_string())),
    }
    let file = std::fs::File::open(&path).map_err(|e| read_err(e.to_string()))?;
    let mut text = String::new();
    file.take(MAX_CAMERA_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| read_err(e.to_string()))?;
    if text.len() as u64 > MAX_CAMERA_FILE_BYTES {
        return Err(read_err(format!(
            "larger than {MAX_CAMERA_FILE_BYTES} bytes; a snapshot's camera.toml is under 1 KiB"
        )));
    }
    let camera: CameraPose = toml::from_str(&text).map_err(|e| read_err(e.to_string()))?;
    let pose = camera.t_base_camera;
    let norm = pose.orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !pose.is_finite() || (norm - 1.0).abs() > 1e-3 {
        return Err(read_err(format!(
            "t_base_camera {pose:?} is not a pose; expected finite numbers and a unit quaternion \
             orientation [x, y, z, w]"
        )));
    }
    Ok(Some(pose))
}

#[derive(Serialize)]
struct CameraFile {
    stamp_s: f64,
    t_base_camera: Pose,
    t_map_base: Pose,
    t_map_base_true: Pose,
    t_map_camera_true: Pose,
}

#[derive(Serialize)]
struct TruthBody {
    id: u16,
    name: String,
    label: String,
    kind: &'static str,
    state: String,
    pose_map: Pose,
    pose_camera: Pose,
    aabb_min_m: [f32; 3],
    aabb_max_m: [f32; 3],
    colour: [u8; 3],
    pixels: usize,
}

#[derive(Serialize)]
struct TruthFile {
    width: u32,
    height: u32,
    ids_png: &'static str,
    floor_id: u16,
    bodies: Vec<TruthBody>,
}

fn write_err(path: &Path, e: impl ToString) -> SnapshotError {
    SnapshotError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    colour: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> Result<(), SnapshotError> {
    let file = std::fs::File::create(path).map_err(|e| write_err(path, e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), width, height);
    enc.set_color(colour);
    enc.set_depth(depth);
    let mut w = enc.write_header().map_err(|e| write_err(path, e))?;
    w.write_image_data(data).map_err(|e| write_err(path, e))?;
    w.finish().map_err(|e| write_err(path, e))
}

fn u16_be(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_be_bytes()).collect()
}

fn write_text(path: &Path, text: &str) -> Result<(), SnapshotError> {
    std::fs::write(path, text).map_err(|e| write_err(path, e))
}

/// Renders the current view at `width × height` and writes the snapshot files into `dir`
/// (created if missing); returns the paths written.
pub fn write(
    sim: &mut Simulation,
    dir: &Path,
    width: u32,
    height: u32,
) -> Result<Vec<PathBuf>, SnapshotError> {
    std::fs::create_dir_all(dir).map_err(|e| write_err(dir, e))?;
    let r = sim.render(width, height);
    let f = &r.frame;
    let path = |name: &str| dir.join(name);
    let grey16 = |p: &Path, values: &[u16]| {
        write_png(
            p,
            width,
            height,
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            &u16_be(values),
        )
    };
    grey16(&path("depth.png"), &f.depth_mm())?;
    grey16(&path("ids.png"), &r.ids)?;
    let mut written = vec![path("depth.png"), path("ids.png")];
    if let Some(rgb) = &f.rgb {
        write_png(
            &path("rgb.png"),
            width,
            height,
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            rgb,
        )?;
        written.push(path("rgb.png"));
    }
    let i = f.intrinsics;
    let intr = interfaces::IntrinsicsFile {
        width: Some(width),
        height: Some(height),
        fx: i.fx,
        fy: i.fy,
        cx: i.cx,
        cy: i.cy,
        depth_scale: 1000.0,
    };
    written.push(write_serialised(&path("intrinsics.toml"), || {
        toml::to_string(&intr).map_err(|e| e.to_string())
    })?);
    let cam = CameraFile {
        stamp_s: f.stamp_s,
        t_base_camera: f.t_base_camera,
        t_map_base: pose_from_iso(&crate::convert::iso_from_pose2(&f.t_map_base)),
        t_map_base_true: pose_from_iso(&sim.world.t_map_base()),
        t_map_camera_true: pose_from_iso(&r.t_map_camera),
    };
    written.push(write_serialised(&path("camera.toml"), || {
        toml::to_string(&cam).map_err(|e| e.to_string())
    })?);
    let truth = TruthFile {
        width,
        height,
        ids_png: "ids.png",
        floor_id: FLOOR_ID,
        bodies: truth_bodies(&sim.world, &r),
    };
    written.push(write_serialised(&path("ground_truth.json"), || {
        serde_json::to_string_pretty(&truth).map_err(|e| e.to_string())
    })?);
    Ok(written)
}

/// Writes the text `serialise` makes; returns the path.
fn write_serialised(
    path: &Path,
    serialise: impl FnOnce() -> Result<String, String>,
) -> Result<PathBuf, SnapshotError> {
    let text = serialise().map_err(|e| write_err(path, e))?;
    write_text(path, &text)?;
    Ok(path.to_owned())
}

/// Every body with its pose in the map and in the true camera frame.
fn truth_bodies(world: &World, r: &Rendered) -> Vec<TruthBody> {
    world
        .bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let id = u16::try_from(k + 1).unwrap_or(FLOOR_ID - 1);
            let aabb = b.aabb();
            TruthBody {
                id,
                name: b.name.clone(),
                label: b.label.clone(),
                kind: match b.kind {
                    BodyKind::Wall => "wall",
                    BodyKind::Furniture { .. } => "furniture",
                    BodyKind::Container(_) => "container",
                    BodyKind::Object => "object",
                    BodyKind::Person(_) => "person",
                },
                state: match b.state {
                    BodyState::Upright => "upright".to_owned(),
                    BodyState::Fallen => "fallen".to_owned(),
                    BodyState::HeldByRobot(a) => format!("held by the {a} gripper"),
                    BodyState::HeldByPerson(p) => format!(
                        "held by {}",
                        world.people.get(p).map_or("a person", |x| x.name.as_str())
                    ),
                },
                pose_map: pose_from_iso(&b.pose),
                pose_camera: pose_from_iso(&r.t_map_camera.inv_mul(&b.pose)),
                aabb_min_m: aabb.mins.to_array(),
                aabb_max_m: aabb.maxs.to_array(),
                colour: b.colour,
                pixels: r.ids.iter().filter(|x| **x == id).count(),
            }
        })
        .collect()
}
