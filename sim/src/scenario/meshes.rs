//! The convex parts of `mesh` object shapes, read from Wavefront OBJ files: each object or
//! group (`o`, `g`) in the file is one convex part, the convex hull of the vertices its faces
//! use. That is the form convex decompositions (V-HACD, CoACD) write and simulators load as
//! collision meshes; `sim/examples/object_meshes.rs` decomposes the repository's meshes
//! offline and writes their parts so. The reader checks the file against size limits, scales
//! it to metres and recentres it on its bounding box.
//!
//! The convex parts are the body's collision shape and what the depth camera sees, so the
//! physics (contacts and their face normals, sweeps, support) works on them as on any other
//! part. A mesh is read once per scenario load; trials and worlds built from the scenario
//! share it.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parry3d::math::Vector;
use parry3d::shape::SharedShape;

use super::file_read::read_bounded;
use super::schema::{ScenarioFile, ShapeSpec};

/// The largest OBJ file read, bytes.
pub const MAX_MESH_FILE_BYTES: u64 = 8 * 1024 * 1024;
/// Most vertices (`v` lines) a mesh file may have.
pub const MAX_MESH_VERTICES: usize = 20_000;
/// Most convex parts (objects or groups with faces) a mesh file may have.
pub const MAX_CONVEX_PARTS: usize = 32;
/// Most corners of a mesh's convex parts in all (the repository's meshes have about 1,500).
pub const MAX_HULL_POINTS: usize = 4096;
/// Smallest and largest extent of a mesh along each axis after scaling, metres.
pub const MESH_EXTENT_M: [f32; 2] = [0.005, 1.0];
/// How far, relative to its bounding box's diagonal, a part's points must reach out of the
/// plane through three of them for the part to be a solid.
const FLAT_PART_TOLERANCE: f32 = 1e-4;

/// A mesh read for an object: its convex parts in the object's frame (metres, origin at the
/// centre of the bounding box of every part, z up).
#[derive(Clone)]
pub struct ObjectMesh {
    /// The file it was read from (resolved against the scenario's directory).
    pub path: PathBuf,
    /// The scale applied to the file's coordinates.
    pub scale: f64,
    /// Each part's name (the `o`/`g` line's) and the points its hull was built from, metres.
    pub part_points_m: Vec<(String, Vec<Vector>)>,
    /// The convex parts and where each one's origin (the centre of its bounding box) is.
    pub parts: Vec<(Vector, SharedShape)>,
}

impl std::fmt::Debug for ObjectMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectMesh")
            .field("path", &self.path)
            .field("scale", &self.scale)
            .field(
                "points",
                &self
                    .part_points_m
                    .iter()
                    .map(|(_, p)| p.len())
                    .sum::<usize>(),
            )
            .field("parts", &self.parts.len())
            .finish()
    }
}

impl PartialEq for ObjectMesh {
    /// Meshes are equal when they were read from the same file with the same scale and have
    /// the same parts' points (the hulls are a function of these).
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
            && self.scale == other.scale
            && self.part_points_m == other.part_points_m
    }
}

/// The meshes of a scenario's objects, by object name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Meshes {
    by_object: BTreeMap<String, Arc<ObjectMesh>>,
}

impl Meshes {
    /// The mesh of the object named `object`, when its shape is a mesh.
    pub fn get(&self, object: &str) -> Option<&ObjectMesh> {
        self.by_object.get(object).map(Arc::as_ref)
    }
}

/// A mesh file that could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct MeshError {
    /// The file.
    pub path: PathBuf,
    /// The line the reader stopped at, when the file's text is at fault.
    pub line: Option<usize>,
    /// What is wrong and what would be valid.
    pub message: String,
}

/// One object whose mesh could not be read.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ObjectMeshError {
    /// The object's name.
    pub object: String,
    /// The field: `object[cup].shape.mesh.file`.
    pub field: String,
    /// The `file` as the scenario gives it.
    pub file: String,
    /// Why.
    pub error: MeshError,
}

