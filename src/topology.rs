//! Mesh topology: welding by position, adjacency in CSR form, edges, boundaries and every kind
//! of odd element (non-manifold edges and vertices, isolated vertices, degenerate faces).
//!
//! Conventions:
//! - Welding is greedy in input order: an input vertex joins the earliest welded vertex whose
//!   representative lies within the tolerance, otherwise it starts a new one. So the lowest
//!   input index represents each welded vertex and welded ids are numbered in order of first
//!   appearance. Buckets of a uniform grid (cell = tolerance) make it O(n) expected.
//! - A face with fewer than 3 corners or fewer than 3 distinct welded vertices is degenerate
//!   and takes no part in the connectivity (no edges, no triangles). A face with 3 or more
//!   distinct vertices but zero area is also reported as degenerate; it keeps its edges (its
//!   connectivity is real) but gets no triangles, since CCD cannot use flat ones.
//! - An edge counts the polygons using it (not the triangles of the fan triangulation).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::{DVec3, Vec3};

use crate::error::{Error, Result};

/// A weld tolerance that merges the copies glTF and game engines make at UV and normal seams
/// (one millionth of the bounding-box diagonal) without merging distinct vertices.
pub const DEFAULT_WELD_TOLERANCE: f32 = 1e-6;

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
    /// Welded vertices with no edge (referenced by no face, or only by degenerate ones).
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
    /// Welded vertices with no edge: used by no face, or only by degenerate ones.
    pub isolated_vertices: Vec<u32>,
    /// Degenerate faces (indices of input faces).
    pub degenerate_faces: Vec<u32>,
    /// Whether each face takes part in the connectivity (3+ distinct welded vertices).
    face_connected: Vec<bool>,
}

/// One use of an undirected edge by a polygon: the edge key, and the two corners (indices into
/// `face_vertices`) at its lower and higher vertex.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct EdgeUse {
    key: u64,
    face: u32,
    low_corner: u32,
    high_corner: u32,
}

