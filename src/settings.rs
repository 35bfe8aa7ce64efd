//! Bind-time settings of a deformer: smoothing, skinning method, collision resolution, threads.
//! Every field has a documented default ([`Settings::default`]); the C API mirrors them in
//! `dm_settings`.

/// How the Laplacian smoothing weighs a vertex's neighbours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SmoothingWeights {
    /// Every neighbour counts the same (Maya, Blender "Simple").
    #[default]
    Uniform,
    /// Cotangent weights of the rest mesh, clamped to be non-negative and bounded, so
    /// slivers and obtuse triangles cannot make smoothing unstable.
    Cotangent,
    /// Each neighbour weighted by the rest length of the edge to it (Blender "Length weighted",
    /// Houdini "Edge Length").
    EdgeLength,
}

/// How skinning blends bone transforms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SkinningMethod {
    /// Linear blend skinning.
    #[default]
    LinearBlend,
    /// Dual quaternion skinning (rigid parts of each bone's transform; scale is ignored).
    DualQuaternion,
}

/// Laplacian smoothing: `p' = p + step * mask_i * (sum w_j p_j / sum w_j - p)`, `iterations` times.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothingSettings {
    /// Number of smoothing iterations; 0 makes Delta Mush equal plain skinning. Default 10.
    pub iterations: u32,
    /// Step size λ in (0, 1]. Default 0.5.
    pub step: f32,
    /// Neighbour weights. Default [`SmoothingWeights::Uniform`].
    pub weights: SmoothingWeights,
    /// Keep boundary vertices (on edges with one face) where they are. Default false.
    pub pin_boundaries: bool,
    /// Optional per input vertex factor in [0, 1] multiplying the step (0 = not smoothed).
    /// Values of welded duplicates are averaged. Default none (all 1).
    pub mask: Option<Vec<f32>>,
}

impl Default for SmoothingSettings {
    fn default() -> Self {
        Self {
            iterations: 10,
            step: 0.5,
            weights: SmoothingWeights::Uniform,
            pin_boundaries: false,
            mask: None,
        }
    }
}

/// Self-intersection resolution (the sweep of [`crate::sweep`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionSettings {
    /// Resolve self-intersections during evaluation. Default true.
    pub enabled: bool,
    /// Gap kept between colliding elements, as a fraction of the rest mesh's bounding-box
    /// diagonal. The quality passes (delta-scale and tangential smoothing) make no move
    /// shorter than it. Default 1e-4.
    pub min_separation: f32,
    /// CCD co-domain tolerance, as a fraction of the rest bounding-box diagonal. Default 1e-4,
    /// the default minimum separation: a time of impact is never late, and early by at most
    /// about this distance, so a stopped vertex keeps a gap of one to about two separations. A
    /// finer tolerance stops vertices closer to that gap at a higher narrow-phase cost.
    pub ccd_tolerance: f64,
    /// CCD iteration cap per query (a safe speed knob: only TOI accuracy suffers). Default 10000.
    pub ccd_max_iterations: u32,
    /// Iterations of the paper's tangential smoothing, run as a checked motion. Default 2.
    pub tangential_smoothing_iterations: u32,
    /// Iterations of delta-scale smoothing, run as a checked motion. Default 2.
    pub scale_smoothing_iterations: u32,
    /// Optional per input vertex region of interest: only vertices with a value > 0 take part
    /// in collision resolution. Default none (everywhere).
    pub mask: Option<Vec<f32>>,
}

impl Default for CollisionSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            min_separation: 1e-4,
            ccd_tolerance: 1e-4,
            ccd_max_iterations: 10_000,
            tangential_smoothing_iterations: 2,
            scale_smoothing_iterations: 2,
            mask: None,
        }
    }
}

/// Everything `bind` needs besides the mesh and the skin.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Settings {
    /// Smoothing operator and iterations.
    pub smoothing: SmoothingSettings,
    /// Skinning blend method. Default linear blend.
    pub skinning: SkinningMethod,
    /// Self-intersection resolution.
    pub collisions: CollisionSettings,
    /// Worker threads for evaluation, collision resolution included; 0 = rayon's global pool
    /// (all cores), 1 = the caller's thread (collision resolution in a one-thread pool).
    /// Default 0.
    pub thread_count: u32,
}
