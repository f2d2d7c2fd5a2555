//! The triangle mesh as plain data, its OBJ files, and its validation.
//!
//! A [`Mesh`] is a vertex list in metres and a triangle list of vertex indices. Triangle
//! `[a, b, c]` has the normal `(b - a) x (c - a)`: it must point out of the cage material (see
//! the [module docs](super)). Nothing here assumes a closed surface: the pocket and land meshes
//! are open tubes and bands, so boundary edges are reported, never rejected.

use super::GeometryError;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Millimetres per metre: OBJ files are in millimetres.
const MM_PER_M: f64 = 1000.0;

/// A triangle is degenerate when its area is below this fraction of the squared diagonal of the
/// mesh's bounding box (and always when it repeats a vertex index).
pub const DEGENERATE_AREA_FRACTION: f64 = 1e-12;

/// A triangle is inverted when the cosine between its unit normal and the unit direction to the
/// expected side is below `-INVERTED_COSINE_TOLERANCE`. Faces seen edge-on (cosine 0, e.g. a
/// flat face perpendicular to the expected direction) pass; a face turned away from the
/// expected side by more than about 0.06 millidegrees past edge-on fails.
pub const INVERTED_COSINE_TOLERANCE: f64 = 1e-6;

/// A triangulated surface: vertices in metres, triangles as indices into `vertices`, wound so
/// that `(b - a) x (c - a)` points out of the cage material.
///
/// The accessors panic on an index out of range; run [`validate`] on meshes from files first.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Mesh {
    /// m
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            vertices,
            triangles,
        }
    }

    pub fn vertex(&self, i: usize) -> Vector3<f64> {
        Vector3::from(self.vertices[i])
    }

    /// The three corners of triangle `i`, m.
    pub fn corners(&self, i: usize) -> [Vector3<f64>; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.vertex(a as usize),
            self.vertex(b as usize),
            self.vertex(c as usize),
        ]
    }

    /// `(b - a) x (c - a)`: along the normal, twice the area long, m^2.
    pub fn scaled_normal(&self, i: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(i);
        (b - a).cross(&(c - a))
    }

    /// Unit normal of triangle `i` (out of the cage material); zero for a degenerate triangle.
    pub fn normal(&self, i: usize) -> Vector3<f64> {
        let n = self.scaled_normal(i);
        let len = n.norm();
        if len > 0.0 { n / len } else { Vector3::zeros() }
    }

    /// Area of triangle `i`, m^2.
    pub fn area_of(&self, i: usize) -> f64 {
        0.5 * self.scaled_normal(i).norm()
    }

    /// Centroid of triangle `i`, m.
    pub fn centroid(&self, i: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(i);
        (a + b + c) / 3.0
    }

    /// Total area, m^2.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len()).map(|i| self.area_of(i)).sum()
    }

    /// Axis-aligned bounding box `(min, max)` of the vertices, m; `None` without vertices.
    pub fn bounding_box(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        let mut lo = first;
        let mut hi = first;
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }

    /// Drop vertices no triangle uses and renumber the rest (order kept).
    pub fn remove_unused_vertices(&mut self) {
        let mut new_index = vec![u32::MAX; self.vertices.len()];
        for t in &self.triangles {
            for &i in t {
                new_index[i as usize] = 0;
            }
        }
        let mut kept = Vec::with_capacity(self.vertices.len());
        for (i, slot) in new_index.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = kept.len() as u32;
                kept.push(self.vertices[i]);
            }
        }
        for t in &mut self.triangles {
            for i in t.iter_mut() {
                *i = new_index[*i as usize];
            }
        }
        self.vertices = kept;
    }

    /// The same surface with every triangle's winding reversed (normals flipped).
    pub fn flipped(&self) -> Mesh {
        Mesh {
            vertices: self.vertices.clone(),
            triangles: self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// OBJ files
// ---------------------------------------------------------------------------------------------

/// Write `mesh` as a Wavefront OBJ file: a header comment (with `comment`, one `#` line per
/// line of it), `v x y z` in millimetres, `f a b c` with 1-based indices. Coordinates are
/// written with the shortest decimal that reads back to the same millimetre value, so a round
/// trip through [`read_obj`] changes a coordinate by at most the rounding of the mm/m
/// conversion (about 1e-16 relative).
pub fn write_obj(path: impl AsRef<Path>, mesh: &Mesh, comment: &str) -> Result<(), GeometryError> {
    let path = path.as_ref();
    let file = std::fs::File::create(path).map_err(|e| GeometryError::io(path, "create", &e))?;
    let mut out = std::io::BufWriter::new(file);
    let mut write = || -> std::io::Result<()> {
        writeln!(
            out,
            "# cagewear mesh, millimetres. Triangle normals (counter-clockwise winding)"
        )?;
        writeln!(out, "# point out of the cage material, into the cavity.")?;
        for line in comment.lines() {
            writeln!(out, "# {line}")?;
        }
        writeln!(
            out,
            "# {} vertices, {} triangles",
            mesh.vertices.len(),
            mesh.triangles.len()
        )?;
        for v in &mesh.vertices {
            writeln!(
                out,
                "v {} {} {}",
                v[0] * MM_PER_M,
                v[1] * MM_PER_M,
                v[2] * MM_PER_M
            )?;
        }
        for t in &mesh.triangles {
            writeln!(
                out,
                "f {} {} {}",
                t[0] as u64 + 1,
                t[1] as u64 + 1,
                t[2] as u64 + 1
            )?;
        }
        out.flush()
    };
    write().map_err(|e| GeometryError::io(path, "write", &e))
}

/// Read a Wavefront OBJ file in millimetres into a [`Mesh`] in metres.
///
/// Reads `v x y z` (an optional fourth weight `w` divides the coordinates; six numbers are read
/// as `x y z r g b`, the colours ignored) and `f` with `a`, `a/b`, `a//c` or `a/b/c` entries,
/// 1-based or negative (counting back from the last vertex read). Polygons with more than three
/// corners are fan-triangulated from their first corner. `vn vt vp o g s usemtl mtllib` lines
/// and `#` comments are ignored; anything else is an error naming the file and line. The mesh
/// is not validated here: call [`validate`].
pub fn read_obj(path: impl AsRef<Path>) -> Result<Mesh, GeometryError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| GeometryError::io(path, "read", &e))?;
    parse_obj(&bytes, &path.display().to_string())
}

