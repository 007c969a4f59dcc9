//! glTF 2.0 import from bytes (`.glb`, or `.gltf` with `data:` or caller-supplied buffers).
//!
//! The `gltf` crate supplies the JSON schema types only: its importer needs a file system or
//! rejects URI images, and its validation can panic on some malformed files, so the loader
//! reads the document itself with every index and byte range checked (see `gltf_data`).
//!
//! What is loaded: every triangle primitive (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN,
//! indexed or not) of every mesh node of the default scene (else the first scene; a file with
//! no scene uses its root nodes, and one with no nodes its meshes), in world space:
//!
//! ```text
//!   world(node) = world(parent) · local(node)      local = matrix, or T · R · S
//!   p' = world · p          n' = normalize((M₃⁻¹)ᵀ · n)      (M₃: upper 3 × 3 of world)
//!   det M₃ < 0 (mirrored): each triangle's winding is reversed so it stays counter-clockwise
//! ```
//!
//! Each mesh node becomes one part (`Mesh::triangle_part`), numbered in scene order. Normals
//! are computed (area-weighted) where a primitive has none. TEXCOORD_0, COLOR_0 and the
//! material's base colour factor and base colour texture (PNG or JPEG bytes, kept encoded) are
//! carried over; other material properties are not.
//!
//! Policy: geometry errors (bad indices or byte ranges, non-finite positions, undecodable
//! compression) fail the load with a message a user can act on; appearance problems (a
//! missing or unsupported image, a bad material index) become warnings and a plain material.
//! Zero-area triangles are dropped and counted.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::hash::BuildHasher;

use glam::{DVec3, Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::json::accessor::ComponentType;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use gltf::json::{Root, Value};

use super::gltf_data::{decode_data_uri, find_resource, split_container, Buffers};
use super::mesh::{Material, Mesh, Texture};

/// Largest accepted input file, and largest buffer: 512 MiB.
pub const MAX_INPUT_BYTES: usize = 512 << 20;
/// Largest accepted number of triangles in the scene (counted before degenerate ones are
/// dropped, over all instances of each mesh).
pub const MAX_TRIANGLES: usize = 5_000_000;
/// Largest accepted number of vertices in the scene (over all instances).
pub const MAX_VERTICES: usize = 8_000_000;
/// Largest accepted element count of one accessor.
pub const MAX_ACCESSOR_ELEMENTS: usize = 3 * MAX_TRIANGLES + 2;

/// Extensions that change how geometry is stored, which this loader cannot decode.
const UNDECODABLE: &[(&str, &str)] = &[
    ("KHR_draco_mesh_compression", "Draco mesh compression"),
    ("EXT_meshopt_compression", "meshopt compression"),
    ("KHR_meshopt_compression", "meshopt compression"),
    ("KHR_mesh_quantization", "mesh quantization"),
];

/// Extensions that store images in formats other than PNG and JPEG.
const IMAGE_FORMATS: &[&str] = &[
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
    "MSFT_texture_dds",
];

/// Files a `.gltf` refers to by relative URI (`.bin` buffers, images), supplied by the caller:
/// in the browser, the files dropped together with the `.gltf`.
///
/// The loader asks for the URI as written, then percent-decoded, then without a leading `./`,
/// then by its file name alone, so a map keyed by file name is enough.
pub trait Resources {
    /// The bytes of the file called `name`, if supplied.
    fn get(&self, name: &str) -> Option<&[u8]>;
}

/// No external files: for `.glb` and self-contained `.gltf`.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoResources;

impl Resources for NoResources {
    fn get(&self, _: &str) -> Option<&[u8]> {
        None
    }
}

impl<S: BuildHasher> Resources for HashMap<String, Vec<u8>, S> {
    fn get(&self, name: &str) -> Option<&[u8]> {
        HashMap::get(self, name).map(Vec::as_slice)
    }
}

impl Resources for BTreeMap<String, Vec<u8>> {
    fn get(&self, name: &str) -> Option<&[u8]> {
        BTreeMap::get(self, name).map(Vec::as_slice)
    }
}

/// Why a file could not be loaded. `Display` gives a message for the user, saying what to do.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LoadError {
    /// Not a glTF file at all, or a damaged `.glb` container.
    NotGltf(String),
    /// The JSON does not parse or lacks the structure glTF requires.
    Json(String),
    /// `extensionsRequired` names a geometry encoding this loader cannot decode.
    UnsupportedExtension { name: String, feature: String },
    /// A buffer refers to a file that was not supplied.
    MissingResource { what: String, uri: String },
    /// An index, byte range or type in the file is wrong.
    Invalid(String),
    /// A vertex position is NaN or infinite.
    NonFinite(String),
    /// The scene holds nothing to break.
    NoTriangles(String),
    /// More than [`MAX_TRIANGLES`] triangles or [`MAX_VERTICES`] vertices.
    TooManyTriangles { triangles: u64, vertices: u64 },
    /// More than [`MAX_INPUT_BYTES`] bytes, or an accessor longer than
    /// [`MAX_ACCESSOR_ELEMENTS`].
    TooLarge {
        what: String,
        bytes: u64,
        limit: u64,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotGltf(m) | Self::NonFinite(m) | Self::NoTriangles(m) => f.write_str(m),
            Self::Json(m) => write!(f, "the glTF JSON is invalid: {m}"),
            Self::UnsupportedExtension { name, feature } => write!(
                f,
                "the file requires the glTF extension {name} ({feature}), which this loader \
                 cannot decode: re-export the model without {feature}"
            ),
            Self::MissingResource { what, uri } => write!(
                f,
                "{what} refers to the file '{uri}', which was not supplied: load it together \
                 with the .gltf file, or export a .glb, which embeds it"
            ),
            Self::Invalid(m) => write!(f, "the glTF file is invalid: {m}"),
            Self::TooManyTriangles {
                triangles,
                vertices,
            } => write!(
                f,
                "the scene has {triangles} triangles and {vertices} vertices, more than the \
                 limits of {MAX_TRIANGLES} triangles and {MAX_VERTICES} vertices: simplify \
                 (decimate) the model and try again"
            ),
            Self::TooLarge { what, bytes, limit } => write!(
                f,
                "{what} is too large ({bytes}, limit {limit}): simplify or split the model"
            ),
        }
    }
}

