//! Static self-intersection check: pairs of triangles that intersect, with exact predicates.
//! OWNER: sweep work (issue 4).
