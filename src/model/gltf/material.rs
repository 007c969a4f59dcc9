//! Materials and their textures: the base colour factor and base colour texture (PNG or JPEG
//! bytes, kept encoded) of each glTF material a primitive uses, converted once, and the
//! texture's KHR_texture_transform, which the primitive's texture coordinates take on (as
//! gltfpack writes the dequantisation of quantised texture coordinates):
//!
//! ```text
//!   uv' = T(offset) · R(rotation) · S(scale) · uv     R = [cos r  sin r; −sin r  cos r]
//! ```
//!
//! Appearance problems never fail a load: a missing material, a texture that does not exist
//! or an image that is missing or not PNG/JPEG each give a warning and the plain base colour.

use std::collections::HashMap;

use glam::{Affine2, Mat2, Vec2, Vec4};
use gltf::json::Root;

use super::buffers::Buffers;
use super::resources::{decode_data_uri, find_resource, Resources};
use crate::model::mesh::{Material, Texture};

/// The materials and textures of the merged mesh, gathered as primitives ask for them.
pub(super) struct Materials<'a> {
    root: &'a Root,
    resources: &'a dyn Resources,
    /// glTF material index (`None`: the default material) → index in `materials`.
    by_material: HashMap<Option<usize>, u32>,
    /// glTF image index → index in `textures`, or `None` when it could not be used.
    by_image: HashMap<usize, Option<usize>>,
    materials: Vec<Material>,
    /// The texture transform of each of `materials`, where it has one.
    uv_transforms: Vec<Option<Affine2>>,
    textures: Vec<Texture>,
}

impl<'a> Materials<'a> {
    pub fn new(root: &'a Root, resources: &'a dyn Resources) -> Self {
        Self {
            root,
            resources,
            by_material: HashMap::new(),
            by_image: HashMap::new(),
            materials: Vec::new(),
            uv_transforms: Vec::new(),
            textures: Vec::new(),
        }
    }

    /// Index in the mesh's materials of a glTF material, converting it on first use.
    pub fn slot(
        &mut self,
        index: Option<usize>,
        buffers: &mut Buffers<'_>,
        warnings: &mut Vec<String>,
    ) -> u32 {
        let index = match index {
            Some(i) if i >= self.root.materials.len() => {
                warnings.push(format!(
                    "material {i} does not exist; the default material was used"
                ));
                None
            }
            other => other,
        };
        if let Some(&m) = self.by_material.get(&index) {
            return m;
        }
        let material = match index {
            None => Material::default(),
            Some(i) => self.convert(i, buffers, warnings),
        };
        let slot = self.materials.len() as u32;
        self.uv_transforms
            .push(index.and_then(|i| uv_transform(&self.root.materials[i])));
        self.materials.push(material);
        self.by_material.insert(index, slot);
        slot
    }

    /// The KHR_texture_transform of the base colour texture of material `slot`, if any.
    pub fn uv_transform(&self, slot: u32) -> Option<Affine2> {
        self.uv_transforms.get(slot as usize).copied().flatten()
    }

    /// The materials and textures, in the order of first use.
    pub fn into_parts(self) -> (Vec<Material>, Vec<Texture>) {
        (self.materials, self.textures)
    }

    fn convert(
        &mut self,
        index: usize,
        buffers: &mut Buffers<'_>,
        warnings: &mut Vec<String>,
    ) -> Material {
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
            warnings.push(format!(
                "material '{name}' has a non-finite base colour; white was used"
            ));
            Vec4::ONE
        };
        let base_color_texture = pbr.base_color_texture.as_ref().and_then(|info| {
            if info.tex_coord != 0 {
                warnings.push(format!(
                    "material '{name}' maps its texture with TEXCOORD_{}; only TEXCOORD_0 is \
                     loaded",
                    info.tex_coord
                ));
            }
            let texture = root.textures.get(info.index.value());
            let Some(image) = texture.map(|t| t.source.value()) else {
                warnings.push(format!(
                    "material '{name}' refers to texture {}, which does not exist",
                    info.index.value()
                ));
                return None;
            };
            self.texture(image, &name, buffers, warnings)
        });
        Material {
            name,
            base_color,
            base_color_texture,
            double_sided: src.double_sided,
        }
    }

    /// Index in the mesh's textures of image `index`, loading it on first use; `None` (with a
    /// warning) when it is missing or not PNG/JPEG.
    fn texture(
        &mut self,
        index: usize,
        material: &str,
        buffers: &mut Buffers<'_>,
        warnings: &mut Vec<String>,
    ) -> Option<usize> {
        if let Some(&t) = self.by_image.get(&index) {
            return t;
        }
        let slot = match self.image_bytes(index, buffers) {
            Ok((bytes, mime_type)) => {
                self.textures.push(Texture { mime_type, bytes });
                Some(self.textures.len() - 1)
            }
            Err(why) => {
                warnings.push(format!(
                    "the texture of material '{material}' was not loaded ({why}); its base \
                     colour is used instead"
                ));
                None
            }
        };
        self.by_image.insert(index, slot);
        slot
    }

    /// The encoded bytes and mime type of image `index`, or why it cannot be used.
    fn image_bytes(
        &self,
        index: usize,
        buffers: &mut Buffers<'_>,
    ) -> Result<(Vec<u8>, String), String> {
        let Some(image) = self.root.images.get(index) else {
            return Err("it has no PNG or JPEG image".to_owned());
        };
        let bytes = match (&image.uri, image.buffer_view) {
            (Some(uri), _) => match decode_data_uri(uri) {
                Some(Ok(bytes)) => bytes,
                Some(Err(e)) => return Err(format!("image {index} has {e}")),
                None => find_resource(self.resources, uri)
                    .ok_or_else(|| format!("the image file '{uri}' was not supplied"))?
                    .to_vec(),
            },
            (None, Some(view)) => buffers
                .view(self.root, view.value())
                .map_err(|e| e.to_string())?
                .to_vec(),
            (None, None) => return Err(format!("image {index} has no data")),
        };
        match sniff_image(&bytes) {
            Some(mime) => Ok((bytes, mime.to_owned())),
            None => Err(format!(
                "image {index} is {}, not PNG or JPEG",
                image
                    .mime_type
                    .as_ref()
                    .map_or("of an unknown format", |m| m.0.as_str())
            )),
        }
    }
}

/// The KHR_texture_transform of a material's base colour texture, when it has a usable one.
fn uv_transform(material: &gltf::json::Material) -> Option<Affine2> {
    let info = material
        .pbr_metallic_roughness
        .base_color_texture
        .as_ref()?;
    let t = info.extensions.as_ref()?.texture_transform.as_ref()?;
    let (sin, cos) = libm::sincosf(t.rotation.0);
    let rotation = Mat2::from_cols(Vec2::new(cos, -sin), Vec2::new(sin, cos));
    let matrix = rotation * Mat2::from_diagonal(Vec2::from_array(t.scale.0));
    let transform = Affine2::from_mat2_translation(matrix, Vec2::from_array(t.offset.0));
    transform.is_finite().then_some(transform)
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