impl std::error::Error for LoadError {}

/// What the loader did, for display and for tests.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadStats {
    /// Distinct glTF meshes that contributed triangles.
    pub meshes: usize,
    /// Mesh nodes that contributed triangles (= `Mesh::part_count`).
    pub mesh_nodes: usize,
    /// Triangle primitives loaded, counting each instance.
    pub primitives: usize,
    /// Point and line primitives skipped.
    pub skipped_primitives: usize,
    /// Triangles in the source, before degenerate ones were dropped.
    pub source_triangles: usize,
    /// Zero-area triangles dropped.
    pub degenerate_triangles: usize,
    /// Primitives whose normals were computed from the faces.
    pub computed_normals: usize,
}

/// A loaded scene: one merged mesh, plus what the user should know about the file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedModel {
    pub mesh: Mesh,
    /// Things that were ignored or repaired, one sentence each.
    pub warnings: Vec<String>,
    pub stats: LoadStats,
}

/// Loads a `.glb` or `.gltf` from its bytes; `resources` supplies the external files a
/// `.gltf` refers to (use [`NoResources`] when there are none).
///
/// # Errors
/// Any input that is not a loadable glTF 2.0 scene gives a [`LoadError`]; no input panics.
pub fn load_gltf(bytes: &[u8], resources: &dyn Resources) -> Result<LoadedModel, LoadError> {
    if bytes.len() > MAX_INPUT_BYTES {
        return Err(LoadError::TooLarge {
            what: "the file".to_owned(),
            bytes: bytes.len() as u64,
            limit: MAX_INPUT_BYTES as u64,
        });
    }
    let container = split_container(bytes)?;
    let mut warnings = Vec::new();
    let root = parse_document(container.json, &mut warnings)?;
    let mut loader = Loader {
        root: &root,
        buffers: Buffers::new(&root, container.bin, resources),
        resources,
        warnings,
        stats: LoadStats::default(),
        materials: HashMap::new(),
        images: HashMap::new(),
        mesh: Mesh::default(),
    };
    let instances = scene_instances(&root)?;
    loader.check_size(&instances)?;
    loader.load(&instances)?;
    Ok(loader.finish())
}

