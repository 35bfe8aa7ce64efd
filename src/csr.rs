//! A compressed sparse row table of `u32` values: the fixed adjacency the checks and the
//! broad phase look up (vertex to faces, to leaf positions, to triangles and edges).

/// A compressed sparse row table: row `r` holds the values paired with `r`, in input order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Csr {
    /// Row `r` is `values[offsets[r]..offsets[r + 1]]`.
    offsets: Vec<u32>,
    /// The values of every row, row after row.
    values: Vec<u32>,
}

impl Csr {
    /// Number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Number of values in all rows.
    pub(crate) fn entries(&self) -> usize {
        self.values.len()
    }

    /// The values of row `r`.
    pub(crate) fn row(&self, r: usize) -> &[u32] {
        &self.values[self.offsets[r] as usize..self.offsets[r + 1] as usize]
    }
}

/// The table of `rows` rows holding `entries` (row, value).
pub(crate) fn csr(rows: usize, entries: impl Iterator<Item = (u32, u32)> + Clone) -> Csr {
    let mut offsets = vec![0u32; rows + 1];
    for (r, _) in entries.clone() {
        offsets[r as usize + 1] += 1;
    }
    for r in 0..rows {
        offsets[r + 1] += offsets[r];
    }
    let mut next = offsets.clone();
    let mut values = vec![0; offsets[rows] as usize];
    for (r, value) in entries {
        values[next[r as usize] as usize] = value;
        next[r as usize] += 1;
    }
    Csr { offsets, values }
}