/// Reads the mesh of every object whose shape is a mesh, with files relative to `dir`, or
/// the first object whose mesh cannot be read; a file two objects use with the same scale is
/// read once.
pub(super) fn load_all(file: &ScenarioFile, dir: &Path) -> Result<Meshes, Box<ObjectMeshError>> {
    let mut read: BTreeMap<(PathBuf, u64), Arc<ObjectMesh>> = BTreeMap::new();
    let mut meshes = Meshes::default();
    for o in &file.objects {
        let ShapeSpec::Mesh { file, scale } = &o.shape else {
            continue;
        };
        let path = dir.join(file);
        let key = (path.clone(), scale.to_bits());
        let mesh = match read.get(&key) {
            Some(m) => Arc::clone(m),
            None => {
                let m = Arc::new(load(&path, *scale).map_err(|error| {
                    Box::new(ObjectMeshError {
                        object: o.name.clone(),
                        field: format!("object[{}].shape.mesh.file", o.name),
                        file: file.clone(),
                        error,
                    })
                })?);
                read.insert(key, Arc::clone(&m));
                m
            }
        };
        meshes.by_object.insert(o.name.clone(), mesh);
    }
    Ok(meshes)
}

/// Reads one OBJ file: every object or group with faces is a convex part, the hull of the
/// vertices its faces use (polygons, normals, texture coordinates, materials and other
/// statements are not needed and ignored); scales it by `scale` and recentres it on its
/// bounding box.
pub fn load(path: &Path, scale: f64) -> Result<ObjectMesh, MeshError> {
    let error = |line: Option<usize>, message: String| MeshError {
        path: path.to_owned(),
        line,
        message,
    };
    let bytes = read_bounded(path, MAX_MESH_FILE_BYTES, "mesh file").map_err(|m| error(None, m))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|b| **b == b'\n')
            .count()
            + 1;
        error(
            Some(line),
            "not UTF-8 text; expected a Wavefront OBJ file (`v x y z`, `f i j k …`)".into(),
        )
    })?;
    let (vertices, parts) = read_obj(text).map_err(|(line, m)| error(Some(line), m))?;
    let (centre, scale_f) = bounds(&vertices, scale).map_err(|m| error(None, m))?;
    // Every part may use every vertex: the parts' points together are bounded as the file's
    // are, and so are their hulls, whose points every ray and contact visits.
    let used: usize = parts.iter().map(|p| p.vertices.len()).sum();
    if used > MAX_MESH_VERTICES {
        return Err(error(
            None,
            format!(
                "the parts use {used} vertices in all (a vertex shared by two parts counts \
                 twice); at most {MAX_MESH_VERTICES}"
            ),
        ));
    }
    let mut hull_points = 0usize;
    let mut part_points_m = Vec::with_capacity(parts.len());
    let mut shapes = Vec::with_capacity(parts.len());
    for part in parts {
        let points: Vec<Vector> = part
            .vertices
            .iter()
            .map(|&i| {
                let v = vertices[i];
                Vector::new(v[0], v[1], v[2]) * scale_f - centre
            })
            .collect();
        let shape = convex_part(&points).map_err(|m| {
            error(
                Some(part.line),
                format!("part `{}` (from this line): {m}", part.name),
            )
        })?;
        hull_points += shape
            .1
            .as_convex_polyhedron()
            .map_or(0, |hull| hull.points().len());
        if hull_points > MAX_HULL_POINTS {
            return Err(error(
                Some(part.line),
                format!(
                    "the parts' convex hulls up to part `{}` have {hull_points} corners in all; \
                     at most {MAX_HULL_POINTS} (simplify the parts)",
                    part.name
                ),
            ));
        }
        shapes.push(shape);
        part_points_m.push((part.name, points));
    }
    Ok(ObjectMesh {
        path: path.to_owned(),
        scale,
        part_points_m,
        parts: shapes,
    })
}

/// One object or group of an OBJ file.
struct ObjPart {
    /// Its name, or `unnamed` when the faces precede any `o`/`g` line.
    name: String,
    /// The line that starts it (its `o`/`g` line, or its first face).
    line: usize,
    /// The vertices its faces use, each once, as indices into the file's vertices.
    vertices: Vec<usize>,
}

