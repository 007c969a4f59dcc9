//! glTF 2.0 import from bytes (`.glb`, or `.gltf` with `data:` or caller-supplied buffers).
//!
//! The `gltf` crate supplies the JSON schema types only: its importer needs a file system or
//! rejects URI images, and its validation can panic on some malformed files, so the loader
//! reads the document itself with every index and byte range checked.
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
//! Attributes may be quantised (KHR_mesh_quantization): POSITION and TEXCOORD_0 as 8 or
//! 16-bit integers, signed or not, normalised or not, NORMAL as normalised i8 or i16; the
//! dequantisation lives in the node transform, which places them like any other. Buffer
//! views may be compressed with meshopt (EXT_meshopt_compression, KHR_meshopt_compression:
//! attributes, triangles and index sequences, with the octahedral, quaternion, exponential
//! and colour filters); a fallback buffer without data is never read. Draco
//! (KHR_draco_mesh_compression) is refused with a message.
//!
//! Each mesh node becomes one part (`Mesh::triangle_part`), numbered in scene order. Normals
//! are computed (area-weighted) where a primitive has none. TEXCOORD_0, COLOR_0 and the
//! material's base colour factor and base colour texture (PNG or JPEG bytes, kept encoded) are
//! carried over (the texture coordinates with the texture's KHR_texture_transform applied);
//! other material properties are not.
//!
//! Policy: geometry errors (bad indices or byte ranges, non-finite positions, undecodable
//! compression) fail the load with a message a user can act on; appearance problems (a
//! missing or unsupported image, a bad material index) become warnings and a plain material.
//! Zero-area triangles are dropped and counted.
//!
//! The layers, each using only those listed before it:
//!
//! ```text
//!   limits, error         size limits; LoadError and its typed reasons
//!   meshopt               meshopt-compressed buffer views: their extension objects, decoded
//!   container             .glb chunks or .gltf text → JSON document (and its meshopt views)
//!   resources             data: URIs, the caller's files
//!   buffers               buffers and buffer views, loaded (or decoded) on first use
//!   accessor              typed elements out of buffer views (dense and sparse)
//!   scene                 node hierarchy → mesh instances with world transforms
//!   material              glTF materials and images → Material, Texture
//!   primitive             attributes → world-space triangles
//!   mod (this file)       load_gltf: the above, instance by instance, into one Mesh
//! ```

mod accessor;
mod buffers;
mod container;
mod error;
mod limits;
mod material;
mod meshopt;
mod primitive;
mod resources;
mod scene;

use gltf::json::mesh::{Mode, Primitive};
use gltf::json::validation::Checked;
use gltf::json::Root;

pub use error::{
    AccessorProblem, BufferProblem, Component, LoadError, NodeProblem, PrimitiveProblem,
    TransformPart, UriError, ViewProblem,
};
pub use limits::{MAX_ACCESSOR_ELEMENTS, MAX_INPUT_BYTES, MAX_TRIANGLES, MAX_VERTICES};
pub use resources::{NoResources, Resources};

use super::mesh::Mesh;
use buffers::Buffers;
use container::{parse_document, split_container};
use material::Materials;
use primitive::place_primitive;
use scene::{scene_instances, Instance};

/// The external files a `.gltf` (or `.glb`) refers to, in the order the file names them,
/// each once: the `uri` of every buffer and image that is neither a `data:` URI nor an
/// absolute URI with a scheme, percent-decoded and with its dot segments resolved (RFC 3986),
/// so `"Unicode%20❤♻ Binary.bin"` is listed as `Unicode ❤♻ Binary.bin` and
/// `"./textures/a.png"` as `textures/a.png`. These are the names [`load_gltf`] asks its
/// [`Resources`] for first: a caller that reads each of them relative to the `.gltf`'s folder
/// and supplies it under that name gives the loader every file it needs.
///
/// # Errors
/// A file that is not glTF, or whose JSON does not parse, gives the [`LoadError`] that
/// [`load_gltf`] would give.
pub fn external_uris(bytes: &[u8]) -> Result<Vec<String>, LoadError> {
    let container = split_container(bytes)?;
    let document = container::parse_value(container.json)?;
    let mut names: Vec<String> = Vec::new();
    for key in ["buffers", "images"] {
        let items = document.get(key).and_then(gltf::json::Value::as_array);
        for item in items.into_iter().flatten() {
            let uri = item.get("uri").and_then(gltf::json::Value::as_str);
            if let Some(name) = uri.and_then(resources::resource_name) {
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        }
    }
    Ok(names)
}

/// The bytes of each of the file's buffers, found as [`load_gltf`] finds them (the `.glb`
/// binary chunk, `data:` URIs, `resources` by the names [`external_uris`] lists), each cut to
/// its `byteLength`; `None` for a buffer that cannot be had (missing, damaged, or a meshopt
/// fallback without data). For callers that decode an extension outside the loader, such as
/// the page's Draco decoder.
///
/// # Errors
/// A file that is not glTF, or whose JSON does not parse.
pub fn buffer_contents(
    bytes: &[u8],
    resources: &dyn Resources,
) -> Result<Vec<Option<Vec<u8>>>, LoadError> {
    let container = split_container(bytes)?;
    let (root, compression) = container::parse_any_document(container.json)?;
    let mut buffers = Buffers::new(&root, container.bin, resources, compression);
    Ok((0..root.buffers.len())
        .map(|i| buffers.get(&root, i).ok().map(<[u8]>::to_vec))
        .collect())
}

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

/// What the loader made of a file: one merged mesh, plus what the user should know about it
/// (the session wraps it as a `Model` with its name and textures).
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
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
pub fn load_gltf(bytes: &[u8], resources: &dyn Resources) -> Result<Imported, LoadError> {
    if bytes.len() > MAX_INPUT_BYTES {
        return Err(LoadError::TooLarge {
            what: "the file".to_owned(),
            bytes: bytes.len() as u64,
            limit: MAX_INPUT_BYTES as u64,
        });
    }
    let container = split_container(bytes)?;
    let mut warnings = Vec::new();
    let (root, compression) = parse_document(container.json, &mut warnings)?;
    let mut loader = Loader {
        root: &root,
        buffers: Buffers::new(&root, container.bin, resources, compression),
        materials: Materials::new(&root, resources),
        warnings,
        stats: LoadStats::default(),
        mesh: Mesh::default(),
        skipped_modes: Vec::new(),
    };
    let instances = scene_instances(&root)?;
    primitive::check_size(&root, instances.iter().map(|i| i.mesh))?;
    loader.load(&instances)?;
    Ok(loader.finish())
}

/// The merged mesh under construction, with what is read on the way.
struct Loader<'a> {
    root: &'a Root,
    buffers: Buffers<'a>,
    materials: Materials<'a>,
    warnings: Vec<String>,
    stats: LoadStats,
    mesh: Mesh,
    /// Kinds of skipped primitives ("points", "lines"), each reported once.
    skipped_modes: Vec<&'static str>,
}

