//! Laplacian smoothing as a precomputed sparse operator (CSR), applied without allocating.
//!
//! OWNER: core helper.