/// JSON text → document, with the checks that must come before the schema is applied.
fn parse_document(json: &[u8], warnings: &mut Vec<String>) -> Result<Root, LoadError> {
    let mut value: Value = gltf::json::deserialize::from_slice(json).map_err(|e| {
        LoadError::Json(format!(
            "{e} (the file may be truncated or not glTF); export it again"
        ))
    })?;
    let Some(object) = value.as_object_mut() else {
        return Err(LoadError::Json(
            "the top level is not a JSON object".to_owned(),
        ));
    };
    let version = object
        .get("asset")
        .and_then(|a| a.get("version"))
        .and_then(Value::as_str)
        .unwrap_or("");
    if version.starts_with('1') || version.starts_with("0.") {
        return Err(LoadError::NotGltf(format!(
            "this is glTF {version}; only glTF 2.0 is supported: convert or re-export the model \
             as glTF 2.0"
        )));
    }
    if let Some(required) = object.get("extensionsRequired").and_then(Value::as_array) {
        for name in required.iter().filter_map(Value::as_str) {
            if let Some(&(_, feature)) = UNDECODABLE.iter().find(|(n, _)| *n == name) {
                return Err(LoadError::UnsupportedExtension {
                    name: name.to_owned(),
                    feature: feature.to_owned(),
                });
            } else if IMAGE_FORMATS.contains(&name) {
                warnings.push(format!(
                    "textures stored with {name} are not supported (PNG and JPEG are); \
                     materials use their base colour"
                ));
            } else {
                warnings.push(format!(
                    "the file requires the extension {name}, which is not supported and was \
                     ignored: the model may look different"
                ));
            }
        }
    }
    // A texture whose only image comes from an extension (KTX2, WebP) has no `source`, which
    // the schema types require: point it at no image, so it is reported and skipped.
    if let Some(textures) = object.get_mut("textures").and_then(Value::as_array_mut) {
        for t in textures.iter_mut().filter_map(Value::as_object_mut) {
            t.entry("source").or_insert(Value::from(u32::MAX));
        }
    }
    gltf::json::deserialize::from_value(value)
        .map_err(|e| LoadError::Json(format!("not a valid glTF 2.0 document: {e}")))
}

/// One mesh node of the scene with its world transform.
struct Instance {
    node: Option<usize>,
    mesh: usize,
    world: Mat4,
}

/// The mesh nodes of the scene to load, in depth-first order.
fn scene_instances(root: &Root) -> Result<Vec<Instance>, LoadError> {
    let roots: Vec<usize> = if let Some(scene) = root.scene {
        let Some(s) = root.scenes.get(scene.value()) else {
            return Err(LoadError::Invalid(format!(
                "the default scene is {}, but the file has {} scenes",
                scene.value(),
                root.scenes.len()
            )));
        };
        s.nodes.iter().map(|n| n.value()).collect()
    } else if let Some(s) = root.scenes.first() {
        s.nodes.iter().map(|n| n.value()).collect()
    } else if !root.nodes.is_empty() {
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for c in node.children.iter().flatten() {
                if let Some(flag) = is_child.get_mut(c.value()) {
                    *flag = true;
                }
            }
        }
        (0..root.nodes.len()).filter(|&i| !is_child[i]).collect()
    } else {
        return Ok((0..root.meshes.len())
            .map(|mesh| Instance {
                node: None,
                mesh,
                world: Mat4::IDENTITY,
            })
            .collect());
    };

    let mut instances = Vec::new();
    let mut visited = vec![false; root.nodes.len()];
    let mut stack: Vec<(usize, Mat4)> = roots.iter().rev().map(|&n| (n, Mat4::IDENTITY)).collect();
    while let Some((index, parent)) = stack.pop() {
        let Some(node) = root.nodes.get(index) else {
            return Err(LoadError::Invalid(format!(
                "the scene refers to node {index}, but the file has {} nodes",
                root.nodes.len()
            )));
        };
        // glTF node graphs are trees; a cycle or a shared child would repeat forever or
        // duplicate geometry.
        if std::mem::replace(&mut visited[index], true) {
            return Err(LoadError::Invalid(format!(
                "node {index} appears twice in the scene's hierarchy (a cycle or a node with \
                 two parents)"
            )));
        }
        let world = parent * local_transform(node, index)?;
        if let Some(mesh) = node.mesh {
            if mesh.value() >= root.meshes.len() {
                return Err(LoadError::Invalid(format!(
                    "node {index} refers to mesh {}, but the file has {} meshes",
                    mesh.value(),
                    root.meshes.len()
                )));
            }
            instances.push(Instance {
                node: Some(index),
                mesh: mesh.value(),
                world,
            });
        }
        for child in node.children.iter().flatten().rev() {
            stack.push((child.value(), world));
        }
    }
    Ok(instances)
}