/// A face as read, before its indices are resolved (positive indices may refer forward).
struct RawFace {
    line: usize,
    corners: Vec<i64>,
}

/// Parse OBJ text; `path` names the source in errors.
pub fn parse_obj(bytes: &[u8], path: &str) -> Result<Mesh, GeometryError> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<RawFace> = Vec::new();

    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let syntax = |message: String| GeometryError::ObjSyntax {
            path: path.to_string(),
            line,
            text: shown(raw),
            message,
        };
        let text = std::str::from_utf8(raw)
            .map_err(|_| syntax("not UTF-8 text; an OBJ file is text".to_string()))?;
        let content = match text.find('#') {
            Some(i) => &text[..i],
            None => text,
        };
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            "v" => {
                let mut numbers = Vec::with_capacity(4);
                for tok in tokens {
                    let x: f64 = tok.parse().map_err(|_| {
                        syntax(format!("vertex coordinate `{tok}` is not a number"))
                    })?;
                    if !x.is_finite() {
                        return Err(syntax(format!("vertex coordinate `{tok}` is not finite")));
                    }
                    numbers.push(x);
                }
                let w = match numbers.len() {
                    3 | 6 => 1.0,
                    4 => numbers[3],
                    k => {
                        return Err(syntax(format!(
                            "a vertex needs the three coordinates `v x y z` (optionally a weight w, \
                             or colours r g b), found {k} number{}",
                            if k == 1 { "" } else { "s" }
                        )));
                    }
                };
                if w == 0.0 {
                    return Err(syntax(
                        "vertex weight w = 0: cannot divide by it".to_string(),
                    ));
                }
                if vertices.len() >= u32::MAX as usize {
                    return Err(syntax(format!("more than {} vertices", u32::MAX)));
                }
                let s = |x: f64| x / w / MM_PER_M;
                vertices.push([s(numbers[0]), s(numbers[1]), s(numbers[2])]);
            }
            "f" => {
                let mut corners = Vec::with_capacity(4);
                for tok in tokens {
                    let first = tok.split('/').next().unwrap_or("");
                    let index: i64 = first.parse().map_err(|_| {
                        syntax(format!(
                            "face corner `{tok}`: `{first}` is not a vertex index"
                        ))
                    })?;
                    let resolved = match index {
                        0 => {
                            return Err(syntax(format!(
                                "face corner `{tok}`: vertex indices start at 1 (0 is not valid)"
                            )));
                        }
                        i if i < 0 => {
                            let r = vertices.len() as i64 + 1 + i;
                            if r < 1 {
                                return Err(GeometryError::ObjIndexOutOfRange {
                                    path: path.to_string(),
                                    line,
                                    index: i,
                                    vertex_count: vertices.len(),
                                });
                            }
                            r
                        }
                        i => i,
                    };
                    corners.push(resolved);
                }
                if corners.len() < 3 {
                    return Err(syntax(format!(
                        "a face needs at least three corners, found {}",
                        corners.len()
                    )));
                }
                faces.push(RawFace { line, corners });
            }
            "vn" | "vt" | "vp" | "o" | "g" | "s" | "usemtl" | "mtllib" => {}
            other => {
                return Err(syntax(format!(
                    "unknown element `{other}`: a mesh file has `v` and `f` lines (`vn vt vp o g \
                     s usemtl mtllib` and `#` comments are ignored)"
                )));
            }
        }
    }

    if faces.is_empty() {
        return Err(GeometryError::ObjNoFaces {
            path: path.to_string(),
        });
    }
    let mut triangles = Vec::with_capacity(faces.len());
    for face in &faces {
        let mut idx = Vec::with_capacity(face.corners.len());
        for &c in &face.corners {
            if c > vertices.len() as i64 {
                return Err(GeometryError::ObjIndexOutOfRange {
                    path: path.to_string(),
                    line: face.line,
                    index: c,
                    vertex_count: vertices.len(),
                });
            }
            idx.push((c - 1) as u32);
        }
        for k in 1..idx.len() - 1 {
            triangles.push([idx[0], idx[k], idx[k + 1]]);
        }
    }
    Ok(Mesh {
        vertices,
        triangles,
    })
}