/// The vertices (file units) and the parts of an OBJ file's text, or the first bad line and
/// why.
#[allow(clippy::type_complexity)]
fn read_obj(text: &str) -> Result<(Vec<[f32; 3]>, Vec<ObjPart>), (usize, String)> {
    let mut vertices: Vec<[f32; 3]> = Vec::new();
    let mut parts: Vec<ObjPart> = Vec::new();
    // The part being read and whether each vertex is already in it.
    let mut current: Option<ObjPart> = None;
    let mut in_current: Vec<bool> = Vec::new();
    let finish =
        |current: &mut Option<ObjPart>, parts: &mut Vec<ObjPart>, line: usize| match current.take()
        {
            Some(p) if !p.vertices.is_empty() => {
                if parts.len() == MAX_CONVEX_PARTS {
                    return Err((
                        line,
                        format!(
                            "more than {MAX_CONVEX_PARTS} parts (objects or groups with faces); \
                             a mesh may have at most {MAX_CONVEX_PARTS}"
                        ),
                    ));
                }
                parts.push(p);
                Ok(())
            }
            _ => Ok(()),
        };
    let mut last_line = 0;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        last_line = line;
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        match tokens.next() {
            Some("v") => {
                if vertices.len() == MAX_MESH_VERTICES {
                    return Err((
                        line,
                        format!(
                            "more than {MAX_MESH_VERTICES} vertices; a mesh may have at most \
                             {MAX_MESH_VERTICES} (simplify it or decompose it into fewer points)"
                        ),
                    ));
                }
                let mut v = [0.0f32; 3];
                for (k, c) in v.iter_mut().enumerate() {
                    let token = tokens.next().ok_or_else(|| {
                        (
                            line,
                            format!(
                                "vertex {} has {k} coordinates; expected `v x y z`",
                                vertices.len() + 1
                            ),
                        )
                    })?;
                    *c = token
                        .parse::<f32>()
                        .ok()
                        .filter(|c| c.is_finite())
                        .ok_or_else(|| {
                            (
                                line,
                                format!(
                                    "vertex {}: coordinate `{token}` is not a finite number; \
                                     expected `v x y z`",
                                    vertices.len() + 1
                                ),
                            )
                        })?;
                }
                vertices.push(v);
                in_current.push(false);
            }
            Some("f") => {
                let part = current.get_or_insert_with(|| ObjPart {
                    name: "unnamed".to_owned(),
                    line,
                    vertices: Vec::new(),
                });
                let mut corners = 0;
                for token in tokens {
                    // `i`, `i/t`, `i//n` or `i/t/n`: only the vertex index is used.
                    let index = token.split('/').next().unwrap_or("");
                    let i = face_index(index, vertices.len()).ok_or_else(|| {
                        (
                            line,
                            format!(
                                "face vertex `{token}`: the file has {} vertices before this \
                                 line; expected 1 to {0} or −1 to −{0}",
                                vertices.len()
                            ),
                        )
                    })?;
                    if !in_current[i] {
                        in_current[i] = true;
                        part.vertices.push(i);
                    }
                    corners += 1;
                }
                if corners < 3 {
                    return Err((
                        line,
                        format!("a face with {corners} vertices; expected `f i j k …`"),
                    ));
                }
            }
            Some(kind @ ("o" | "g")) => {
                if let Some(p) = &current {
                    p.vertices.iter().for_each(|&i| in_current[i] = false);
                }
                finish(&mut current, &mut parts, line)?;
                let name: Vec<&str> = tokens.collect();
                current = Some(ObjPart {
                    name: if name.is_empty() {
                        format!("unnamed `{kind}`")
                    } else {
                        name.join(" ")
                    },
                    line,
                    vertices: Vec::new(),
                });
            }
            _ => {}
        }
    }
    finish(&mut current, &mut parts, last_line)?;
    if parts.is_empty() {
        return Err((
            last_line.max(1),
            "no faces; expected a Wavefront OBJ file (`v x y z`, `f i j k …`) whose objects \
             or groups are the convex parts"
                .into(),
        ));
    }
    Ok((vertices, parts))
}

