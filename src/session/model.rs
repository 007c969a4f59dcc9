//! The model a session shows: its mesh, its name, the base-colour images the renderer binds
//! (one per textured material) and what the loader had to say.

use super::SessionError;
use crate::model::{self, Mesh, Resources, Texture};

/// Largest glTF file a session accepts (bytes); bigger files are refused before parsing.
pub const MAX_FILE_BYTES: usize = 256 * 1024 * 1024;

pub use crate::model::MAX_TEXTURES;

/// Most bytes of base-colour images the renderer holds for one model, all layers together
/// ([`texture_layer_size`] shrinks the layers to fit).
pub const TEXTURE_BUDGET_BYTES: u64 = 64 << 20;

/// The base-colour images a model is drawn with, each once, and which one each material uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaseTextures {
    /// The encoded images (PNG or JPEG, as stored in the file), in the order materials first
    /// use them: the renderer's layers.
    pub images: Vec<Texture>,
    /// Per material of [`Mesh::materials`]: the index into `images` of its base-colour
    /// image, if it has one.
    pub material_layers: Vec<Option<u32>>,
}

impl BaseTextures {
    /// Every material's base-colour image of `mesh`, materials sharing an image sharing its
    /// layer; beyond [`MAX_TEXTURES`] images, a warning says how many materials lose theirs.
    pub fn of(mesh: &Mesh) -> (Self, Option<String>) {
        let mut out = Self::default();
        let mut sources: Vec<usize> = Vec::new();
        let mut dropped = 0;
        for m in &mesh.materials {
            let source = m.base_color_texture.filter(|&t| t < mesh.textures.len());
            let layer = source.and_then(|t| match sources.iter().position(|&s| s == t) {
                Some(l) => Some(l as u32),
                None if sources.len() < MAX_TEXTURES => {
                    sources.push(t);
                    out.images.push(mesh.textures[t].clone());
                    Some(sources.len() as u32 - 1)
                }
                None => {
                    dropped += 1;
                    None
                }
            });
            out.material_layers.push(layer);
        }
        let warning = (dropped > 0).then(|| {
            format!(
                "the model has more than {MAX_TEXTURES} base-colour images: {dropped} \
                 material(s) beyond them are drawn with their base colour"
            )
        });
        (out, warning)
    }

    /// Whether any material has an image.
    pub fn is_empty(&self) -> bool {
        self.images.is_empty()
    }
}

/// The size every layer of the base-colour array texture gets for decoded images of `sizes`
/// (width, height): the largest width and the largest height, at most `max_side`, halved
/// until all layers fit [`TEXTURE_BUDGET_BYTES`]. Each image is scaled to it; texture
/// coordinates are relative, so a stretched layer samples as the original does.
pub fn texture_layer_size(sizes: &[(u32, u32)], max_side: u32) -> (u32, u32) {
    let max_side = max_side.max(1);
    let side =
        |f: fn(&(u32, u32)) -> u32| sizes.iter().map(f).max().unwrap_or(1).clamp(1, max_side);
    let (mut w, mut h) = (side(|s| s.0), side(|s| s.1));
    let layers = sizes.len().max(1) as u64;
    while layers * u64::from(w) * u64::from(h) * 4 > TEXTURE_BUDGET_BYTES && (w > 1 || h > 1) {
        w = (w / 2).max(1);
        h = (h / 2).max(1);
    }
    (w, h)
}

/// A loaded model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The mesh, in the file's units.
    pub mesh: Mesh,
    /// What the user calls it (the file name).
    pub name: String,
    /// The materials' base-colour images.
    pub textures: BaseTextures,
    /// What the loader ignored or repaired, one sentence each.
    pub warnings: Vec<String>,
}

impl Model {
    /// A model of `mesh`, drawn with its materials' base-colour images.
    pub fn new(mesh: Mesh, name: impl Into<String>, mut warnings: Vec<String>) -> Self {
        let (textures, warning) = BaseTextures::of(&mesh);
        warnings.extend(warning);
        Self {
            textures,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Material;

    fn image(tag: u8) -> Texture {
        Texture {
            mime_type: "image/png".to_owned(),
            bytes: vec![tag],
        }
    }

    fn material(texture: Option<usize>) -> Material {
        Material {
            base_color_texture: texture,
            ..Material::default()
        }
    }

    #[test]
    fn every_material_gets_its_image_and_materials_share_one_image_s_layer() {
        let mesh = Mesh {
            materials: vec![
                material(Some(2)),
                material(None),
                material(Some(0)),
                material(Some(2)),
                material(Some(9)), // no such image
            ],
            textures: vec![image(0), image(1), image(2)],
            ..Mesh::default()
        };
        let (t, warning) = BaseTextures::of(&mesh);
        assert_eq!(warning, None);
        assert_eq!(
            t.images,
            vec![image(2), image(0)],
            "in first-use order, each once"
        );
        assert_eq!(
            t.material_layers,
            vec![Some(0), None, Some(1), Some(0), None]
        );
        assert!(BaseTextures::of(&Mesh::default()).0.is_empty());
    }

    #[test]
    fn images_beyond_the_most_are_dropped_with_a_warning() {
        let n = MAX_TEXTURES + 3;
        let mesh = Mesh {
            materials: (0..n).map(|i| material(Some(i))).collect(),
            textures: (0..n).map(|i| image(i as u8)).collect(),
            ..Mesh::default()
        };
        let (t, warning) = BaseTextures::of(&mesh);
        assert_eq!(t.images.len(), MAX_TEXTURES);
        assert_eq!(t.material_layers[n - 1], None);
        assert!(warning.unwrap().contains("3 material(s)"));
    }

    #[test]
    fn the_layer_size_covers_every_image_within_the_device_and_the_budget() {
        assert_eq!(texture_layer_size(&[(512, 256)], 8192), (512, 256));
        assert_eq!(
            texture_layer_size(&[(512, 256), (64, 1024)], 8192),
            (512, 1024)
        );
        assert_eq!(texture_layer_size(&[(16384, 100)], 8192), (8192, 100));
        assert_eq!(texture_layer_size(&[], 8192), (1, 1));
        assert_eq!(texture_layer_size(&[(0, 0)], 0), (1, 1));
        // 64 images of 2048² would be 1 GiB: halved until 64 MiB.
        let (w, h) = texture_layer_size(&[(2048, 2048); 64], 8192);
        assert_eq!((w, h), (512, 512));
        assert!(64 * u64::from(w * h) * 4 <= TEXTURE_BUDGET_BYTES);
        // A single 4096² image (64 MiB) keeps its size.
        assert_eq!(texture_layer_size(&[(4096, 4096)], 8192), (4096, 4096));
    }
}
