//! Baking a blast into a binary glTF 2.0 file (`.glb`) that any glTF tool can play back.
//!
//! [`bake_glb`] resets the scene's simulation, runs it for [`BakeOptions::seconds`] and writes:
//!
//! - **one node per fragment**, named `fragment_N` (N = the fragment index), whose mesh holds
//!   that fragment's triangles from the shared render mesh with vertices re-expressed relative
//!   to the fragment's rest centre c. At time t the node's translation is the centre's position
//!   p(t) and its rotation the fragment's rotation q(t), so a vertex x of the rest pose lands at
//!   `p(t) + q(t)·(x − c)`, the simulation's own world position. The nodes' static transforms
//!   are the rest pose (translation c, identity rotation).
//! - **materials**: outer faces keep the source material(s) (base colour factor and
//!   double-sidedness; base-colour *textures are not exported*, and neither are UVs), inner and
//!   side faces use the fracture's interior material. One primitive per material a fragment
//!   uses, with POSITION (with min/max), NORMAL, and COLOR_0 when the mesh has a vertex colour
//!   visibly different from white (beyond 1/512 in a channel). Vertices that differ only in attributes the file does not carry (the crack
//!   distances) are merged; indices are 16-bit where a primitive has few enough vertices.
//! - **one animation** with, per fragment that moves, a translation and a rotation channel
//!   (LINEAR), sampled at t = k / fps for k = 0 … ⌊seconds · fps⌋ (or at every simulation step
//!   with [`BakeOptions::every_step`]). A sample takes the state of the **last simulation step
//!   not after its time** (no interpolation between steps: with fps = 1/τ, the default 100 Hz
//!   step, the keys are the steps themselves). A channel whose value never changes is left out,
//!   so a fragment the blast never reaches has no channels at all; runs of identical
//!   consecutive keys keep only their first and last key, which LINEAR interpolation
//!   reproduces exactly. Each rotation key is negated when its dot product with the previous
//!   key is negative, so interpolation takes the short way round.
//!
//! - **the compact form** (the default; [`BakeOptions::uncompressed`] writes the plain one
//!   described above): the same nodes, meshes and keys with quantised attributes
//!   (KHR_mesh_quantization: 11-bit positions over one scale carried by every mesh node's
//!   scale, 8-bit octahedral normals, 8-bit colours, 16-bit rotations) and every buffer view
//!   compressed with meshoptimizer's codecs (EXT_meshopt_compression), triangles in
//!   vertex-cache order, and the slivers that quantisation flattens to no area dropped: the
//!   86-piece teapot, 3 s at 30 fps, takes about 1.8 MB instead of 9.3 MB. See `compact`.
//!
//! Metres and +Y up, as the simulation already uses; `asset.generator` is `blastfield`. The JSON
//! chunk is a typed [`gltf::json::Root`] serialised by serde (accessor bounds are the f32 values
//! widened exactly to f64), built in named steps: materials, meshes (with their accessors),
//! nodes and the scene, the animation, then the buffer and its views. Buffer views and both
//! GLB chunks are 4-byte aligned. The output depends only on the scene and the options: the
//! same inputs give the same bytes.

use std::fmt;

use glam::Quat;

mod compact;
mod writer;

use writer::Writer;

use crate::scene::Scene;

/// Longest bake (s).
pub const MAX_SECONDS: f32 = 600.0;
/// Most keys one channel may have (samples over the whole bake).
pub const MAX_KEYS_PER_CHANNEL: usize = 100_000;
/// Most keys over all channels together (keeps memory and file size bounded).
pub const MAX_KEYS_TOTAL: usize = 20_000_000;

/// What to bake.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BakeOptions {
    /// Length of the animation (s), in (0, [`MAX_SECONDS`]]. Default: 3.
    pub seconds: f32,
    /// Samples per second (Hz), > 0; ignored with `every_step`. Default: 30.
    pub fps: f32,
    /// Sample every simulation step (every τ) instead of at `fps`. Default: false.
    pub every_step: bool,
    /// Write plain float vertices and keys instead of the compact form (KHR_mesh_quantization
    /// and EXT_meshopt_compression, see `compact`), for tools without a meshopt decoder.
    /// Default: false.
    pub uncompressed: bool,
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            seconds: 3.0,
            fps: 30.0,
            every_step: false,
            uncompressed: false,
        }
    }
}