/// The 0-based vertex of an OBJ face index (1-based, or negative counting back from the last
/// vertex read), when it names one of the `count` vertices read so far.
fn face_index(token: &str, count: usize) -> Option<usize> {
    let i: i64 = token.parse().ok()?;
    let count = i64::try_from(count).ok()?;
    let zero_based = if i > 0 { i - 1 } else { count + i };
    (0..count)
        .contains(&zero_based)
        .then_some(zero_based as usize)
}

/// The centre of the vertices' bounding box in metres and the scale as `f32`; an error unless
/// every extent is within [`MESH_EXTENT_M`].
fn bounds(vertices: &[[f32; 3]], scale: f64) -> Result<(Vector, f32), String> {
    let scale = scale as f32;
    let (lo, hi) = vertices.iter().fold(
        (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
        |(lo, hi), v| {
            let p = Vector::new(v[0], v[1], v[2]) * scale;
            (lo.min(p), hi.max(p))
        },
    );
    let extent = hi - lo;
    let [min, max] = MESH_EXTENT_M;
    if !extent.is_finite() || extent.min_element() < min || extent.max_element() > max {
        return Err(format!(
            "the mesh spans {:.4} × {:.4} × {:.4} m at scale {scale}; expected {min} to {max} m \
             along each axis (a file in millimetres needs `scale = 0.001`)",
            extent.x, extent.y, extent.z
        ));
    }
    Ok(((lo + hi) / 2.0, scale))
}

/// The convex hull of a part's points, recentred on their bounding box, with that centre; an
/// error (never a panic) unless the points span a solid.
pub(crate) fn convex_part(points: &[Vector]) -> Result<(Vector, SharedShape), String> {
    if points.len() < 4 {
        return Err(format!(
            "{} distinct vertices; a convex part needs at least 4 that are not in one plane",
            points.len()
        ));
    }
    if !points.iter().all(|p| p.is_finite()) {
        return Err("a vertex is not finite; expected finite coordinates".into());
    }
    let (lo, hi) = points.iter().fold(
        (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let centre = (lo + hi) / 2.0;
    let centred: Vec<Vector> = points.iter().map(|p| *p - centre).collect();
    let flat = || {
        "its vertices lie in one plane or on one line; a convex part needs at least 4 that \
         are not in one plane"
            .to_owned()
    };
    if out_of_plane(&centred) <= FLAT_PART_TOLERANCE * (hi - lo).length() {
        return Err(flat());
    }
    // Validated as above, parry should not panic; a panic it still raises is this part's
    // error, not the process's end.
    match catch_unwind(AssertUnwindSafe(|| SharedShape::convex_hull(&centred))) {
        Ok(Some(hull)) => Ok((centre, hull)),
        Ok(None) => Err(flat()),
        Err(_) => Err(
            "the convex hull of its vertices could not be computed (numerically \
                       degenerate: nearly coincident or nearly coplanar vertices?)"
                .into(),
        ),
    }
}

/// How far the farthest point lies from the plane through three well-spread points: the
/// first point, the point farthest from it and the point farthest from the line through both.
fn out_of_plane(points: &[Vector]) -> f32 {
    let farthest = |key: &dyn Fn(Vector) -> f32| {
        points
            .iter()
            .copied()
            .max_by(|a, b| key(*a).total_cmp(&key(*b)))
            .unwrap_or(Vector::ZERO)
    };
    let a = points[0];
    let b = farthest(&|p| (p - a).length_squared());
    let ab = (b - a).normalize_or_zero();
    let c = farthest(&|p| {
        let d = p - a;
        (d - ab * d.dot(ab)).length_squared()
    });
    let normal = ab.cross(c - a).normalize_or_zero();
    if normal == Vector::ZERO {
        return 0.0;
    }
    points
        .iter()
        .map(|p| (*p - a).dot(normal).abs())
        .fold(0.0, f32::max)
}
