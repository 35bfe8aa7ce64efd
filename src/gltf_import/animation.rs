//! Keyframe animation: samplers with step, linear and cubic-spline interpolation (quaternions
//! by shortest-path slerp, renormalised), channels that drive node transforms.

use glam::{DQuat, DVec4};

use crate::error::{Error, Result};

use super::io_error;
use super::nodes::LocalTransform;

/// How a sampler interpolates between keyframes (glTF `sampler.interpolation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Hold each key's value until the next key.
    Step,
    /// Linear interpolation; spherical (slerp) for rotations.
    Linear,
    /// Cubic Hermite spline with in- and out-tangents stored next to each value.
    CubicSpline,
}

/// Which part of a node's transform a channel drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    /// Translation (xyz).
    Translation,
    /// Rotation (unit quaternion xyzw).
    Rotation,
    /// Scale (xyz).
    Scale,
}

/// Keyframe times and values of one channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampler {
    /// Interpolation between keys.
    pub interpolation: Interpolation,
    /// Key times in seconds, non-decreasing.
    pub times: Vec<f64>,
    /// Values (xyz with w = 0, or a quaternion xyzw); for [`Interpolation::CubicSpline`]
    /// three per key: in-tangent, value, out-tangent.
    pub values: Vec<DVec4>,
}

impl Sampler {
    /// Makes a sampler, checking that times are finite and sorted and that the number of
    /// values fits the key count.
    pub fn new(interpolation: Interpolation, times: Vec<f64>, values: Vec<DVec4>) -> Result<Self> {
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if times.is_empty() || values.len() != times.len() * per_key {
            return Err(io_error(format!(
                "animation sampler has {} keys but {} values ({per_key} per key expected)",
                times.len(),
                values.len()
            )));
        }
        if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
            return Err(io_error(
                "animation sampler times are not finite and increasing",
            ));
        }
        Ok(Self {
            interpolation,
            times,
            values,
        })
    }

    /// The value of key `k` (the middle element of a cubic-spline triple).
    fn key_value(&self, k: usize) -> DVec4 {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// The value at `time`; rotations (`is_rotation`) are interpolated on the unit sphere and
    /// returned normalised. Before the first key and after the last the end values hold.
    pub fn sample(&self, time: f64, is_rotation: bool) -> DVec4 {
        let last = self.times.len() - 1;
        let next = self.times.partition_point(|&t| t <= time);
        if next == 0 || next > last {
            let k = if next == 0 { 0 } else { last };
            return finish(self.key_value(k), is_rotation);
        }
        let k = next - 1;
        let span = self.times[next] - self.times[k];
        let s = if span > 0.0 {
            (time - self.times[k]) / span
        } else {
            0.0
        };
        let value = match self.interpolation {
            Interpolation::Step => self.values[k],
            Interpolation::Linear if is_rotation => {
                slerp_shortest(self.values[k], self.values[next], s)
            }
            Interpolation::Linear => self.values[k].lerp(self.values[next], s),
            Interpolation::CubicSpline => self.hermite(k, s, span),
        };
        finish(value, is_rotation)
    }

    /// Cubic Hermite interpolation between keys `k` and `k + 1` (glTF spec, appendix C).
    fn hermite(&self, k: usize, s: f64, span: f64) -> DVec4 {
        let (s2, s3) = (s * s, s * s * s);
        let v0 = self.values[3 * k + 1];
        let b0 = self.values[3 * k + 2];
        let a1 = self.values[3 * k + 3];
        let v1 = self.values[3 * k + 4];
        v0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + b0 * (span * (s3 - 2.0 * s2 + s))
            + v1 * (-2.0 * s3 + 3.0 * s2)
            + a1 * (span * (s3 - s2))
    }
}

/// Normalises rotations, leaves vectors alone.
fn finish(value: DVec4, is_rotation: bool) -> DVec4 {
    if is_rotation {
        value.normalize_or(DVec4::W)
    } else {
        value
    }
}

/// Spherical linear interpolation from `a` to `b` along the shorter arc.
fn slerp_shortest(a: DVec4, b: DVec4, s: f64) -> DVec4 {
    let qa = DQuat::from_vec4(a).normalize();
    let mut qb = DQuat::from_vec4(b).normalize();
    if qa.dot(qb) < 0.0 {
        qb = -qb;
    }
    DVec4::from(qa.slerp(qb, s))
}

/// One animated property of one node.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Index of the animated node.
    pub node: usize,
    /// The animated part of its transform.
    pub property: Property,
    /// Keys and interpolation.
    pub sampler: Sampler,
}

