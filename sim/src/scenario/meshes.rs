//! The triangle meshes of `mesh` object shapes: read from Wavefront OBJ files with `tobj`,
//! checked against size limits, scaled to metres, recentred on their bounding box and
//! decomposed into convex parts with parry's VHACD.
//!
//! The convex parts are the body's collision shape and what the depth camera sees, so the
//! physics (contacts and their face normals, sweeps, support) works on them as on any other
//! part. A mesh is read once per scenario load; trials and worlds built from the scenario
//! share it.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parry3d::math::Vector;
use parry3d::shape::SharedShape;
use parry3d::transformation::vhacd::{VHACD, VHACDParameters};

use super::schema::{ScenarioFile, ShapeSpec};

/// The largest OBJ file read, bytes.
pub const MAX_MESH_FILE_BYTES: u64 = 8 * 1024 * 1024;
/// Most triangles a mesh may have (after polygons are split into triangles).
pub const MAX_MESH_TRIANGLES: usize = 20_000;
/// Smallest and largest extent of a mesh along each axis after scaling, metres.
pub const MESH_EXTENT_M: [f32; 2] = [0.005, 1.0];
/// The convex part count asked of VHACD; it splits the mesh at most `log2` of this plus one
/// times, so a decomposition has at most twice as many parts ([`MAX_CONVEX_PARTS`]).
const REQUESTED_CONVEX_PARTS: u32 = 16;
/// Most convex parts a mesh is decomposed into.
pub const MAX_CONVEX_PARTS: usize = 2 * REQUESTED_CONVEX_PARTS as usize;
/// Voxels along the mesh's longest extent in the decomposition (1.6 mm for a 10 cm cup).
pub const DECOMPOSITION_RESOLUTION: u32 = 64;
/// Largest concavity VHACD leaves in a part (its default is 0.01; lower keeps a cup's
/// handle hole open).
pub const DECOMPOSITION_CONCAVITY: f32 = 0.001;

/// A mesh read for an object: its triangles and their convex decomposition, both in the
/// object's frame (metres, origin at the centre of the bounding box, z up).
#[derive(Clone)]
pub struct ObjectMesh {
    /// The file it was read from (resolved against the scenario's directory).
    pub path: PathBuf,
    /// The scale applied to the file's coordinates.
    pub scale: f64,
    /// Vertices, metres.
    pub vertices_m: Vec<Vector>,
    /// Triangles as indices into `vertices_m`.
    pub triangles: Vec<[u32; 3]>,
    /// The convex parts and where each one's origin (the centre of its bounding box) is.
    pub parts: Vec<(Vector, SharedShape)>,
}

impl std::fmt::Debug for ObjectMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObjectMesh")
            .field("path", &self.path)
            .field("scale", &self.scale)
            .field("vertices", &self.vertices_m.len())
            .field("triangles", &self.triangles.len())
            .field("parts", &self.parts.len())
            .finish()
    }
}

