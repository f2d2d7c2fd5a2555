//! Triangulated cage surfaces: the pocket walls and the guiding bore (or rim), the contact
//! queries on them, and their files.
//!
//! The cage's pockets and its guiding surface wear. They are triangle meshes so that worn or
//! measured geometry can be loaded, and material removed later by moving vertices.
//!
//! | module | what it holds |
//! |---|---|
//! | [`mesh`] | [`mesh::Mesh`] (plain data), OBJ read/write, validation |
//! | [`generate`] | the ideal meshes: cylindrical and spherical pockets, cage bore and rim, the pocket frames |
//! | [`queries`] | ball/wall contact queries on a pocket mesh: API, patch trees, bounds, focal points; its `parry.rs` is the only file that uses parry3d |
//! | [`azimuth`] | equal azimuth sectors about an axis holding face indices, for searches near an azimuth |
//! | [`land_faces`] | the guiding surface's faces for the land contact: centroids, areas, the search by azimuth; the land clearance a guide mesh measures at rest |
//!
//! ## Units
//!
//! Metres inside, always. OBJ files are in millimetres ([`mesh::read_obj`] and
//! [`mesh::write_obj`] convert).
//!
//! ## Frames
//!
//! - **Cage frame**: origin at the cage centre, x along the cage axis. Pocket `j` of `Z` is
//!   centred at azimuth `psi_j = 2 pi j / Z` (measured from +y about +x, as in the bearing frame,
//!   see the crate docs) on the pitch radius `r_p = d_m / 2`, in the plane x = 0. The cage bore
//!   and rim meshes ([`generate::cage_bore`], [`generate::cage_rim`]) are in this frame.
//! - **Pocket frame**, one per pocket: origin at the pocket centre, coordinates `(u, v, w)` =
//!   (axial along `e_x`, circumferential along `e_theta`, radial along `e_r`) at the pocket's
//!   azimuth. A cylindrical pocket is drilled radially: its axis is w. All pockets share one
//!   generated mesh in this frame until they wear; [`generate::PocketFrame`] maps points and
//!   vectors to and from the cage frame.
//!
//!   **The pocket frame is left-handed**: `e_x x e_theta = -e_r` (because
//!   `e_theta = e_x x e_r`). Points and vectors map with [`generate::PocketFrame::to_cage`] and
//!   [`generate::PocketFrame::vector_to_cage`] as usual, but a triangle's normal computed from
//!   its winding (`(b - a) x (c - a)` in components) changes sign under the map, so a mesh taken
//!   to the cage frame must have its winding reversed: [`generate::PocketFrame::mesh_to_cage`]
//!   does both.
//!
//! ## Orientation
//!
//! Every triangle `[a, b, c]` has the normal `(b - a) x (c - a)` (counter-clockwise winding,
//! computed in the components of the frame the mesh is stored in), and that normal points OUT of
//! the cage material, into the cavity or the gap: towards the pocket axis (cylindrical pocket)
//! or centre (spherical pocket); towards the cage axis for the bore of an inner-land-guided
//! cage; away from it for the rim of an outer-land-guided cage. Wear moves vertices along
//! `-normal`. [`mesh::validate`] checks this against an [`mesh::Orientation`].

pub mod at_speed;
pub mod azimuth;
pub mod generate;
pub mod land_faces;
pub mod mesh;
pub mod queries;

use std::path::Path;

/// Everything that can be wrong with a mesh, a mesh file, or the arguments of a generator.
/// Each names the file and line, or the element (vertex, triangle, edge), and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A file could not be opened, read or written.
    #[error("cannot {action} mesh file `{path}`: {reason}")]
    Io {
        path: String,
        action: &'static str,
        reason: String,
    },

    /// A line of an OBJ file that is not valid (1-based line number, the line as written).
    #[error("{path}:{line}: {message} (line: `{text}`)")]
    ObjSyntax {
        path: String,
        line: usize,
        text: String,
        message: String,
    },

    /// A face of an OBJ file refers to a vertex that does not exist.
    #[error(
        "{path}:{line}: face refers to vertex {index}, but the file has {vertex_count} vertices \
         (valid: 1..={vertex_count}, or -1..=-{vertex_count} counting back)"
    )]
    ObjIndexOutOfRange {
        path: String,
        line: usize,
        index: i64,
        vertex_count: usize,
    },

    /// An OBJ file with no faces.
    #[error("{path}: no faces (`f` lines); a mesh needs at least one triangle")]
    ObjNoFaces { path: String },

    /// A mesh with no triangles.
    #[error("the mesh has no triangles")]
    EmptyMesh,

    /// A vertex coordinate that is NaN or infinite.
    #[error("vertex {vertex} = {value:?}: coordinates must be finite")]
    NonFiniteVertex { vertex: usize, value: [f64; 3] },

    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} = {indices:?}: vertex index {index} out of range (the mesh has {vertex_count} vertices)"
    )]
    IndexOutOfRange {
        triangle: usize,
        indices: [u32; 3],
        index: u32,
        vertex_count: usize,
    },

    /// A triangle with a repeated vertex index, or an area too small to have a normal.
    #[error("triangle {triangle} = {indices:?} is degenerate: {reason}")]
    DegenerateTriangle {
        triangle: usize,
        indices: [u32; 3],
        reason: String,
    },

    /// A triangle whose normal points into the cage material instead of out of it.
    #[error(
        "triangle {triangle} = {indices:?} is inverted: its normal {normal:?} points away from \
         the expected side {expected:?} (cosine {cosine:.6}); reverse its winding"
    )]
    InvertedTriangle {
        triangle: usize,
        indices: [u32; 3],
        normal: [f64; 3],
        expected: [f64; 3],
        cosine: f64,
    },

    /// An edge shared by more than two triangles.
    #[error("edge {edge:?} is used by {} triangles {triangles:?}; at most two may share an edge", .triangles.len())]
    NonManifoldEdge {
        edge: [u32; 2],
        triangles: Vec<usize>,
    },

    /// Two triangles traverse their shared edge in the same direction: their normals disagree.
    #[error(
        "triangles {first} and {second} traverse their shared edge {edge:?} in the same \
         direction: inconsistent orientation (one of them is flipped)"
    )]
    InconsistentOrientation {
        edge: [u32; 2],
        first: usize,
        second: usize,
    },

    /// A generator or query argument out of its valid range.
    #[error("{name} = {value}: {valid}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        valid: String,
    },
}

impl GeometryError {
    pub(crate) fn io(path: &Path, action: &'static str, err: &std::io::Error) -> Self {
        GeometryError::Io {
            path: path.display().to_string(),
            action,
            reason: err.to_string(),
        }
    }

    pub(crate) fn invalid(name: &'static str, value: impl std::fmt::Display, valid: &str) -> Self {
        GeometryError::InvalidParameter {
            name,
            value: value.to_string(),
            valid: valid.to_string(),
        }
    }
}