fn local_transform(node: &gltf::json::Node, index: usize) -> Result<Mat4, LoadError> {
    let bad = |what: &str| {
        LoadError::Invalid(format!(
            "node {index} has a non-finite or degenerate {what}"
        ))
    };
    if let Some(m) = node.matrix {
        let m = Mat4::from_cols_array(&m);
        return if m.is_finite() {
            Ok(m)
        } else {
            Err(bad("matrix"))
        };
    }
    let t = Vec3::from_array(node.translation.unwrap_or([0.0; 3]));
    let s = Vec3::from_array(node.scale.unwrap_or([1.0; 3]));
    let r = Vec4::from_array(node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0));
    // Exporters write unit quaternions to 6 or so digits: renormalise, reject only garbage.
    let r = Quat::from_vec4(r.try_normalize().ok_or_else(|| bad("rotation"))?);
    if !t.is_finite() || !s.is_finite() {
        return Err(bad("translation or scale"));
    }
    Ok(Mat4::from_scale_rotation_translation(s, r, t))
}

struct Loader<'a> {
    root: &'a Root,
    buffers: Buffers<'a>,
    resources: &'a dyn Resources,
    warnings: Vec<String>,
    stats: LoadStats,
    /// glTF material index (`None`: the default material) → index in `mesh.materials`.
    materials: HashMap<Option<usize>, u32>,
    /// glTF image index → index in `mesh.textures`, or `None` when it could not be used.
    images: HashMap<usize, Option<usize>>,
    mesh: Mesh,
}

