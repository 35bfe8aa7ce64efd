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
    /// shorter than it. Keep it below the mesh's edge lengths (relative): faces nearer than it
    /// at the start are all candidates, and on MakeHuman subdiv1 (median edge 1.5e-3) 1e-2
    /// took 140 s at its worst pose. Default 1e-4.
    pub min_separation: f32,
    /// CCD co-domain tolerance, as a fraction of the rest bounding-box diagonal; 0 (the
    /// default) follows the minimum separation: `max(min_separation, `
    /// [`FOLLOWING_CCD_TOLERANCE_FLOOR`]`)`, which is 1e-4 at the default separation (see
    /// [`CollisionSettings::ccd_tolerance_fraction`]). A time of impact is never late, and early
    /// by at most about this distance, so with the default a stopped vertex keeps a gap of one
    /// to about two separations at any separation. A finer tolerance stops vertices closer to
    /// the separation at a narrow-phase cost that grows with separation / tolerance (random
    /// sheet stacks at separation 1e-2: about 22x slower with a tolerance of 1e-4 than with
    /// 1e-2).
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
            ccd_tolerance: 0.0,
            ccd_max_iterations: 10_000,
            tangential_smoothing_iterations: 2,
            scale_smoothing_iterations: 2,
            mask: None,
        }
    }
}

/// The smallest CCD tolerance (relative) that a `ccd_tolerance` of 0 gives: the tolerance at
/// separations at or below the default one, 0 included.
pub const FOLLOWING_CCD_TOLERANCE_FLOOR: f64 = 1e-4;

impl CollisionSettings {
    /// The CCD tolerance in use, as a fraction of the rest bounding-box diagonal: `ccd_tolerance`
    /// when it is positive, otherwise the minimum separation, at least
    /// [`FOLLOWING_CCD_TOLERANCE_FLOOR`].
    pub fn ccd_tolerance_fraction(&self) -> f64 {
        if self.ccd_tolerance > 0.0 {
            self.ccd_tolerance
        } else {
            f64::from(self.min_separation).max(FOLLOWING_CCD_TOLERANCE_FLOOR)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ccd_tolerance_follows_the_separation_unless_it_is_set() {
        let at = |min_separation: f32, ccd_tolerance: f64| {
            CollisionSettings {
                min_separation,
                ccd_tolerance,
                ..CollisionSettings::default()
            }
            .ccd_tolerance_fraction()
        };
        // The default settings use the tolerance they used before it followed: 1e-4.
        assert_eq!(CollisionSettings::default().ccd_tolerance_fraction(), 1e-4);
        assert_eq!(at(1e-2, 0.0), f64::from(1e-2f32));
        assert_eq!(at(0.0, 0.0), FOLLOWING_CCD_TOLERANCE_FLOOR);
        assert_eq!(at(1e-6, 0.0), FOLLOWING_CCD_TOLERANCE_FLOOR);
        assert_eq!(at(1e-2, 1e-5), 1e-5);
        assert_eq!(at(0.0, 3e-4), 3e-4);
    }
}
