//! Models: the mesh type, glTF import and the built-in Utah teapot.
//!
//! Pure Rust (glam + gltf): no GPU, no web. Everything works from bytes, because the browser
//! has no file system.

pub mod glb;
pub mod gltf;
pub mod mesh;
pub mod teapot;
mod teapot_data;

pub use self::gltf::{
    buffer_contents, external_uris, load_gltf, Imported, LoadError, LoadStats, NoResources,
    Resources,
};
pub use mesh::{Aabb, Material, Mesh, Texture};

/// Most base-colour images a model is drawn with; materials whose image comes later are drawn
/// with their base colour (the renderer's array texture has a layer per image).
pub const MAX_TEXTURES: usize = 64;
pub use teapot::{teapot, teapot_default};