impl Loader<'_> {
    /// Counts triangles and vertices from the accessor counts before any data is read, so an
    /// oversized scene is refused before it is allocated.
    fn check_size(&self, instances: &[Instance]) -> Result<(), LoadError> {
        let (mut triangles, mut vertices) = (0u64, 0u64);
        for inst in instances {
            for prim in &self.root.meshes[inst.mesh].primitives {
                let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
                    continue;
                };
                let count = |i: usize| self.root.accessors.get(i).map_or(0, |a| a.count.0);
                let n = count(pos.value());
                let k = prim.indices.map_or(n, |i| count(i.value()));
                triangles += match prim.mode {
                    Checked::Valid(Mode::Triangles) => k / 3,
                    Checked::Valid(Mode::TriangleStrip | Mode::TriangleFan) => k.saturating_sub(2),
                    _ => 0,
                };
                vertices += n;
            }
        }
        if triangles > MAX_TRIANGLES as u64 || vertices > MAX_VERTICES as u64 {
            return Err(LoadError::TooManyTriangles {
                triangles,
                vertices,
            });
        }
        Ok(())
    }

    fn load(&mut self, instances: &[Instance]) -> Result<(), LoadError> {
        let mut meshes_used = vec![false; self.root.meshes.len()];
        let mut skipped_modes: Vec<&'static str> = Vec::new();
        for inst in instances {
            let part = self.mesh.part_count;
            let before = self.mesh.triangles.len();
            let mesh = &self.root.meshes[inst.mesh];
            let name = mesh
                .name
                .as_ref()
                .map_or_else(|| format!("mesh {}", inst.mesh), |n| format!("mesh '{n}'"));
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let what = format!("{name} primitive {p}");
                let mode = match prim.mode {
                    Checked::Valid(
                        m @ (Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan),
                    ) => m,
                    Checked::Valid(other) => {
                        self.stats.skipped_primitives += 1;
                        let kind = match other {
                            Mode::Points => "points",
                            _ => "lines",
                        };
                        if !skipped_modes.contains(&kind) {
                            skipped_modes.push(kind);
                        }
                        continue;
                    }
                    Checked::Invalid => {
                        self.stats.skipped_primitives += 1;
                        self.warnings
                            .push(format!("{what} has an unknown mode and was skipped"));
                        continue;
                    }
                };
                self.add_primitive(prim, mode, &what, inst.world, part)?;
            }
            if self.mesh.triangles.len() > before {
                self.mesh.part_count += 1;
                meshes_used[inst.mesh] = true;
                if inst.node.is_some_and(|n| self.root.nodes[n].skin.is_some()) {
                    self.warnings.push(format!(
                        "{name} is skinned; it was loaded in its bind pose, without animation"
                    ));
                }
            }
        }
        for kind in skipped_modes {
            self.warnings.push(format!(
                "primitives made of {kind} were skipped: only triangles can be fractured"
            ));
        }
        self.stats.meshes = meshes_used.iter().filter(|&&u| u).count();
        self.stats.mesh_nodes = self.mesh.part_count as usize;
        if self.mesh.triangles.is_empty() {
            return Err(LoadError::NoTriangles(if instances.is_empty() {
                "the scene contains no meshes, so there is nothing to break: export the model \
                 with its meshes"
                    .to_owned()
            } else if self.stats.degenerate_triangles > 0 {
                format!(
                    "all {} triangles of the scene have zero area, so there is nothing to break",
                    self.stats.degenerate_triangles
                )
            } else {
                format!(
                    "the scene has no triangles ({} primitives of points or lines), so there is \
                     nothing to break: export the model's surfaces as triangles",
                    self.stats.skipped_primitives
                )
            }));
        }
        Ok(())
    }

    fn add_primitive(
        &mut self,
        prim: &gltf::json::mesh::Primitive,
        mode: Mode,
        what: &str,
        world: Mat4,
        part: u32,
    ) -> Result<(), LoadError> {
        use ComponentType::{F32, U16, U8};
        let root = self.root;
        let attribute = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|i| i.value());
        let Some(pos) = attribute(Semantic::Positions) else {
            return Err(LoadError::Invalid(format!(
                "{what} has no POSITION attribute, which glTF requires"
            )));
        };
        let positions = self
            .buffers
            .read_floats(
                root,
                pos,
                &format!("POSITION of {what}"),
                &[3],
                &[(F32, false)],
            )
            .map_err(|e| match e {
                LoadError::Invalid(m) if m.contains("expected 3 components of type f32") => {
                    LoadError::Invalid(format!(
                        "{m}; quantized positions (KHR_mesh_quantization) are not supported: \
                         re-export without quantization"
                    ))
                }
                e => e,
            })?;
        let n = positions.values.len() / 3;
        if let Some(k) = positions.values.iter().position(|v| !v.is_finite()) {
            return Err(LoadError::NonFinite(format!(
                "{what}: vertex {} has a NaN or infinite position; the file is damaged, export \
                 it again",
                k / 3
            )));
        }
        let local: Vec<Vec3> = positions
            .values
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect();
        drop(positions);

        let same_count = |name: &str, len: usize| -> Result<(), LoadError> {
            if len == n {
                Ok(())
            } else {
                Err(LoadError::Invalid(format!(
                    "{name} of {what} has {len} elements but POSITION has {n}"
                )))
            }
        };
        let normals = match attribute(Semantic::Normals) {
            Some(i) => {
                let f = self.buffers.read_floats(
                    root,
                    i,
                    &format!("NORMAL of {what}"),
                    &[3],
                    &[(F32, false)],
                )?;
                same_count("NORMAL", f.values.len() / 3)?;
                Some(f.values)
            }
            None => None,
        };
        let uvs = match attribute(Semantic::TexCoords(0)) {
            Some(i) => {
                let f = self.buffers.read_floats(
                    root,
                    i,
                    &format!("TEXCOORD_0 of {what}"),
                    &[2],
                    &[(F32, false), (U8, true), (U16, true)],
                )?;
                same_count("TEXCOORD_0", f.values.len() / 2)?;
                Some(f.values)
            }
            None => None,
        };
        let colors = match attribute(Semantic::Colors(0)) {
            Some(i) => {
                let f = self.buffers.read_floats(
                    root,
                    i,
                    &format!("COLOR_0 of {what}"),
                    &[3, 4],
                    &[(F32, false), (U8, true), (U16, true)],
                )?;
                same_count("COLOR_0", f.values.len() / f.dims)?;
                Some(f)
            }
            None => None,
        };
        let indices = match prim.indices {
            Some(i) => {
                let idx =
                    self.buffers
                        .read_indices(root, i.value(), &format!("indices of {what}"))?;
                if let Some((k, &v)) = idx.iter().enumerate().find(|(_, &v)| v as usize >= n) {
                    return Err(LoadError::Invalid(format!(
                        "{what}: index {k} is {v}, out of range for its {n} vertices"
                    )));
                }
                idx
            }
            None => (0..n as u32).collect(),
        };
        let mut triangles = assemble(mode, &indices);
        drop(indices);
        self.stats.primitives += 1;
        self.stats.source_triangles += triangles.len();

        // World space, and the triangles that survive.
        let mirrored = Mat3::from_mat4(world).determinant() < 0.0;
        let placed: Vec<Vec3> = local.iter().map(|&p| world.transform_point3(p)).collect();
        if placed.iter().any(|p| !p.is_finite()) {
            return Err(LoadError::NonFinite(format!(
                "{what}: the node transforms move vertices to infinity; fix the scale of its \
                 nodes"
            )));
        }
        let before = triangles.len();
        triangles.retain(|&t| !is_degenerate(&local, t) && !has_no_area(&placed, t));
        self.stats.degenerate_triangles += before - triangles.len();
        drop(local);
        if mirrored {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }

        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        let mut world_normals: Option<Vec<Vec3>> = normals.and_then(|v| {
            v.chunks_exact(3)
                .map(|c| (normal_matrix * Vec3::new(c[0], c[1], c[2])).try_normalize())
                .collect()
        });
        if world_normals.is_none() {
            self.stats.computed_normals += 1;
            if attribute(Semantic::Normals).is_some() {
                self.warnings.push(format!(
                    "{what} has zero or invalid normals; they were recomputed from the faces"
                ));
            }
            world_normals = Some(face_normals(&placed, &triangles));
        }

        let material = self.material(prim.material.map(|m| m.value()));
        let base = self.mesh.positions.len() as u32;
        let m = &mut self.mesh;
        m.positions.extend_from_slice(&placed);
        m.normals.extend(world_normals.unwrap_or_default());
        match uvs {
            Some(v) => {
                m.has_uvs = true;
                m.uvs
                    .extend(v.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
            }
            None => m.uvs.resize(m.positions.len(), Vec2::ZERO),
        }
        match colors {
            Some(c) => {
                m.has_colors = true;
                m.colors.extend(
                    c.values.chunks_exact(c.dims).map(|c| {
                        Vec4::new(c[0], c[1], c[2], if c.len() == 4 { c[3] } else { 1.0 })
                    }),
                );
            }
            None => m.colors.resize(m.positions.len(), Vec4::ONE),
        }
        m.triangle_material
            .resize(m.triangle_material.len() + triangles.len(), material);
        m.triangle_part
            .resize(m.triangle_part.len() + triangles.len(), part);
        m.triangles
            .extend(triangles.iter().map(|t| t.map(|i| i + base)));
        Ok(())
    }

    /// Index in `mesh.materials` of a glTF material, converting it on first use.
    fn material(&mut self, index: Option<usize>) -> u32 {
        let index = match index {
            Some(i) if i >= self.root.materials.len() => {
                self.warnings.push(format!(
                    "material {i} does not exist; the default material was used"
                ));
                None
            }
            other => other,
        };
        if let Some(&m) = self.materials.get(&index) {
            return m;
        }
        let material = match index {
            None => Material::default(),
            Some(i) => self.convert_material(i),
        };
        let slot = self.mesh.materials.len() as u32;
        self.mesh.materials.push(material);
        self.materials.insert(index, slot);
        slot
    }

    fn convert_material(&mut self, index: usize) -> Material {
        let root = self.root;
        let src = &root.materials[index];
        let name = src
            .name
            .clone()
            .unwrap_or_else(|| format!("material {index}"));
        let pbr = &src.pbr_metallic_roughness;
        let factor = Vec4::from_array(pbr.base_color_factor.0);
        let base_color = if factor.is_finite() {
            factor.clamp(Vec4::ZERO, Vec4::ONE)
        } else {
            self.warnings.push(format!(
                "material '{name}' has a non-finite base colour; white was used"
            ));
            Vec4::ONE
        };
        let base_color_texture = pbr.base_color_texture.as_ref().and_then(|info| {
            if info.tex_coord != 0 {
                self.warnings.push(format!(
                    "material '{name}' maps its texture with TEXCOORD_{}; only TEXCOORD_0 is \
                     loaded",
                    info.tex_coord
                ));
            }
            let texture = root.textures.get(info.index.value());
            let Some(image) = texture.map(|t| t.source.value()) else {
                self.warnings.push(format!(
                    "material '{name}' refers to texture {}, which does not exist",
                    info.index.value()
                ));
                return None;
            };
            self.texture(image, &name)
        });
        Material {
            name,
            base_color,
            base_color_texture,
            double_sided: src.double_sided,
        }
    }

    /// Index in `mesh.textures` of image `index`, loading it on first use; `None` (with a
    /// warning) when it is missing or not PNG/JPEG.
    fn texture(&mut self, index: usize, material: &str) -> Option<usize> {
        if let Some(&t) = self.images.get(&index) {
            return t;
        }
        let loaded = self.image_bytes(index, material);
        let slot = loaded.map(|(bytes, mime_type)| {
            self.mesh.textures.push(Texture { mime_type, bytes });
            self.mesh.textures.len() - 1
        });
        self.images.insert(index, slot);
        slot
    }

    fn image_bytes(&mut self, index: usize, material: &str) -> Option<(Vec<u8>, String)> {
        let root = self.root;
        let warn = |this: &mut Self, why: String| {
            this.warnings.push(format!(
                "the texture of material '{material}' was not loaded ({why}); its base colour is \
                 used instead"
            ));
            None
        };
        let Some(image) = root.images.get(index) else {
            return warn(self, "it has no PNG or JPEG image".to_owned());
        };
        let declared = image.mime_type.as_ref().map(|m| m.0.clone());
        let bytes = match (&image.uri, image.buffer_view) {
            (Some(uri), _) => match decode_data_uri(uri) {
                Some(Ok((bytes, _))) => bytes,
                Some(Err(e)) => return warn(self, format!("image {index} has {e}")),
                None => match find_resource(self.resources, uri) {
                    Some(b) => b.to_vec(),
                    None => {
                        return warn(self, format!("the image file '{uri}' was not supplied"));
                    }
                },
            },
            (None, Some(view)) => match self.buffers.view(root, view.value()) {
                Ok(b) => b.to_vec(),
                Err(e) => return warn(self, e.to_string()),
            },
            (None, None) => return warn(self, format!("image {index} has no data")),
        };
        match sniff_image(&bytes) {
            Some(mime) => Some((bytes, mime.to_owned())),
            None => warn(
                self,
                format!(
                    "image {index} is {}, not PNG or JPEG",
                    declared.as_deref().unwrap_or("of an unknown format")
                ),
            ),
        }
    }

    fn finish(mut self) -> LoadedModel {
        if self.stats.degenerate_triangles > 0 {
            self.warnings.push(format!(
                "{} degenerate (zero-area) triangles were dropped",
                self.stats.degenerate_triangles
            ));
        }
        LoadedModel {
            mesh: self.mesh,
            warnings: self.warnings,
            stats: self.stats,
        }
    }
}