/// Why a bake failed.
#[derive(Clone, Debug, PartialEq)]
pub enum BakeError {
    /// `seconds` is NaN, infinite, ≤ 0 or above [`MAX_SECONDS`].
    Seconds(f32),
    /// `fps` is NaN, infinite or ≤ 0.
    Fps(f32),
    /// More samples per channel than [`MAX_KEYS_PER_CHANNEL`].
    TooManyKeys {
        /// Samples the options ask for.
        keys: usize,
    },
    /// More keys over all fragments than [`MAX_KEYS_TOTAL`].
    TooManyKeysTotal,
    /// The scene has no fragments or no triangles.
    EmptyScene,
    /// The simulation produced a NaN or infinite pose.
    NonFinite {
        /// The fragment.
        fragment: usize,
        /// Simulated time (s).
        time: f32,
    },
}

impl fmt::Display for BakeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BakeError::Seconds(s) => write!(
                f,
                "bake length must be a number of seconds in (0, {MAX_SECONDS}], got {s}"
            ),
            BakeError::Fps(v) => write!(
                f,
                "frames per second must be a finite number > 0, got {v}"
            ),
            BakeError::TooManyKeys { keys } => write!(
                f,
                "{keys} keys per channel: at most {MAX_KEYS_PER_CHANNEL}; lower the fps or the length"
            ),
            BakeError::TooManyKeysTotal => write!(
                f,
                "more than {MAX_KEYS_TOTAL} animation keys in all; lower the fps, the length or the pieces"
            ),
            BakeError::EmptyScene => write!(f, "the scene has no fragments to bake"),
            BakeError::NonFinite { fragment, time } => write!(
                f,
                "fragment {fragment} has a NaN or infinite pose at t = {time} s"
            ),
        }
    }
}

impl std::error::Error for BakeError {}

/// Counts of what a bake wrote (see [`bake_glb_with_stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BakeStats {
    /// Fragment nodes.
    pub nodes: usize,
    /// Samples per channel before collapsing runs.
    pub samples: usize,
    /// Channels written (translation and rotation counted separately).
    pub channels: usize,
    /// Keys over all channels, after collapsing runs.
    pub keys: usize,
    /// Simulation steps run.
    pub steps: u64,
    /// Triangles written.
    pub triangles: usize,
    /// Vertices written.
    pub vertices: usize,
}

/// Bakes the scene's blast into a `.glb`; see the module docs for the file's layout.
///
/// The simulation is reset first and left at the end of the bake.
///
/// # Errors
/// [`BakeError`] for options out of range, an empty scene, or a non-finite simulated pose.
pub fn bake_glb(scene: &mut Scene, opts: &BakeOptions) -> Result<Vec<u8>, BakeError> {
    bake_glb_with_stats(scene, opts).map(|(bytes, _)| bytes)
}