/// A line as shown in an error: lossily decoded, at most 80 characters.
fn shown(raw: &[u8]) -> String {
    let s = String::from_utf8_lossy(raw);
    let mut out: String = s.chars().take(80).collect();
    if s.chars().count() > 80 {
        out.push_str("...");
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

/// Where the normals of a mesh must point. Axes and points are in the mesh's frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// Towards the line `origin + t direction` (a pocket wall about its axis, a cage bore).
    TowardsAxis {
        origin: [f64; 3],
        direction: [f64; 3],
    },
    /// Away from the line (the rim of an outer-land-guided cage).
    AwayFromAxis {
        origin: [f64; 3],
        direction: [f64; 3],
    },
    /// Towards a point (a spherical pocket about its centre).
    TowardsPoint([f64; 3]),
    /// Away from a point.
    AwayFromPoint([f64; 3]),
}

impl Orientation {
    /// Unit direction from `p` towards the expected side; `None` on the axis or at the point.
    fn expected_at(&self, p: &Vector3<f64>, axis_unit: &Vector3<f64>) -> Option<Vector3<f64>> {
        let (towards, sign) = match *self {
            Orientation::TowardsAxis { origin, .. } => {
                let d = Vector3::from(origin) - p;
                (d - axis_unit * axis_unit.dot(&d), 1.0)
            }
            Orientation::AwayFromAxis { origin, .. } => {
                let d = Vector3::from(origin) - p;
                (d - axis_unit * axis_unit.dot(&d), -1.0)
            }
            Orientation::TowardsPoint(c) => (Vector3::from(c) - p, 1.0),
            Orientation::AwayFromPoint(c) => (Vector3::from(c) - p, -1.0),
        };
        let len = towards.norm();
        (len > 0.0).then(|| towards * (sign / len))
    }
}

/// What [`validate`] found in a valid mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshReport {
    pub vertices: usize,
    pub triangles: usize,
    /// Edges used by one triangle only (the mesh's open boundary).
    pub boundary_edges: usize,
    /// Connected components of the boundary edges: 2 for an open tube, 2 + Z for a cage bore
    /// with Z pocket holes. Two loops that touch at a vertex count as one.
    pub boundary_loops: usize,
    /// m^2
    pub area: f64,
}