impl PartialEq for ObjectMesh {
    /// Meshes are equal when they were read from the same file with the same scale and have
    /// the same triangles (the decomposition is a function of these).
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
            && self.scale == other.scale
            && self.vertices_m == other.vertices_m
            && self.triangles == other.triangles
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

/// Reads one OBJ file (every object and group in it joined, polygons split into triangles,
/// materials, normals and texture coordinates ignored), scales it by `scale`, recentres it on
/// its bounding box and decomposes it into convex parts.
pub fn load(path: &Path, scale: f64) -> Result<ObjectMesh, MeshError> {
    let error = |line: Option<usize>, message: String| MeshError {
        path: path.to_owned(),
        line,
        message,
    };
    let metadata = std::fs::metadata(path).map_err(|e| error(None, e.to_string()))?;
    if !metadata.is_file() {
        return Err(error(None, "not a regular file".into()));
    }
    if metadata.len() > MAX_MESH_FILE_BYTES {
        return Err(error(
            None,
            format!(
                "{} bytes; a mesh file may have at most {MAX_MESH_FILE_BYTES}",
                metadata.len()
            ),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| error(None, e.to_string()))?;
    let (vertices, triangles) = read_obj(&bytes).map_err(|(line, m)| error(line, m))?;
    let vertices_m = scaled_and_centred(&vertices, scale).map_err(|m| error(None, m))?;
    let parts = convex_parts(&vertices_m, &triangles);
    if parts.is_empty() {
        return Err(error(
            None,
            "the convex decomposition found no solid part: the triangles enclose no volume".into(),
        ));
    }
    Ok(ObjectMesh {
        path: path.to_owned(),
        scale,
        vertices_m,
        triangles,
        parts,
    })
}

/// Vertices (file units) and triangles of an OBJ file's text, or the line the reader stopped
/// at and why.
#[allow(clippy::type_complexity)]
fn read_obj(bytes: &[u8]) -> Result<(Vec<[f32; 3]>, Vec<[u32; 3]>), (Option<usize>, String)> {
    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = Cursor::new(bytes);
    // Materials are not read: a mesh is one colour, the object's.
    let loaded = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    });
    let models = match loaded {
        Ok((models, _materials)) => models,
        Err(e) => {
            // The reader reads whole lines and stops at the first bad one; a face index
            // beyond the vertices is found where its object or group ends.
            let end = usize::try_from(reader.position())
                .unwrap_or(bytes.len())
                .min(bytes.len());
            let read = &bytes[..end];
            let read = read.strip_suffix(b"\n").unwrap_or(read);
            let line = read.iter().filter(|b| **b == b'\n').count() + 1;
            let hint = match e {
                tobj::LoadError::FaceVertexOutOfBounds => {
                    " (a face before this line refers to a vertex the file does not have)"
                }
                tobj::LoadError::ReadError => " (not UTF-8 text?)",
                _ => "",
            };
            return Err((
                Some(line),
                format!("{e}{hint}; expected a Wavefront OBJ file (`v x y z`, `f i j k …`)"),
            ));
        }
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = u32::try_from(vertices.len()).map_err(|_| (None, "too many vertices".into()))?;
        let too_many = || {
            (
                None,
                format!("more than {MAX_MESH_TRIANGLES} triangles; simplify the mesh"),
            )
        };
        if triangles.len() + m.indices.len() / 3 > MAX_MESH_TRIANGLES {
            return Err(too_many());
        }
        vertices.extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    if triangles.len() < 4 {
        return Err((
            None,
            format!(
                "{} triangles; a solid needs at least 4 (`f` lines)",
                triangles.len()
            ),
        ));
    }
    Ok((vertices, triangles))
}

/// The vertices in metres, centred on their bounding box; an error unless every coordinate
/// is finite and every extent within [`MESH_EXTENT_M`].
fn scaled_and_centred(vertices: &[[f32; 3]], scale: f64) -> Result<Vec<Vector>, String> {
    let scale = scale as f32;
    let mut scaled = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(format!(
                "vertex {} is {v:?}; expected finite coordinates",
                i + 1
            ));
        }
        scaled.push(Vector::new(v[0], v[1], v[2]) * scale);
    }
    let (lo, hi) = scaled.iter().fold(
        (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let extent = hi - lo;
    let [min, max] = MESH_EXTENT_M;
    if extent.min_element() < min || extent.max_element() > max {
        return Err(format!(
            "the mesh spans {:.4} × {:.4} × {:.4} m at scale {scale}; expected {min} to {max} m \
             along each axis (a file in millimetres needs `scale = 0.001`)",
            extent.x, extent.y, extent.z
        ));
    }
    let centre = (lo + hi) / 2.0;
    Ok(scaled.into_iter().map(|p| p - centre).collect())
}

/// The convex decomposition of a mesh: VHACD's parts, each the convex hull of the mesh's
/// surface clipped to the part's voxels (tighter than the hull of the whole triangles the
/// part touches, which for a long triangle reaches far outside the part), recentred on its
/// bounding box.
fn convex_parts(vertices: &[Vector], triangles: &[[u32; 3]]) -> Vec<(Vector, SharedShape)> {
    let params = VHACDParameters {
        resolution: DECOMPOSITION_RESOLUTION,
        concavity: DECOMPOSITION_CONCAVITY,
        max_convex_hulls: REQUESTED_CONVEX_PARTS,
        ..VHACDParameters::default()
    };
    let decomposition = VHACD::decompose(&params, vertices, triangles, true);
    decomposition
        .compute_primitive_intersections(vertices, triangles)
        .into_iter()
        .filter_map(|points| {
            let (lo, hi) = points.iter().fold(
                (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
                |(lo, hi), p| (lo.min(*p), hi.max(*p)),
            );
            let centre = (lo + hi) / 2.0;
            let centred: Vec<Vector> = points.iter().map(|p| *p - centre).collect();
            SharedShape::convex_hull(&centred).map(|hull| (centre, hull))
        })
        .collect()
}