/// The triangles of a primitive of `mode` over `indices` (glTF 2.0 §3.7.2.1: strips alternate
/// their winding so every triangle keeps the first one's orientation; fans pivot on the first
/// vertex).
fn assemble(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                let (a, b, c) = (indices[i], indices[i + 1], indices[i + 2]);
                if i % 2 == 0 {
                    [a, b, c]
                } else {
                    [b, a, c]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..indices.len().saturating_sub(1))
            .map(|i| [indices[i], indices[i + 1], indices[0]])
            .collect(),
        _ => indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    }
}

/// Whether a triangle of the source data has a repeated corner or no area: |ab × ac| ≤ 10⁻¹²
/// of its longest edge squared, in f64, where products of f32 coordinates are exact, so
/// collinear corners are caught and slivers of real area are kept.
fn is_degenerate(p: &[Vec3], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let [a, b, c] = t.map(|i| p[i as usize].as_dvec3());
    let (ab, ac, bc): (DVec3, DVec3, DVec3) = (b - a, c - a, c - b);
    let longest = ab
        .length_squared()
        .max(ac.length_squared())
        .max(bc.length_squared());
    ab.cross(ac).length_squared() <= 1e-24 * longest * longest
}

/// Whether a placed triangle lost its area to the transform (a zero scale, say).
fn has_no_area(p: &[Vec3], t: [u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| p[i as usize]);
    (b - a).cross(c - a) == Vec3::ZERO
}

/// Area-weighted vertex normals (+Y for vertices no triangle uses).
fn face_normals(p: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; p.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| p[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}

/// The mime type of PNG or JPEG bytes, from their signature.
fn sniff_image(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}