/// The checks every use of a mesh needs: it has triangles, its vertices are finite and its
/// indices in range.
pub fn check_basic(mesh: &Mesh) -> Result<(), GeometryError> {
    if mesh.triangles.is_empty() {
        return Err(GeometryError::EmptyMesh);
    }
    for (i, v) in mesh.vertices.iter().enumerate() {
        if !v.iter().all(|x| x.is_finite()) {
            return Err(GeometryError::NonFiniteVertex {
                vertex: i,
                value: *v,
            });
        }
    }
    let nv = mesh.vertices.len();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i as usize >= nv) {
            return Err(GeometryError::IndexOutOfRange {
                triangle: t,
                indices: *tri,
                index: bad,
                vertex_count: nv,
            });
        }
    }
    Ok(())
}

/// For each mesh of `meshes`, the index of the first one equal to it bit for bit (itself if
/// none before it is): the work a mesh asks for (its validation, its contact queries) is done
/// once for each distinct mesh. The pockets of a cage as made are one mesh; a comparison stops
/// at the first vertex that differs.
pub fn first_equal(meshes: &[Mesh]) -> Vec<usize> {
    let same = |a: &Mesh, b: &Mesh| {
        a.triangles == b.triangles
            && a.vertices.len() == b.vertices.len()
            && a.vertices
                .iter()
                .zip(&b.vertices)
                .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits))
    };
    (0..meshes.len())
        .map(|j| (0..j).find(|&k| same(&meshes[k], &meshes[j])).unwrap_or(j))
        .collect()
}