impl Topology {
    /// Builds the topology of `positions` (input vertices) and `faces`. Vertices closer than
    /// `weld_tolerance` times the bounding-box diagonal are welded; a negative tolerance
    /// turns welding off (zero welds exact duplicates only). Fails on out-of-range indices,
    /// non-finite positions or face sizes that disagree with the index count; never panics
    /// on odd topology.
    pub fn build(positions: &[Vec3], faces: FaceList<'_>, weld_tolerance: f32) -> Result<Self> {
        validate(positions, faces, weld_tolerance)?;
        let (weld_map, representatives) = weld(positions, weld_tolerance);
        let welded: Vec<Vec3> = representatives
            .iter()
            .map(|&r| positions[r as usize])
            .collect();
        let face_offsets = face_offsets(faces);
        let face_vertices: Vec<u32> = faces
            .indices
            .iter()
            .map(|&i| weld_map[i as usize])
            .collect();
        let mut topology = Topology {
            weld_map,
            representatives,
            positions: welded,
            face_offsets,
            face_vertices,
            ..Default::default()
        };
        topology.classify_faces();
        topology.build_edges_and_fans();
        topology.build_neighbors();
        topology.build_boundary_loops();
        topology.isolated_vertices = (0..topology.vertex_count() as u32)
            .filter(|&v| topology.neighbors(v).is_empty())
            .collect();
        Ok(topology)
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

    /// Number of polygons (degenerate ones included).
    pub fn face_count(&self) -> usize {
        self.face_offsets.len() - 1
    }

    /// The welded vertices of polygon `f`, in order.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_vertices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// The triangles of polygon `f`'s fan triangulation (none for a degenerate polygon):
    /// triangles are stored in polygon order.
    pub fn face_triangles(&self, f: usize) -> &[[u32; 3]] {
        let f = f as u32;
        let begin = self.triangle_faces.partition_point(|&g| g < f);
        let end = self.triangle_faces.partition_point(|&g| g <= f);
        &self.triangles[begin..end]
    }

    /// Whether polygon `f` takes part in the connectivity (3 or more distinct welded vertices).
    pub fn is_face_connected(&self, f: usize) -> bool {
        self.face_connected[f]
    }

    /// For each welded vertex, whether it lies on a boundary edge.
    pub fn boundary_vertex_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.vertex_count()];
        for &e in &self.boundary_edges {
            let [a, b] = self.edges[e as usize];
            mask[a as usize] = true;
            mask[b as usize] = true;
        }
        mask
    }

    /// The median length of the polygon edges in the rest pose, **as a fraction of the rest
    /// bounding-box diagonal** (the unit of every relative setting, `min_separation`
    /// included); the upper of the two middle lengths for an even count, 0 without edges or
    /// with a zero diagonal.
    ///
    /// The scale a collision `min_separation` should stay below: a larger gap makes nearly
    /// every face a collision candidate of faces a few rings away, and a frame can take
    /// seconds to minutes instead of milliseconds.
    pub fn median_edge_length(&self) -> f32 {
        let diagonal = f64::from(bbox_diagonal(&self.positions));
        if self.edges.is_empty() || diagonal == 0.0 {
            return 0.0;
        }
        let point = |v: u32| self.positions[v as usize].as_dvec3();
        let mut lengths: Vec<f64> = (self.edges.iter())
            .map(|&[a, b]| point(a).distance(point(b)))
            .collect();
        let middle = lengths.len() / 2;
        let (_, median, _) = lengths.select_nth_unstable_by(middle, f64::total_cmp);
        (*median / diagonal) as f32
    }

    /// The counts of this topology.
    pub fn summary(&self) -> TopologySummary {
        TopologySummary {
            input_vertex_count: self.weld_map.len(),
            vertex_count: self.vertex_count(),
            edge_count: self.edges.len(),
            face_count: self.face_count(),
            triangle_count: self.triangles.len(),
            boundary_edge_count: self.boundary_edges.len(),
            boundary_loop_count: self.boundary_loops.len(),
            nonmanifold_edge_count: self.nonmanifold_edges.len(),
            nonmanifold_vertex_count: self.nonmanifold_vertices.len(),
            isolated_vertex_count: self.isolated_vertices.len(),
            degenerate_face_count: self.degenerate_faces.len(),
        }
    }

    /// Marks degenerate faces and fan-triangulates the others.
    fn classify_faces(&mut self) {
        let face_count = self.face_count();
        self.face_connected = vec![false; face_count];
        for f in 0..face_count {
            let connected = distinct_count_at_least_3(self.face(f));
            self.face_connected[f] = connected;
            if !connected || self.polygon_area_is_zero(f) {
                self.degenerate_faces.push(f as u32);
                continue;
            }
            let (begin, end) = (
                self.face_offsets[f] as usize,
                self.face_offsets[f + 1] as usize,
            );
            let corners = &self.face_vertices[begin..end];
            let first = corners[0];
            for pair in corners[1..].windows(2) {
                let tri = [first, pair[0], pair[1]];
                if tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
                    self.triangles.push(tri);
                    self.triangle_faces.push(f as u32);
                }
            }
        }
    }

    /// Whether polygon `f` has zero area (its Newell normal vanishes relative to its size).
    fn polygon_area_is_zero(&self, f: usize) -> bool {
        let corners = self.face(f);
        let origin = self.positions[corners[0] as usize].as_dvec3();
        let mut normal = DVec3::ZERO;
        let mut extent = 0.0f64;
        for pair in corners[1..].windows(2) {
            let a = self.positions[pair[0] as usize].as_dvec3() - origin;
            let b = self.positions[pair[1] as usize].as_dvec3() - origin;
            normal += a.cross(b);
            extent = extent.max(a.length_squared()).max(b.length_squared());
        }
        normal.length() <= 1e-12 * extent
    }

    /// Unique edges with their face counts, and non-manifold vertices from the fans of faces
    /// around each vertex (corners joined through shared edges, with a union-find).
    fn build_edges_and_fans(&mut self) {
        let mut uses = sort_by_edge(self.edge_uses(), self.vertex_count());
        uses.dedup_by(|a, b| a.key == b.key && a.face == b.face);
        let mut fans = UnionFind::new(self.face_vertices.len());
        let mut start = 0;
        while start < uses.len() {
            let key = uses[start].key;
            let end = start + uses[start..].iter().take_while(|u| u.key == key).count();
            let edge = self.edges.len() as u32;
            self.edges.push([(key >> 32) as u32, key as u32]);
            let count = (end - start) as u32;
            self.edge_face_counts.push(count);
            match count {
                1 => self.boundary_edges.push(edge),
                2 => {}
                _ => self.nonmanifold_edges.push(edge),
            }
            for u in &uses[start + 1..end] {
                fans.union(uses[start].low_corner, u.low_corner);
                fans.union(uses[start].high_corner, u.high_corner);
            }
            start = end;
        }
        self.nonmanifold_vertices = self.find_nonmanifold_vertices(&mut fans);
    }

    /// Every (edge, face) use of the connected faces, skipping repeated consecutive corners.
    fn edge_uses(&self) -> Vec<EdgeUse> {
        let mut uses = Vec::with_capacity(self.face_vertices.len());
        for f in 0..self.face_count() {
            if !self.face_connected[f] {
                continue;
            }
            let begin = self.face_offsets[f] as usize;
            let n = self.face_offsets[f + 1] as usize - begin;
            for k in 0..n {
                let (ca, cb) = (begin + k, begin + (k + 1) % n);
                let (a, b) = (self.face_vertices[ca], self.face_vertices[cb]);
                if a == b {
                    continue;
                }
                let ((lo, lo_c), (hi, hi_c)) = if a < b {
                    ((a, ca), (b, cb))
                } else {
                    ((b, cb), (a, ca))
                };
                uses.push(EdgeUse {
                    key: (u64::from(lo) << 32) | u64::from(hi),
                    face: f as u32,
                    low_corner: lo_c as u32,
                    high_corner: hi_c as u32,
                });
            }
        }
        uses
    }

    /// Vertices on a non-manifold edge, or whose corners fall into more than one fan.
    fn find_nonmanifold_vertices(&self, fans: &mut UnionFind) -> Vec<u32> {
        let mut flagged = vec![false; self.vertex_count()];
        for &e in &self.nonmanifold_edges {
            for v in self.edges[e as usize] {
                flagged[v as usize] = true;
            }
        }
        let mut first_fan = vec![u32::MAX; self.vertex_count()];
        for f in 0..self.face_count() {
            if !self.face_connected[f] {
                continue;
            }
            for c in self.face_offsets[f]..self.face_offsets[f + 1] {
                let v = self.face_vertices[c as usize] as usize;
                let root = fans.find(c);
                if first_fan[v] == u32::MAX {
                    first_fan[v] = root;
                } else if first_fan[v] != root {
                    flagged[v] = true;
                }
            }
        }
        (0..self.vertex_count() as u32)
            .filter(|&v| flagged[v as usize])
            .collect()
    }

    /// CSR neighbour lists from the sorted unique edges (each row comes out sorted: all lower
    /// neighbours are pushed, in increasing order, before any higher one).
    fn build_neighbors(&mut self) {
        let n = self.vertex_count();
        let mut offsets = vec![0u32; n + 1];
        for &[a, b] in &self.edges {
            offsets[a as usize + 1] += 1;
            offsets[b as usize + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill: Vec<u32> = offsets[..n].to_vec();
        let mut indices = vec![0u32; self.edges.len() * 2];
        for &[a, b] in &self.edges {
            indices[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            indices[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        self.neighbor_offsets = offsets;
        self.neighbor_indices = indices;
    }

    /// Chains of boundary edges: from an unused boundary edge, walk to an unused boundary
    /// edge at the far vertex until none is left (a closed loop returns to its start).
    fn build_boundary_loops(&mut self) {
        let mut at_vertex: HashMap<u32, Vec<u32>> = HashMap::new();
        for (slot, &e) in self.boundary_edges.iter().enumerate() {
            for v in self.edges[e as usize] {
                at_vertex.entry(v).or_default().push(slot as u32);
            }
        }
        let mut used = vec![false; self.boundary_edges.len()];
        for first in 0..self.boundary_edges.len() {
            if used[first] {
                continue;
            }
            used[first] = true;
            let [start, mut current] = self.edges[self.boundary_edges[first] as usize];
            let mut chain = vec![start];
            while current != start {
                chain.push(current);
                let next = at_vertex[&current]
                    .iter()
                    .copied()
                    .find(|&s| !used[s as usize]);
                let Some(slot) = next else { break };
                used[slot as usize] = true;
                let [a, b] = self.edges[self.boundary_edges[slot as usize] as usize];
                current = if a == current { b } else { a };
            }
            self.boundary_loops.push(chain);
        }
    }
}

/// Sorts edge uses by (edge, face): a counting sort on the lower vertex, then a sort of each
/// (short) bucket.
fn sort_by_edge(uses: Vec<EdgeUse>, vertex_count: usize) -> Vec<EdgeUse> {
    let mut starts = vec![0usize; vertex_count + 1];
    for u in &uses {
        starts[(u.key >> 32) as usize + 1] += 1;
    }
    for v in 0..vertex_count {
        starts[v + 1] += starts[v];
    }
    let mut fill = starts.clone();
    let mut sorted = uses.clone();
    for u in uses {
        let slot = &mut fill[(u.key >> 32) as usize];
        sorted[*slot] = u;
        *slot += 1;
    }
    for span in starts.windows(2) {
        sorted[span[0]..span[1]].sort_unstable();
    }
    sorted
}

/// Whether a polygon has at least 3 distinct vertices.
fn distinct_count_at_least_3(corners: &[u32]) -> bool {
    let Some(&a) = corners.first() else {
        return false;
    };
    let Some(&b) = corners.iter().find(|&&v| v != a) else {
        return false;
    };
    corners.iter().any(|&v| v != a && v != b)
}

/// Checks positions, indices and face sizes before anything is built.
fn validate(positions: &[Vec3], faces: FaceList<'_>, weld_tolerance: f32) -> Result<()> {
    crate::error::check_finite_points(positions, "positions")?;
    if weld_tolerance.is_nan() {
        return Err(Error::non_finite("weld_tolerance is NaN"));
    }
    if positions.len() >= u32::MAX as usize || faces.indices.len() >= u32::MAX as usize {
        return Err(Error::invalid(
            "more than 2^32 - 1 vertices or face corners",
        ));
    }
    match faces.sizes {
        None if !faces.indices.len().is_multiple_of(3) => {
            return Err(Error::count_mismatch(format!(
                "{} face indices is not a multiple of 3 (faces are triangles when no sizes are given)",
                faces.indices.len()
            )));
        }
        Some(sizes) => {
            let total: u64 = sizes.iter().map(|&s| u64::from(s)).sum();
            if total != faces.indices.len() as u64 {
                return Err(Error::count_mismatch(format!(
                    "face sizes add up to {total} corners but {} face indices were given",
                    faces.indices.len()
                )));
            }
        }
        None => {}
    }
    match faces
        .indices
        .iter()
        .position(|&i| i as usize >= positions.len())
    {
        None => Ok(()),
        Some(c) => Err(Error::out_of_range(format!(
            "face_indices[{c}] = {} is out of range for {} vertices",
            faces.indices[c],
            positions.len()
        ))),
    }
}

/// Corner offsets of the faces (len = faces + 1); sizes were validated to fit.
fn face_offsets(faces: FaceList<'_>) -> Vec<u32> {
    let mut offsets = vec![0u32];
    let mut total = 0u32;
    match faces.sizes {
        Some(sizes) => {
            offsets.reserve(sizes.len());
            for &s in sizes {
                total += s;
                offsets.push(total);
            }
        }
        None => offsets.extend((1..=faces.indices.len() / 3).map(|f| (3 * f) as u32)),
    }
    offsets
}

/// The length of the diagonal of the bounding box of `points` (0 when empty).
pub fn bbox_diagonal(points: &[Vec3]) -> f32 {
    if points.is_empty() {
        return 0.0;
    }
    let (lo, hi) = points
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    (hi - lo).length()
}

/// Input-to-welded map and representatives (see the module docs for the rule).
fn weld(positions: &[Vec3], weld_tolerance: f32) -> (Vec<u32>, Vec<u32>) {
    if weld_tolerance < 0.0 {
        let ids: Vec<u32> = (0..positions.len() as u32).collect();
        return (ids.clone(), ids);
    }
    let radius = weld_tolerance * bbox_diagonal(positions);
    if radius > 0.0 && radius.is_finite() {
        weld_within(positions, radius)
    } else {
        weld_exact(positions)
    }
}

/// Welds exact duplicates (`-0.0` equals `0.0`).
fn weld_exact(positions: &[Vec3]) -> (Vec<u32>, Vec<u32>) {
    let mut first: FastMap<[u32; 3], u32> = FastMap::default();
    first.reserve(positions.len());
    let mut map = Vec::with_capacity(positions.len());
    let mut reps = Vec::new();
    for (i, p) in positions.iter().enumerate() {
        let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
        let id = *first.entry(key).or_insert_with(|| {
            reps.push(i as u32);
            (reps.len() - 1) as u32
        });
        map.push(id);
    }
    (map, reps)
}

/// Welds vertices within `radius` of an earlier representative, using a grid of cell size
/// `radius` so only the 27 cells around a vertex need looking at. Each cell holds a chain of
/// representatives (`heads` -> `next`), so no cell allocates.
fn weld_within(positions: &[Vec3], radius: f32) -> (Vec<u32>, Vec<u32>) {
    const END: u32 = u32::MAX;
    let cell_of = |p: Vec3| -> [i64; 3] { (p / radius).floor().to_array().map(|c| c as i64) };
    let mut heads: FastMap<[i64; 3], u32> = FastMap::default();
    heads.reserve(positions.len());
    let mut next: Vec<u32> = Vec::new();
    let mut map = Vec::with_capacity(positions.len());
    let mut reps: Vec<u32> = Vec::new();
    let r2 = radius * radius;
    for (i, &p) in positions.iter().enumerate() {
        let c = cell_of(p);
        let mut best = END;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                    let mut id = heads.get(&key).copied().unwrap_or(END);
                    while id != END {
                        let q = positions[reps[id as usize] as usize];
                        if id < best && q.distance_squared(p) <= r2 {
                            best = id;
                        }
                        id = next[id as usize];
                    }
                }
            }
        }
        if best == END {
            best = reps.len() as u32;
            reps.push(i as u32);
            let head = heads.entry(c).or_insert(END);
            next.push(*head);
            *head = best;
        }
        map.push(best);
    }
    (map, reps)
}

/// A hash map with a cheap multiplicative hash: the keys here are small integer arrays built
/// from the input, and only lookups (never iteration order) affect the results.
type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<MixHasher>>;

/// Multiply-rotate hashing of the written words (not DoS resistant; not needed here).
#[derive(Default)]
struct MixHasher(u64);

impl Hasher for MixHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_u32(&mut self, word: u32) {
        self.write_u64(u64::from(word));
    }

    fn write_i64(&mut self, word: i64) {
        self.write_u64(word as u64);
    }
}

/// Union-find over `u32` ids with path halving and union by lower root.
struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.parent[hi as usize] = lo;
        }
    }
}

#[cfg(test)]
mod tests;

/// An `n x n` vertex grid of unit quads in the xy plane, vertex `i` at height `height(i)`
/// (unit tests' mesh).
#[cfg(test)]
pub(crate) fn quad_grid(n: u32, height: impl Fn(u32) -> f32) -> Topology {
    let positions: Vec<Vec3> = (0..n * n)
        .map(|i| Vec3::new((i % n) as f32, (i / n) as f32, height(i)))
        .collect();
    let mut indices = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let i = y * n + x;
            indices.extend([i, i + 1, i + n + 1, i + n]);
        }
    }
    let sizes = vec![4; indices.len() / 4];
    let faces = FaceList {
        sizes: Some(&sizes),
        indices: &indices,
    };
    Topology::build(&positions, faces, DEFAULT_WELD_TOLERANCE).unwrap()
}
