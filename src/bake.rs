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
//! Metres and +Y up, as the simulation already uses; `asset.generator` is `blastfield`. Buffer
//! views and both GLB chunks are 4-byte aligned. The output depends only on the scene and the
//! options: the same inputs give the same bytes.

use std::collections::HashMap;
use std::fmt;
use std::fmt::Write as _;

use glam::{Quat, Vec3, Vec4};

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
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            seconds: 3.0,
            fps: 30.0,
            every_step: false,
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

    let mut gltf = Writer::default();
    let stats = gltf.write(scene, &times, &translation, &rotation);
    let bytes = gltf.glb();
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
    fn last(&self) -> Option<[f32; N]> {
        self.values.last().copied()
    }

    /// Appends sample `k`; a third equal value in a row replaces the run's last key instead.
    /// Returns whether a key was added.
    fn push(&mut self, k: usize, v: [f32; N]) -> bool {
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
    fn constant(&self) -> bool {
        self.values.windows(2).all(|w| w[0] == w[1])
    }
}

/// Vertex colours within this of white in every channel count as white (no COLOR_0).
const COLOR_TOLERANCE: f32 = 1.0 / 512.0;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

/// Binary data of one buffer view, grown 4 bytes at a time.
#[derive(Default)]
struct View {
    bytes: Vec<u8>,
}

impl View {
    fn floats(&mut self, xs: &[f32]) -> usize {
        let at = self.bytes.len();
        for x in xs {
            self.bytes.extend_from_slice(&x.to_le_bytes());
        }
        at
    }

    fn pad(&mut self) {
        while self.bytes.len() % 4 != 0 {
            self.bytes.push(0);
        }
    }
}

/// Views, in buffer order.
const V_POSITION: usize = 0;
const V_NORMAL: usize = 1;
const V_COLOR: usize = 2;
const V_INDEX: usize = 3;
const V_ANIM: usize = 4;
const VIEW_COUNT: usize = 5;

#[derive(Default)]
struct Writer {
    views: [View; VIEW_COUNT],
    /// The accessors, in order: their view slot and the JSON after `"bufferView"`.
    accessors: Vec<(usize, String)>,
    json: String,
}