/// Check a mesh before it is used: vertex indices in range, finite vertices, no degenerate
/// triangle (a repeated index, or an area below [`DEGENERATE_AREA_FRACTION`] of the bounding
/// box diagonal squared), no inverted triangle (its normal pointing away from the side
/// `expect` names, beyond [`INVERTED_COSINE_TOLERANCE`]), every edge used by at most two
/// triangles, and two triangles sharing an edge traversing it in opposite directions
/// (consistent orientation). Open boundaries are expected and counted. Returns the first
/// problem, in this order of checks and in triangle order.
pub fn validate(mesh: &Mesh, expect: Orientation) -> Result<MeshReport, GeometryError> {
    check_basic(mesh)?;
    let nv = mesh.vertices.len();

    let axis_unit = match expect {
        Orientation::TowardsAxis { direction, .. }
        | Orientation::AwayFromAxis { direction, .. } => {
            let d = Vector3::from(direction);
            let len = d.norm();
            if !(len > 0.0 && len.is_finite()) {
                return Err(GeometryError::invalid(
                    "orientation axis direction",
                    format!("{direction:?}"),
                    "must be a finite, non-zero vector",
                ));
            }
            d / len
        }
        _ => Vector3::zeros(),
    };

    let (lo, hi) = mesh.bounding_box().unwrap_or(([0.0; 3], [0.0; 3]));
    let diagonal2 = (Vector3::from(hi) - Vector3::from(lo)).norm_squared();
    let min_area = DEGENERATE_AREA_FRACTION * diagonal2;
    let mut area = 0.0;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = *tri;
        if a == b || b == c || a == c {
            return Err(GeometryError::DegenerateTriangle {
                triangle: t,
                indices: *tri,
                reason: "a vertex index is repeated".to_string(),
            });
        }
        let tri_area = mesh.area_of(t);
        if tri_area.is_nan() || tri_area < min_area || tri_area == 0.0 {
            return Err(GeometryError::DegenerateTriangle {
                triangle: t,
                indices: *tri,
                reason: format!(
                    "area {tri_area:.3e} m^2 is below {DEGENERATE_AREA_FRACTION:e} of the bounding \
                     box diagonal squared ({min_area:.3e} m^2)"
                ),
            });
        }
        area += tri_area;
        let n = mesh.normal(t);
        if let Some(e) = expect.expected_at(&mesh.centroid(t), &axis_unit) {
            let cosine = n.dot(&e);
            if cosine < -INVERTED_COSINE_TOLERANCE {
                return Err(GeometryError::InvertedTriangle {
                    triangle: t,
                    indices: *tri,
                    normal: n.into(),
                    expected: e.into(),
                    cosine,
                });
            }
        }
    }

    // Edge use: every (undirected edge `lo << 32 | hi`, place `3 t + k` of the use in the
    // triangles' order (edge `k` of triangle `t`), traversed from the smaller index to the
    // larger), sorted, so that an edge's uses are one run, in the triangles' order. An error
    // names the edge met first going through the triangles in order: the bad run whose first
    // use comes first.
    type Use = (u64, usize, bool);
    let mut uses: Vec<Use> = Vec::with_capacity(3 * mesh.triangles.len());
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        for (k, (p, q)) in [(a, b), (b, c), (c, a)].into_iter().enumerate() {
            let key = (u64::from(p.min(q)) << 32) | u64::from(p.max(q));
            uses.push((key, 3 * t + k, p < q));
        }
    }
    uses.sort_unstable();
    let ends = |key: u64| [(key >> 32) as u32, key as u32];
    let mut parent: Vec<u32> = (0..nv as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let up = parent[parent[i as usize] as usize];
            parent[i as usize] = up;
            i = up;
        }
        i
    }
    let (mut non_manifold, mut inconsistent) = (None::<&[_]>, None::<&[_]>);
    /// Of a bad run so far and another, the one whose first use comes first.
    fn first_of<'a>(bad: Option<&'a [Use]>, run: &'a [Use]) -> Option<&'a [Use]> {
        match bad {
            Some(b) if b[0].1 < run[0].1 => Some(b),
            _ => Some(run),
        }
    }
    let mut boundary_edges = 0;
    let mut on_boundary = vec![false; nv];
    for run in uses.chunk_by(|a, b| a.0 == b.0) {
        match run {
            [(key, _, _)] => {
                // A boundary edge: its ends join one boundary loop (union-find over vertices).
                let [p, q] = ends(*key);
                boundary_edges += 1;
                on_boundary[p as usize] = true;
                on_boundary[q as usize] = true;
                let (rp, rq) = (root(&mut parent, p), root(&mut parent, q));
                if rp != rq {
                    parent[rp as usize] = rq;
                }
            }
            [first, second] if first.2 == second.2 => inconsistent = first_of(inconsistent, run),
            [_, _] => {}
            _ => non_manifold = first_of(non_manifold, run),
        }
    }
    if let Some(run) = non_manifold {
        return Err(GeometryError::NonManifoldEdge {
            edge: ends(run[0].0),
            triangles: run.iter().map(|u| u.1 / 3).collect(),
        });
    }
    if let Some([first, second]) = inconsistent {
        // As the first use traverses it.
        let [lo, hi] = ends(first.0);
        return Err(GeometryError::InconsistentOrientation {
            edge: if first.2 { [lo, hi] } else { [hi, lo] },
            first: first.1 / 3,
            second: second.1 / 3,
        });
    }

    let mut boundary_loops = 0;
    for (i, &on) in on_boundary.iter().enumerate() {
        if on && root(&mut parent, i as u32) == i as u32 {
            boundary_loops += 1;
        }
    }

    Ok(MeshReport {
        vertices: nv,
        triangles: mesh.triangles.len(),
        boundary_edges,
        boundary_loops,
        area,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square in z = 0 as two triangles, normals +z.
    fn square() -> Mesh {
        Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    const ABOVE: Orientation = Orientation::TowardsPoint([0.5, 0.5, 1.0]);

    /// Closed forms for the square: area 1, each triangle 1/2, normal +z, centroid (2/3, 1/3, 0).
    /// 1e-15.
    #[test]
    fn square_area_normal_centroid() {
        let m = square();
        assert!((m.area() - 1.0).abs() < 1e-15);
        assert!((m.area_of(0) - 0.5).abs() < 1e-15);
        assert!((m.normal(1) - Vector3::z()).norm() < 1e-15);
        assert!((m.centroid(0) - Vector3::new(2.0 / 3.0, 1.0 / 3.0, 0.0)).norm() < 1e-15);
        let r = validate(&m, ABOVE).unwrap();
        assert_eq!(
            (r.vertices, r.triangles, r.boundary_edges, r.boundary_loops),
            (4, 2, 4, 1)
        );
    }

    /// `a/b/c`, `a//c`, `a/b` forms, negative indices, a quad fan-triangulated, ignored elements
    /// and comments, CRLF line ends; coordinates converted from mm (exact to 1 ulp).
    #[test]
    fn obj_forms_are_read() {
        let text = b"# comment\r\nmtllib x.mtl\r\no pocket\r\nv 0 0 0\r\nv 1000 0 0 # inline\r\n\
                     v 1000 1000 0\r\nv 0 1000 0\r\nvn 0 0 1\r\nvt 0 0\r\ng a\r\ns off\r\n\
                     usemtl m\r\nf 1/1/1 2//1 3/1\r\nf -4 -2 -1\r\n\r\nf 1 2 3 4\r\n";
        let m = parse_obj(text, "t.obj").unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertices[2], [1.0, 1.0, 0.0]);
        assert_eq!(
            m.triangles,
            vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3]]
        );
    }

    /// A face may refer to a vertex defined after it (positive indices are absolute).
    #[test]
    fn obj_forward_reference() {
        let m = parse_obj(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "t.obj").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn obj_errors_name_line() {
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "t.obj").unwrap_err();
        assert!(matches!(e, GeometryError::ObjSyntax { line: 4, .. }), "{e}");
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nf 1 2 -3\n", "t.obj").unwrap_err();
        assert!(
            matches!(
                e,
                GeometryError::ObjIndexOutOfRange {
                    line: 3,
                    index: -3,
                    ..
                }
            ),
            "{e}"
        );
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 nan\n", "t.obj").unwrap_err();
        assert!(matches!(e, GeometryError::ObjSyntax { line: 3, .. }), "{e}");
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nf 1 2\n", "t.obj").unwrap_err();
        assert!(matches!(e, GeometryError::ObjSyntax { line: 3, .. }), "{e}");
        let e = parse_obj(b"v 0 0 0\n", "t.obj").unwrap_err();
        assert!(matches!(e, GeometryError::ObjNoFaces { .. }), "{e}");
        let e = parse_obj(b"v 0 0 0\n\xff\xfe\x00garbage\n", "t.obj").unwrap_err();
        assert!(matches!(e, GeometryError::ObjSyntax { line: 2, .. }), "{e}");
    }

    /// A triangle that is wound the wrong way is inconsistent with its neighbour even when the
    /// expected side cannot tell (here the expected point lies in the plane: cosine 0). The
    /// error names the shared edge as the first triangle traverses it (from vertex 2 to 0, the
    /// higher index first) and the two triangles in order.
    #[test]
    fn inconsistent_neighbours_are_caught() {
        let mut m = square();
        m.triangles[1] = [0, 3, 2];
        let e = validate(&m, Orientation::TowardsPoint([0.5, 0.5, 0.0])).unwrap_err();
        assert!(
            matches!(
                e,
                GeometryError::InconsistentOrientation {
                    edge: [2, 0],
                    first: 0,
                    second: 1
                }
            ),
            "{e}"
        );
        let e = validate(&m, ABOVE).unwrap_err();
        assert!(
            matches!(e, GeometryError::InvertedTriangle { triangle: 1, .. }),
            "{e}"
        );
    }

    /// An edge shared by three triangles is named with its triangles in order; of two such
    /// edges, the one the triangles meet first. A generated tube (a cylindrical pocket) has
    /// two boundary loops, its rims, of one edge a facet each.
    #[test]
    fn non_manifold_edges_and_boundary_loops() {
        // In the plane z = 0, every normal +z (towards ABOVE).
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 2.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, -1.0, 0.0],
            [2.5, 3.0, 0.0],
        ];
        // Edge {0, 1} in triangles 1, 2 and 3; edge {1, 5} in triangles 0, 4 and 5.
        let triangles = vec![
            [1, 5, 2],
            [0, 1, 2],
            [1, 0, 3],
            [0, 1, 4],
            [5, 1, 6],
            [1, 5, 7],
        ];
        let m = Mesh::new(vertices, triangles);
        let e = validate(&m, ABOVE).unwrap_err();
        assert!(
            matches!(&e, GeometryError::NonManifoldEdge { edge: [1, 5], triangles }
                if triangles == &[0, 4, 5]),
            "{e}"
        );
        let tube =
            crate::geometry::generate::cylindrical_pocket(4e-3, -1e-3, 1e-3, [96, 16]).unwrap();
        let shape = crate::scenario::PocketShape::Cylindrical;
        let r = validate(&tube, crate::geometry::generate::pocket_orientation(shape)).unwrap();
        assert_eq!((r.boundary_edges, r.boundary_loops), (2 * 96, 2));
    }

    #[test]
    fn bad_indices_and_vertices() {
        let mut m = square();
        m.triangles[1] = [0, 2, 4];
        let e = validate(&m, ABOVE).unwrap_err();
        assert!(
            matches!(
                e,
                GeometryError::IndexOutOfRange {
                    triangle: 1,
                    index: 4,
                    ..
                }
            ),
            "{e}"
        );
        let mut m = square();
        m.vertices[3][1] = f64::INFINITY;
        let e = validate(&m, ABOVE).unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFiniteVertex { vertex: 3, .. }),
            "{e}"
        );
        assert!(matches!(
            validate(&Mesh::default(), ABOVE),
            Err(GeometryError::EmptyMesh)
        ));
    }

    #[test]
    fn remove_unused_vertices_renumbers() {
        let mut m = square();
        m.vertices.insert(0, [9.0, 9.0, 9.0]);
        for t in &mut m.triangles {
            for i in t.iter_mut() {
                *i += 1;
            }
        }
        m.remove_unused_vertices();
        assert_eq!(m, square());
    }

    /// Each mesh maps to the first mesh equal to it bit for bit: repeated meshes to their
    /// first copy, a mesh differing in one vertex's sign of zero or in its triangles to itself.
    #[test]
    fn equal_meshes_map_to_their_first() {
        let a = Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let mut signed_zero = a.clone();
        signed_zero.vertices[0][2] = -0.0;
        let mut flipped = a.clone();
        flipped.triangles[0] = [0, 2, 1];
        let meshes = [
            a.clone(),
            signed_zero.clone(),
            a.clone(),
            flipped,
            signed_zero,
        ];
        assert_eq!(first_equal(&meshes), vec![0, 1, 0, 3, 1]);
    }
}
