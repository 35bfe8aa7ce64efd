//! Mesh topology: welding by position, adjacency in CSR form, edges, boundaries and every kind
//! of odd element (non-manifold edges and vertices, isolated vertices, degenerate faces).
//!
//! OWNER: core helper. Interface fixed by the skeleton; fill in the bodies.

use glam::Vec3;

use crate::error::Result;

/// Faces of an input mesh: `sizes[f]` corners each (NULL/None = all triangles), `indices`
/// concatenated, indexing input vertices.
#[derive(Clone, Copy, Debug)]
pub struct FaceList<'a> {
    /// Corner count of each face; `None` means every face is a triangle.
    pub sizes: Option<&'a [u32]>,
    /// Input vertex index of every corner, face after face.
    pub indices: &'a [u32],
}

/// Counts summarising a [`Topology`] (what `dm_topology_info` reports).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TopologySummary {
    /// Input vertices.
    pub input_vertex_count: usize,
    /// Welded vertices (distinct positions within the weld tolerance).
    pub vertex_count: usize,
    /// Distinct undirected edges of the polygons (not of the triangulation).
    pub edge_count: usize,
    /// Faces as given (polygons), degenerate ones included.
    pub face_count: usize,
    /// Triangles after fan triangulation of the non-degenerate faces.
    pub triangle_count: usize,
    /// Edges with exactly one incident face.
    pub boundary_edge_count: usize,
    /// Closed loops formed by boundary edges.
    pub boundary_loop_count: usize,
    /// Edges with three or more incident faces.
    pub nonmanifold_edge_count: usize,
    /// Vertices whose faces do not form a single fan (bowties), or on a non-manifold edge.
    pub nonmanifold_vertex_count: usize,
    /// Welded vertices referenced by no face.
    pub isolated_vertex_count: usize,
    /// Faces with fewer than 3 distinct welded vertices or zero area.
    pub degenerate_face_count: usize,
}

/// The connectivity of a welded mesh. All vertex ids are welded ids unless named `input`.
#[derive(Clone, Debug, Default)]
pub struct Topology {
    /// Input vertex -> welded vertex.
    pub weld_map: Vec<u32>,
    /// Welded vertex -> the first input vertex that maps to it.
    pub representatives: Vec<u32>,
    /// Rest position of each welded vertex (that of its representative).
    pub positions: Vec<Vec3>,
    /// Polygon corner offsets (len = faces + 1) into [`Topology::face_vertices`].
    pub face_offsets: Vec<u32>,
    /// Welded vertex of every polygon corner.
    pub face_vertices: Vec<u32>,
    /// Fan triangulation of the non-degenerate polygons, welded ids.
    pub triangles: Vec<[u32; 3]>,
    /// Polygon each triangle came from.
    pub triangle_faces: Vec<u32>,
    /// Distinct undirected polygon edges, `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Number of polygons using each edge.
    pub edge_face_counts: Vec<u32>,
    /// CSR offsets (len = vertices + 1) into [`Topology::neighbor_indices`].
    pub neighbor_offsets: Vec<u32>,
    /// Sorted neighbour ids of each vertex (through polygon edges).
    pub neighbor_indices: Vec<u32>,
    /// Indices into [`Topology::edges`] of boundary edges.
    pub boundary_edges: Vec<u32>,
    /// Boundary loops as vertex sequences.
    pub boundary_loops: Vec<Vec<u32>>,
    /// Indices into [`Topology::edges`] of non-manifold edges.
    pub nonmanifold_edges: Vec<u32>,
    /// Non-manifold vertices.
    pub nonmanifold_vertices: Vec<u32>,
    /// Welded vertices used by no face.
    pub isolated_vertices: Vec<u32>,
    /// Degenerate faces (indices of input faces).
    pub degenerate_faces: Vec<u32>,
}

impl Topology {
    /// Builds the topology of `positions` (input vertices) and `faces`. Vertices closer than
    /// `weld_tolerance` times the bounding-box diagonal are welded; a negative tolerance
    /// turns welding off. Fails on out-of-range indices, non-finite positions or face sizes
    /// that disagree with the index count; never panics on odd topology.
    pub fn build(positions: &[Vec3], faces: FaceList<'_>, weld_tolerance: f32) -> Result<Self> {
        let _ = (positions, faces, weld_tolerance);
        todo!("core helper")
    }

    /// The sorted neighbours of welded vertex `v`.
    pub fn neighbors(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.neighbor_indices
            [self.neighbor_offsets[v] as usize..self.neighbor_offsets[v + 1] as usize]
    }

    /// Number of welded vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The counts of this topology.
    pub fn summary(&self) -> TopologySummary {
        todo!("core helper")
    }
}
