//! [`TriMesh`]: a validated triangle mesh, its vertex adjacency, boundary and area.

use glam::DVec3;

use super::SurfaceError;

/// A triangle mesh: points (x = east, y = north, z = up, metres) and triangles as
/// 0-based vertex index triples.
///
/// Built by [`TriMesh::new`], which guarantees every index is in range, no triangle
/// repeats a vertex, and every coordinate is finite. Vertices used by no triangle are
/// allowed (they have no neighbours).
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub points: Vec<DVec3>,
    /// Triangles as vertex index triples.
    pub triangles: Vec<[usize; 3]>,
}

/// Vertex adjacency in compressed sparse row form: the neighbours of vertex `v` are
/// `neighbours[offsets[v]..offsets[v + 1]]`, sorted ascending, each once.
///
/// Two vertices are neighbours when an edge of some triangle joins them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Adjacency {
    /// Row offsets, `vertex count + 1` of them, starting at 0.
    pub offsets: Vec<usize>,
    /// Neighbour indices, row after row.
    pub neighbours: Vec<usize>,
}

impl Adjacency {
    /// The sorted neighbours of vertex `v` (empty for a vertex in no triangle).
    ///
    /// # Panics
    /// If `v` is not a vertex index (`v >= self.len()`).
    pub fn of(&self, v: usize) -> &[usize] {
        &self.neighbours[self.offsets[v]..self.offsets[v + 1]]
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True if there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of neighbours of vertex `v`.
    pub fn degree(&self, v: usize) -> usize {
        self.offsets[v + 1] - self.offsets[v]
    }
}

impl TriMesh {
    /// A mesh from its points and triangles, after checking them.
    ///
    /// # Errors
    /// [`SurfaceError::IndexOutOfRange`] for a triangle index `>= points.len()`,
    /// [`SurfaceError::DegenerateTriangle`] for a triangle repeating a vertex,
    /// [`SurfaceError::NonFiniteVertex`] for a NaN or infinite coordinate; each names the
    /// first offending triangle or vertex.
    pub fn new(points: Vec<DVec3>, triangles: Vec<[usize; 3]>) -> Result<Self, SurfaceError> {
        if let Some((vertex, &point)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(SurfaceError::NonFiniteVertex { vertex, point });
        }
        let n = points.len();
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i >= n) {
                return Err(SurfaceError::IndexOutOfRange {
                    triangle: t,
                    index,
                    vertices: n,
                });
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(SurfaceError::DegenerateTriangle {
                    triangle: t,
                    indices: *tri,
                });
            }
        }
        Ok(TriMesh { points, triangles })
    }

    /// A regular grid of `nx` x `ny` vertices (row by row, x fastest), `spacing` metres
    /// apart from `origin`, z = `origin.z + height(x, y)` with `x`, `y` measured from the
    /// origin; two triangles per cell, counter-clockwise seen from above, split along the
    /// diagonal from the cell's lower left to its upper right corner.
    ///
    /// # Errors
    /// [`SurfaceError::NonFiniteVertex`] if a coordinate is not finite.
    pub fn grid(
        nx: usize,
        ny: usize,
        origin: DVec3,
        spacing: f64,
        mut height: impl FnMut(f64, f64) -> f64,
    ) -> Result<Self, SurfaceError> {
        let mut points = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (i as f64 * spacing, j as f64 * spacing);
                points.push(origin + DVec3::new(x, y, height(x, y)));
            }
        }
        let mut triangles = Vec::with_capacity(2 * nx.saturating_sub(1) * ny.saturating_sub(1));
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let v = j * nx + i;
                triangles.push([v, v + 1, v + nx + 1]);
                triangles.push([v, v + nx + 1, v + nx]);
            }
        }
        TriMesh::new(points, triangles)
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.points.len()
    }

    /// The undirected edges `(a, b)` with `a < b`, one entry per triangle side, sorted:
    /// an edge shared by `k` triangles appears `k` times in a row.
    fn sorted_half_edges(&self) -> Vec<(usize, usize)> {
        let mut edges = Vec::with_capacity(3 * self.triangles.len());
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.push((a.min(b), a.max(b)));
            }
        }
        edges.sort_unstable();
        edges
    }

    /// The vertex adjacency (CSR), each neighbour once per vertex, sorted.
    pub fn adjacency(&self) -> Adjacency {
        let n = self.points.len();
        let mut edges = self.sorted_half_edges();
        edges.dedup();
        let mut offsets = vec![0usize; n + 1];
        for &(a, b) in &edges {
            offsets[a + 1] += 1;
            offsets[b + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut neighbours = vec![0usize; offsets[n]];
        // Edges are sorted by (a, b): for each vertex the `b`s of the edges it starts
        // come in ascending order, and so do the `a`s of the edges it ends; sort each
        // row once at the end to merge the two.
        for &(a, b) in &edges {
            neighbours[fill[a]] = b;
            fill[a] += 1;
            neighbours[fill[b]] = a;
            fill[b] += 1;
        }
        for v in 0..n {
            neighbours[offsets[v]..offsets[v + 1]].sort_unstable();
        }
        Adjacency {
            offsets,
            neighbours,
        }
    }

    /// The boundary edges `(a, b)`, `a < b`, each used by exactly one triangle; sorted.
    pub fn boundary_edges(&self) -> Vec<(usize, usize)> {
        let edges = self.sorted_half_edges();
        let mut out = Vec::new();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j] == edges[i] {
                j += 1;
            }
            if j - i == 1 {
                out.push(edges[i]);
            }
            i = j;
        }
        out
    }

    /// Whether each vertex is on the boundary: on an edge that only one triangle uses.
    pub fn boundary_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.points.len()];
        for (a, b) in self.boundary_edges() {
            mask[a] = true;
            mask[b] = true;
        }
        mask
    }

    /// The boundary vertices (on an edge that only one triangle uses), ascending.
    pub fn boundary_vertices(&self) -> Vec<usize> {
        self.boundary_mask()
            .iter()
            .enumerate()
            .filter_map(|(v, &b)| b.then_some(v))
            .collect()
    }

    /// Total area of the triangles, square metres.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|&[a, b, c]| {
                let (p, q, r) = (self.points[a], self.points[b], self.points[c]);
                0.5 * (q - p).cross(r - p).length()
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat `nx` x `ny` vertex grid with spacing `h`.
    fn grid(nx: usize, ny: usize, h: f64) -> TriMesh {
        TriMesh::grid(nx, ny, DVec3::ZERO, h, |_, _| 0.0).unwrap()
    }

    #[test]
    fn trimesh_grid_layout_and_winding() {
        let m = TriMesh::grid(3, 2, DVec3::new(10.0, 20.0, 5.0), 2.0, |x, y| x + y).unwrap();
        assert_eq!(m.points.len(), 6);
        assert_eq!(m.points[4], DVec3::new(12.0, 22.0, 9.0));
        assert_eq!(
            m.triangles,
            vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]]
        );
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| m.points[v]);
            assert!((b - a).cross(c - a).z > 0.0, "triangle {t:?} faces down");
        }
        let e = TriMesh::grid(2, 2, DVec3::ZERO, 1.0, |_, _| f64::NAN).unwrap_err();
        assert!(
            matches!(e, SurfaceError::NonFiniteVertex { vertex: 0, .. }),
            "{e}"
        );
    }

    #[test]
    fn trimesh_rejects_bad_input_naming_it() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        assert_eq!(
            TriMesh::new(p.clone(), vec![[0, 1, 2], [0, 1, 3]]),
            Err(SurfaceError::IndexOutOfRange {
                triangle: 1,
                index: 3,
                vertices: 3
            })
        );
        assert_eq!(
            TriMesh::new(p.clone(), vec![[0, 2, 2]]),
            Err(SurfaceError::DegenerateTriangle {
                triangle: 0,
                indices: [0, 2, 2]
            })
        );
        let mut bad = p.clone();
        bad[2].z = f64::NAN;
        let e = TriMesh::new(bad, vec![[0, 1, 2]]).unwrap_err();
        assert!(
            matches!(e, SurfaceError::NonFiniteVertex { vertex: 2, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("vertex 2"), "{e}");
        let e = TriMesh::new(p, vec![[0, 1, 7]]).unwrap_err().to_string();
        assert!(e.contains("triangle 0") && e.contains("7"), "{e}");
    }

    #[test]
    fn trimesh_adjacency_of_grid() {
        let m = grid(4, 3, 1.0);
        let adj = m.adjacency();
        assert_eq!(adj.len(), 12);
        // Vertex 5 = (1, 1), interior: 6 neighbours on this diagonal pattern.
        assert_eq!(adj.of(5), &[0, 1, 4, 6, 9, 10]);
        // Corner 0: right, diagonal and up.
        assert_eq!(adj.of(0), &[1, 4, 5]);
        // Symmetric, sorted, no self loops; edges = 2 * half of degree sum.
        for v in 0..12 {
            let row = adj.of(v);
            assert!(row.windows(2).all(|w| w[0] < w[1]), "row {v}: {row:?}");
            for &u in row {
                assert_ne!(u, v);
                assert!(adj.of(u).contains(&v), "{u} lacks {v}");
            }
        }
        // Edges of a nx x ny grid with one diagonal per cell:
        // (nx-1) ny + nx (ny-1) + (nx-1)(ny-1) = 9 + 8 + 6 = 23.
        assert_eq!(adj.neighbours.len(), 2 * 23);
    }

    #[test]
    fn trimesh_boundary_of_grid_is_its_rim() {
        let (nx, ny) = (5, 4);
        let m = grid(nx, ny, 2.0);
        let b = m.boundary_vertices();
        let expected: Vec<usize> = (0..nx * ny)
            .filter(|v| {
                let (i, j) = (v % nx, v / nx);
                i == 0 || j == 0 || i == nx - 1 || j == ny - 1
            })
            .collect();
        assert_eq!(b, expected);
        // A closed tetrahedron has no boundary.
        let tet = TriMesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
        .unwrap();
        assert!(tet.boundary_vertices().is_empty());
    }

    #[test]
    fn trimesh_area_closed_forms() {
        let m = grid(5, 4, 2.0);
        assert!((m.area() - 8.0 * 6.0).abs() < 1e-12, "{}", m.area());
        let tet = TriMesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
        .unwrap();
        let want = 1.5 + 3f64.sqrt() / 2.0;
        assert!(
            (tet.area() - want).abs() < 1e-12,
            "{} vs {want}",
            tet.area()
        );
    }
}