impl Loader<'_> {
    /// Adds every instance as one part, and refuses a scene that ends up with no triangles.
    fn load(&mut self, instances: &[Instance]) -> Result<(), LoadError> {
        let mut meshes_used = vec![false; self.root.meshes.len()];
        for inst in instances {
            if self.add_instance(inst)? {
                meshes_used[inst.mesh] = true;
            }
        }
        for kind in std::mem::take(&mut self.skipped_modes) {
            self.warnings.push(format!(
                "primitives made of {kind} were skipped: only triangles can be fractured"
            ));
        }
        self.stats.meshes = meshes_used.iter().filter(|&&u| u).count();
        self.stats.mesh_nodes = self.mesh.part_count as usize;
        if self.mesh.triangles.is_empty() {
            return Err(self.nothing_to_break(instances.is_empty()));
        }
        Ok(())
    }

    /// Adds the triangle primitives of one mesh node as the next part; whether it had any.
    fn add_instance(&mut self, inst: &Instance) -> Result<bool, LoadError> {
        let part = self.mesh.part_count;
        let before = self.mesh.triangles.len();
        let mesh = &self.root.meshes[inst.mesh];
        let name = mesh
            .name
            .as_ref()
            .map_or_else(|| format!("mesh {}", inst.mesh), |n| format!("mesh '{n}'"));
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let what = format!("{name} primitive {p}");
            if let Some(mode) = self.triangle_mode(prim, &what) {
                self.add_primitive(prim, mode, &what, inst, part)?;
            }
        }
        if self.mesh.triangles.len() == before {
            return Ok(false);
        }
        self.mesh.part_count += 1;
        if inst.node.is_some_and(|n| self.root.nodes[n].skin.is_some()) {
            self.warnings.push(format!(
                "{name} is skinned; it was loaded in its bind pose, without animation"
            ));
        }
        Ok(true)
    }

    /// The primitive's mode when it is made of triangles; points, lines and unknown modes are
    /// counted as skipped.
    fn triangle_mode(&mut self, prim: &Primitive, what: &str) -> Option<Mode> {
        match prim.mode {
            Checked::Valid(m @ (Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)) => {
                Some(m)
            }
            Checked::Valid(other) => {
                self.stats.skipped_primitives += 1;
                let kind = match other {
                    Mode::Points => "points",
                    _ => "lines",
                };
                if !self.skipped_modes.contains(&kind) {
                    self.skipped_modes.push(kind);
                }
                None
            }
            Checked::Invalid => {
                self.stats.skipped_primitives += 1;
                self.warnings
                    .push(format!("{what} has an unknown mode and was skipped"));
                None
            }
        }
    }

    fn add_primitive(
        &mut self,
        prim: &Primitive,
        mode: Mode,
        what: &str,
        inst: &Instance,
        part: u32,
    ) -> Result<(), LoadError> {
        let placed = place_primitive(
            &mut self.buffers,
            self.root,
            prim,
            mode,
            what,
            inst.world,
            &mut self.warnings,
        )?;
        self.stats.primitives += 1;
        self.stats.source_triangles += placed.source_triangles;
        self.stats.degenerate_triangles += placed.degenerate_triangles;
        self.stats.computed_normals += usize::from(placed.computed_normals);
        let material = self.materials.slot(
            prim.material.map(|m| m.value()),
            &mut self.buffers,
            &mut self.warnings,
        );
        let mut placed = placed;
        if let Some(t) = self.materials.uv_transform(material) {
            placed.transform_uvs(t);
        }
        placed.append_to(&mut self.mesh, material, part);
        Ok(())
    }

    /// Why a scene without triangles cannot be used.
    fn nothing_to_break(&self, no_instances: bool) -> LoadError {
        LoadError::NoTriangles(if no_instances {
            "the scene contains no meshes, so there is nothing to break: export the model with \
             its meshes"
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
        })
    }

    fn finish(mut self) -> Imported {
        if self.stats.degenerate_triangles > 0 {
            self.warnings.push(format!(
                "{} degenerate (zero-area) triangles were dropped",
                self.stats.degenerate_triangles
            ));
        }
        let (materials, textures) = self.materials.into_parts();
        self.mesh.materials = materials;
        self.mesh.textures = textures;
        Imported {
            mesh: self.mesh,
            warnings: self.warnings,
            stats: self.stats,
        }
    }
}