/// [`bake_glb`], also returning counts of what was written.
///
/// # Errors
/// As [`bake_glb`].
pub fn bake_glb_with_stats(
    scene: &mut Scene,
    opts: &BakeOptions,
) -> Result<(Vec<u8>, BakeStats), BakeError> {
    if !(opts.seconds.is_finite() && opts.seconds > 0.0 && opts.seconds <= MAX_SECONDS) {
        return Err(BakeError::Seconds(opts.seconds));
    }
    let fps_ok = opts.fps.is_finite() && opts.fps > 0.0;
    if !(opts.every_step || fps_ok) {
        return Err(BakeError::Fps(opts.fps));
    }
    let n = scene.fractured.fragments.len();
    if n == 0 || scene.sim.fragments().len() != n || scene.fractured.render.indices.is_empty() {
        return Err(BakeError::EmptyScene);
    }
    let tau = f64::from(scene.sim.params().tau);
    let seconds = f64::from(opts.seconds);
    // Sample times and the step whose state each one shows.
    let (times, steps): (Vec<f32>, Vec<u64>) = {
        let (rate, count) = if opts.every_step {
            (1.0 / tau, (seconds / tau + 1e-6).floor())
        } else {
            let fps = f64::from(opts.fps);
            (fps, (seconds * fps + 1e-6).floor())
        };
        let keys = count as usize + 1;
        if count >= MAX_KEYS_PER_CHANNEL as f64 {
            return Err(BakeError::TooManyKeys {
                keys: if count < 1e12 { keys } else { usize::MAX },
            });
        }
        (0..keys)
            .map(|k| {
                let t = k as f64 / rate;
                let step = if opts.every_step {
                    k as u64
                } else {
                    (t / tau + 1e-6).floor() as u64
                };
                (t as f32, step)
            })
            .unzip()
    };

    // Simulate, keeping per fragment the keys that survive run collapsing.
    scene.sim.reset();
    let mut translation: Vec<Track<3>> = vec![Track::default(); n];
    let mut rotation: Vec<Track<4>> = vec![Track::default(); n];
    let mut total_keys = 0usize;
    for (k, &step) in steps.iter().enumerate() {
        while scene.sim.steps() < step {
            scene.sim.step();
        }
        let f = scene.sim.fragments();
        for i in 0..n {
            let p = f.position[i];
            let mut q = f.rotation[i];
            if !(p.is_finite() && q.is_finite()) {
                return Err(BakeError::NonFinite {
                    fragment: i,
                    time: scene.sim.time(),
                });
            }
            if let Some(prev) = rotation[i].last() {
                if Quat::from_array(prev).dot(q) < 0.0 {
                    q = -q;
                }
            }
            total_keys += usize::from(translation[i].push(k, p.to_array()));
            total_keys += usize::from(rotation[i].push(k, q.to_array()));
        }
        if total_keys > MAX_KEYS_TOTAL {
            return Err(BakeError::TooManyKeysTotal);
        }
    }

    let mut gltf = Writer::new(!opts.uncompressed);
    let stats = gltf.write(scene, &times, &translation, &rotation);
    let bytes = if opts.uncompressed {
        gltf.glb()
    } else {
        gltf.compact_glb()
    };
    Ok((
        bytes,
        BakeStats {
            samples: times.len(),
            steps: scene.sim.steps(),
            ..stats
        },
    ))
}

/// One channel's keys after run collapsing: sample indices and values.
#[derive(Clone, Debug, Default)]
struct Track<const N: usize> {
    keys: Vec<u32>,
    values: Vec<[f32; N]>,
}

impl<const N: usize> Track<N> {
    pub(super) fn last(&self) -> Option<[f32; N]> {
        self.values.last().copied()
    }

    /// Appends sample `k`; a third equal value in a row replaces the run's last key instead.
    /// Returns whether a key was added.
    pub(super) fn push(&mut self, k: usize, v: [f32; N]) -> bool {
        let len = self.values.len();
        if len >= 2 && self.values[len - 1] == v && self.values[len - 2] == v {
            self.keys[len - 1] = k as u32;
            return false;
        }
        self.keys.push(k as u32);
        self.values.push(v);
        true
    }

    /// Whether the value never changes (the channel can be left out).
    pub(super) fn constant(&self) -> bool {
        self.values.windows(2).all(|w| w[0] == w[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_keep_their_first_and_last_key() {
        let mut t = Track::<1>::default();
        for (k, v) in [0.0, 0.0, 0.0, 1.0, 2.0, 2.0, 2.0, 2.0]
            .into_iter()
            .enumerate()
        {
            t.push(k, [v]);
        }
        assert_eq!(t.keys, [0, 2, 3, 4, 7]);
        assert_eq!(t.values, [[0.0], [0.0], [1.0], [2.0], [2.0]]);
        assert!(!t.constant());
        let mut still = Track::<1>::default();
        for k in 0..5 {
            still.push(k, [3.0]);
        }
        assert_eq!(still.keys, [0, 4]);
        assert!(still.constant());
    }
}
