//! The model a session shows: its mesh, its name, the base-colour image the renderer binds
//! and what the loader had to say.

use super::SessionError;
use crate::model::{self, Mesh, Resources, Texture};

/// Largest glTF file a session accepts (bytes); bigger files are refused before parsing.
pub const MAX_FILE_BYTES: usize = 256 * 1024 * 1024;

/// The one base-colour image the renderer binds, and the material that uses it.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseTexture {
    /// Index of the material in [`Mesh::materials`].
    pub material: u32,
    /// The encoded image (PNG or JPEG) as stored in the file.
    pub image: Texture,
}

impl BaseTexture {
    /// The first material of `mesh` with a base-colour texture, and that texture.
    pub fn of(mesh: &Mesh) -> Option<Self> {
        mesh.materials.iter().enumerate().find_map(|(i, m)| {
            let image = mesh.textures.get(m.base_color_texture?)?.clone();
            Some(Self {
                material: i as u32,
                image,
            })
        })
    }
}

/// A loaded model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The mesh, in the file's units.
    pub mesh: Mesh,
    /// What the user calls it (the file name).
    pub name: String,
    /// The base-colour image, when a material has one.
    pub texture: Option<BaseTexture>,
    /// What the loader ignored or repaired, one sentence each.
    pub warnings: Vec<String>,
}

impl Model {
    /// A model of `mesh`; the base texture is chosen from its materials.
    pub fn new(mesh: Mesh, name: impl Into<String>, warnings: Vec<String>) -> Self {
        Self {
            texture: BaseTexture::of(&mesh),
            mesh,
            name: name.into(),
            warnings,
        }
    }

    /// The built-in Utah teapot.
    pub fn teapot() -> Self {
        Self::new(
            model::teapot_default(),
            "Utah teapot (built in)",
            Vec::new(),
        )
    }

    /// A `.glb` or `.gltf` called `name`, from `bytes`; `resources` holds the external files
    /// a `.gltf` refers to.
    ///
    /// # Errors
    /// A file above [`MAX_FILE_BYTES`], or one the loader rejects; the message starts with
    /// `name`.
    pub fn from_gltf(
        name: &str,
        bytes: &[u8],
        resources: &dyn Resources,
    ) -> Result<Self, SessionError> {
        if bytes.len() > MAX_FILE_BYTES {
            return Err(SessionError::FileTooLarge {
                name: name.to_owned(),
                bytes: bytes.len(),
            });
        }
        let loaded = model::load_gltf(bytes, resources).map_err(|e| SessionError::Load {
            name: name.to_owned(),
            error: e,
        })?;
        Ok(Self::new(loaded.mesh, name, loaded.warnings))
    }
}