impl Writer {
    fn accessor(
        &mut self,
        view: usize,
        offset: usize,
        component: u32,
        count: usize,
        kind: &str,
        bounds: Option<(&[f32], &[f32])>,
    ) -> usize {
        let mut a = format!(
            r#""byteOffset":{offset},"componentType":{component},"count":{count},"type":"{kind}""#
        );
        if let Some((lo, hi)) = bounds {
            let _ = write!(a, r#","min":{},"max":{}"#, floats(lo), floats(hi));
        }
        a.push('}');
        self.accessors.push((view, a));
        self.accessors.len() - 1
    }

    /// Writes every section but the buffer itself; returns the counts.
    fn write(
        &mut self,
        scene: &Scene,
        times: &[f32],
        translation: &[Track<3>],
        rotation: &[Track<4>],
    ) -> BakeStats {
        let fr = &scene.fractured;
        let rm = &fr.render;
        let centres = &scene.sim.fragments().rest_centre;
        // Colours interpolated across cut triangles drift from white by rounding: only a
        // visible difference (beyond 8-bit precision) makes the file carry COLOR_0.
        let with_colors = rm
            .colors
            .iter()
            .any(|c| (*c - Vec4::ONE).abs().max_element() > COLOR_TOLERANCE);
        let mut stats = BakeStats {
            nodes: fr.fragments.len(),
            ..BakeStats::default()
        };

        // Meshes: per fragment, one primitive per material, vertices merged on the attributes
        // written.
        let mut meshes = Vec::with_capacity(fr.fragments.len());
        let mut key_of: HashMap<[u32; 10], u32> = HashMap::new();
        for (i, frag) in fr.fragments.iter().enumerate() {
            let c = centres[i];
            let mut by_material: Vec<(u32, Vec<u32>)> = Vec::new();
            let tris =
                rm.indices[frag.indices.start as usize..frag.indices.end as usize].chunks_exact(3);
            for t in tris {
                let m = rm.material[t[0] as usize];
                match by_material.iter_mut().find(|(mm, _)| *mm == m) {
                    Some((_, list)) => list.extend_from_slice(t),
                    None => by_material.push((m, t.to_vec())),
                }
            }
            by_material.sort_by_key(|(m, _)| *m);
            let mut prims = Vec::new();
            for (material, corners) in by_material {
                key_of.clear();
                let mut pos: Vec<f32> = Vec::new();
                let mut nrm: Vec<f32> = Vec::new();
                let mut col: Vec<f32> = Vec::new();
                let mut local: Vec<u32> = Vec::with_capacity(corners.len());
                for &v in &corners {
                    let v = v as usize;
                    let p = rm.positions[v] - c;
                    let nn = rm.normals[v].try_normalize().unwrap_or(Vec3::Y);
                    let cc = if with_colors {
                        rm.colors[v].clamp(Vec4::ZERO, Vec4::ONE)
                    } else {
                        Vec4::ONE
                    };
                    let mut key = [0u32; 10];
                    for (dst, x) in key.iter_mut().zip(
                        p.to_array()
                            .into_iter()
                            .chain(nn.to_array())
                            .chain(cc.to_array()),
                    ) {
                        *dst = x.to_bits();
                    }
                    let next = (pos.len() / 3) as u32;
                    let id = *key_of.entry(key).or_insert_with(|| {
                        pos.extend_from_slice(&p.to_array());
                        nrm.extend_from_slice(&nn.to_array());
                        if with_colors {
                            col.extend_from_slice(&cc.to_array());
                        }
                        next
                    });
                    local.push(id);
                }
                // Corners merged into one vertex leave zero-area triangles: drop them.
                let mut index: Vec<u32> = Vec::with_capacity(local.len());
                for t in local.chunks_exact(3) {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        index.extend_from_slice(t);
                    }
                }
                if index.is_empty() {
                    continue;
                }
                // Only referenced vertices are kept: every merged vertex came from a corner,
                // but a dropped triangle may have been a vertex's only user.
                let (pos, nrm, col, index) = compact(pos, nrm, col, index, with_colors);
                let count = pos.len() / 3;
                stats.vertices += count;
                stats.triangles += index.len() / 3;
                let (lo, hi) = bounds3(&pos);
                let off = self.views[V_POSITION].floats(&pos);
                let a_pos = self.accessor(
                    V_POSITION,
                    off,
                    FLOAT,
                    count,
                    "VEC3",
                    Some((&lo[..], &hi[..])),
                );
                let off = self.views[V_NORMAL].floats(&nrm);
                let a_nrm = self.accessor(V_NORMAL, off, FLOAT, count, "VEC3", None);
                let a_col = with_colors.then(|| {
                    let off = self.views[V_COLOR].floats(&col);
                    self.accessor(V_COLOR, off, FLOAT, count, "VEC4", None)
                });
                let idx = &mut self.views[V_INDEX];
                let off = idx.bytes.len();
                let component = if count <= usize::from(u16::MAX) {
                    for &x in &index {
                        idx.bytes.extend_from_slice(&(x as u16).to_le_bytes());
                    }
                    UNSIGNED_SHORT
                } else {
                    for &x in &index {
                        idx.bytes.extend_from_slice(&x.to_le_bytes());
                    }
                    UNSIGNED_INT
                };
                idx.pad();
                let a_idx = self.accessor(V_INDEX, off, component, index.len(), "SCALAR", None);
                let mut attrs = format!(r#""POSITION":{a_pos},"NORMAL":{a_nrm}"#);
                if let Some(a) = a_col {
                    let _ = write!(attrs, r#","COLOR_0":{a}"#);
                }
                prims.push(format!(
                    r#"{{"attributes":{{{attrs}}},"indices":{a_idx},"material":{material},"mode":4}}"#
                ));
            }
            meshes.push(prims);
        }

        // Animation: one input accessor per distinct key list, shared by channels.
        let mut inputs: HashMap<Vec<u32>, usize> = HashMap::new();
        let mut samplers: Vec<String> = Vec::new();
        let mut channels: Vec<String> = Vec::new();
        for i in 0..fr.fragments.len() {
            // (keys, values, path, accessor type, constant)
            type Channel<'a> = (&'a [u32], Vec<f32>, &'static str, &'static str, bool);
            let tracks: [Channel; 2] = [
                (
                    &translation[i].keys,
                    translation[i].values.concat(),
                    "translation",
                    "VEC3",
                    translation[i].constant(),
                ),
                (
                    &rotation[i].keys,
                    rotation[i].values.concat(),
                    "rotation",
                    "VEC4",
                    rotation[i].constant(),
                ),
            ];
            if tracks.iter().all(|t| t.4) {
                continue;
            }
            for (keys, values, path, kind, constant) in tracks {
                if constant {
                    continue;
                }
                let input = match inputs.get(keys) {
                    Some(&a) => a,
                    None => {
                        let t: Vec<f32> = keys.iter().map(|&k| times[k as usize]).collect();
                        let off = self.views[V_ANIM].floats(&t);
                        let (lo, hi) = (t[0], t[t.len() - 1]);
                        let a = self.accessor(
                            V_ANIM,
                            off,
                            FLOAT,
                            t.len(),
                            "SCALAR",
                            Some((&[lo], &[hi])),
                        );
                        inputs.insert(keys.to_vec(), a);
                        a
                    }
                };
                let off = self.views[V_ANIM].floats(&values);
                let output = self.accessor(V_ANIM, off, FLOAT, keys.len(), kind, None);
                stats.keys += keys.len();
                stats.channels += 1;
                channels.push(format!(
                    r#"{{"sampler":{},"target":{{"node":{i},"path":"{path}"}}}}"#,
                    samplers.len()
                ));
                samplers.push(format!(
                    r#"{{"input":{input},"output":{output},"interpolation":"LINEAR"}}"#
                ));
            }
        }

        // JSON.
        let j = &mut self.json;
        j.push_str(r#"{"asset":{"version":"2.0","generator":"blastfield"},"#);
        j.push_str(r#""scene":0,"scenes":[{"name":"blast","nodes":["#);
        j.push_str(&join((0..fr.fragments.len()).map(|i| i.to_string())));
        j.push_str("]}],\"nodes\":[");
        let mut mesh_index = 0usize;
        let nodes = meshes.iter().enumerate().map(|(i, prims)| {
            let c = centres[i];
            let mut node = format!(
                r#"{{"name":"fragment_{i}","translation":{},"rotation":[0,0,0,1]"#,
                floats(&c.to_array())
            );
            if !prims.is_empty() {
                let _ = write!(node, r#","mesh":{mesh_index}"#);
                mesh_index += 1;
            }
            node.push('}');
            node
        });
        let nodes = join(nodes);
        j.push_str(&nodes);
        j.push_str("],\"meshes\":[");
        let mesh_json = meshes
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.is_empty())
            .map(|(i, p)| {
                format!(
                    r#"{{"name":"fragment_{i}","primitives":[{}]}}"#,
                    join(p.iter().cloned())
                )
            });
        j.push_str(&join(mesh_json));
        j.push_str("],\"materials\":[");
        let materials = fr.materials.iter().map(|m| {
            let b = m.base_color.clamp(Vec4::ZERO, Vec4::ONE);
            format!(
                r#"{{"name":{},"pbrMetallicRoughness":{{"baseColorFactor":{},"metallicFactor":0,"roughnessFactor":0.8}},"doubleSided":{}}}"#,
                json_string(&m.name),
                floats(&b.to_array()),
                m.double_sided
            )
        });
        j.push_str(&join(materials));
        j.push(']');
        if !channels.is_empty() {
            let _ = write!(
                j,
                r#","animations":[{{"name":"blast","channels":[{}],"samplers":[{}]}}]"#,
                channels.join(","),
                samplers.join(",")
            );
        }
        // Empty views are not written (a view needs ≥ 1 byte): accessors name their view by
        // its position among the written ones.
        let mut offset = 0usize;
        let mut views = Vec::new();
        let mut view_index = [usize::MAX; VIEW_COUNT];
        for (slot, view) in self.views.iter_mut().enumerate() {
            view.pad();
            let len = view.bytes.len();
            if len == 0 {
                continue;
            }
            let target = match slot {
                V_POSITION | V_NORMAL => format!(r#","byteStride":12,"target":{ARRAY_BUFFER}"#),
                V_COLOR => format!(r#","byteStride":16,"target":{ARRAY_BUFFER}"#),
                V_INDEX => format!(r#","target":{ELEMENT_ARRAY_BUFFER}"#),
                _ => String::new(),
            };
            view_index[slot] = views.len();
            views.push(format!(
                r#"{{"buffer":0,"byteOffset":{offset},"byteLength":{len}{target}}}"#
            ));
            offset += len;
        }
        let accessors = self
            .accessors
            .iter()
            .map(|(slot, rest)| format!(r#"{{"bufferView":{},{rest}"#, view_index[*slot]));
        let _ = write!(j, r#","accessors":[{}]"#, join(accessors));
        let _ = write!(
            j,
            r#","bufferViews":[{}],"buffers":[{{"byteLength":{offset}}}]}}"#,
            views.join(",")
        );
        stats
    }

    /// The GLB container around the JSON and the buffer views.
    fn glb(self) -> Vec<u8> {
        let parts: Vec<&[u8]> = self.views.iter().map(|v| v.bytes.as_slice()).collect();
        crate::model::glb::write(self.json.as_bytes(), &parts)
    }
}

/// Drops vertices no index refers to, renumbering in first-use order.
fn compact(
    pos: Vec<f32>,
    nrm: Vec<f32>,
    col: Vec<f32>,
    index: Vec<u32>,
    with_colors: bool,
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<u32>) {
    let count = pos.len() / 3;
    let mut new_id = vec![u32::MAX; count];
    let (mut p, mut n, mut c) = (Vec::new(), Vec::new(), Vec::new());
    let mut next = 0u32;
    let index = index
        .into_iter()
        .map(|v| {
            let v = v as usize;
            if new_id[v] == u32::MAX {
                new_id[v] = next;
                next += 1;
                p.extend_from_slice(&pos[3 * v..3 * v + 3]);
                n.extend_from_slice(&nrm[3 * v..3 * v + 3]);
                if with_colors {
                    c.extend_from_slice(&col[4 * v..4 * v + 4]);
                }
            }
            new_id[v]
        })
        .collect();
    (p, n, c, index)
}

fn bounds3(xyz: &[f32]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in xyz.chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn join(items: impl Iterator<Item = String>) -> String {
    let v: Vec<String> = items.collect();
    v.join(",")
}

/// A JSON array of finite floats (Rust's shortest round-trip form, never exponents; −0 as 0).
fn floats(xs: &[f32]) -> String {
    let mut s = String::from("[");
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let x = if *x == 0.0 { 0.0 } else { *x };
        let _ = write!(s, "{x}");
    }
    s.push(']');
    s
}

/// A JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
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

    #[test]
    fn json_strings_are_escaped() {
        assert_eq!(json_string("a\"b\\c\n\u{1}é"), r#""a\"b\\c\n\u0001é""#);
        assert_eq!(floats(&[1.0, -0.0, 0.25, 1e-7]), "[1,0,0.25,0.0000001]");
    }
}