impl Channel {
    /// Overwrites this channel's property of its node in `pose` with the value at `time`.
    pub fn apply(&self, time: f64, pose: &mut [LocalTransform]) {
        let value = self
            .sampler
            .sample(time, self.property == Property::Rotation);
        let (mut translation, mut rotation, mut scale) = pose[self.node].to_trs();
        match self.property {
            Property::Translation => translation = value.truncate(),
            Property::Rotation => rotation = DQuat::from_vec4(value),
            Property::Scale => scale = value.truncate(),
        }
        pose[self.node] = LocalTransform::Trs {
            translation,
            rotation,
            scale,
        };
    }
}

/// A glTF animation: the node channels it drives (morph weight channels are not read).
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// Its name in the file, if any.
    pub name: Option<String>,
    /// Translation, rotation and scale channels.
    pub channels: Vec<Channel>,
    /// Earliest key time over all channels (0 without channels).
    pub start: f64,
    /// Latest key time over all channels (0 without channels).
    pub end: f64,
}

impl Animation {
    /// Makes an animation from its channels; its time range covers every key.
    pub fn new(name: Option<String>, channels: Vec<Channel>) -> Self {
        let times = || {
            channels
                .iter()
                .flat_map(|c| c.sampler.times.iter().copied())
        };
        let start = times().reduce(f64::min).unwrap_or(0.0);
        let end = times().reduce(f64::max).unwrap_or(0.0);
        Self {
            name,
            channels,
            start,
            end,
        }
    }

    /// Length in seconds.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }

    /// Most keys of any channel.
    pub fn max_keyframes(&self) -> usize {
        self.channels
            .iter()
            .map(|c| c.sampler.times.len())
            .max()
            .unwrap_or(0)
    }

    /// Poses `pose` (local transforms of every node) at `time`.
    pub fn apply(&self, time: f64, pose: &mut [LocalTransform]) {
        for channel in &self.channels {
            channel.apply(time, pose);
        }
    }

    /// Frame times from start to end at `fps` frames per second; the end is always included.
    pub fn frame_times(&self, fps: f64) -> Vec<f64> {
        let steps = (self.duration() * fps + 1e-6).floor() as usize;
        let mut times: Vec<f64> = (0..=steps).map(|k| self.start + k as f64 / fps).collect();
        if self.end - times[steps] > 1e-6 / fps {
            times.push(self.end);
        }
        times
    }
}

/// Reads every animation of a document (`buffers` indexed like its buffers); morph-target
/// weight channels are skipped.
pub fn read_animations(document: &gltf::Document, buffers: &[Vec<u8>]) -> Result<Vec<Animation>> {
    document
        .animations()
        .map(|animation| {
            let mut channels = Vec::new();
            for channel in animation.channels() {
                if let Some(channel) = read_channel(&channel, buffers).map_err(|e| {
                    Error::new(
                        e.kind,
                        format!("animation {}: {}", animation.index(), e.message),
                    )
                })? {
                    channels.push(channel);
                }
            }
            Ok(Animation::new(
                animation.name().map(str::to_owned),
                channels,
            ))
        })
        .collect()
}

/// One channel, `None` for morph-target weights (not applied by the importer).
fn read_channel(
    channel: &gltf::animation::Channel<'_>,
    buffers: &[Vec<u8>],
) -> Result<Option<Channel>> {
    use gltf::animation::util::ReadOutputs;
    let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let times: Vec<f64> = reader
        .read_inputs()
        .ok_or_else(|| io_error("channel has no input times"))?
        .map(f64::from)
        .collect();
    let outputs = reader
        .read_outputs()
        .ok_or_else(|| io_error("channel has no output values"))?;
    let vec3 = |v: [f32; 3]| DVec4::new(v[0].into(), v[1].into(), v[2].into(), 0.0);
    let (property, values): (Property, Vec<DVec4>) = match outputs {
        ReadOutputs::Translations(it) => (Property::Translation, it.map(vec3).collect()),
        ReadOutputs::Scales(it) => (Property::Scale, it.map(vec3).collect()),
        ReadOutputs::Rotations(it) => (
            Property::Rotation,
            it.into_f32()
                .map(|q| DVec4::from(q.map(f64::from)))
                .collect(),
        ),
        ReadOutputs::MorphTargetWeights(_) => return Ok(None),
    };
    let interpolation = match channel.sampler().interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    };
    Ok(Some(Channel {
        node: channel.target().node().index(),
        property,
        sampler: Sampler::new(interpolation, times, values)?,
    }))
}
