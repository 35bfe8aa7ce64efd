//! Broad phase over swept element boxes. OWNER: CCD helper.
