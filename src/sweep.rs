//! The event-driven sweep that scales delta vectors so the surface never passes through
//! itself (DESIGN section 3). OWNER: sweep work (issue 4).
