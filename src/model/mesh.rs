//! The triangle mesh every loader produces and the fracture consumes.
//!
//! World space, metres, +Y up (glTF conventions). Every per-vertex array has the same length
//! as `positions`; every per-triangle array the same length as `triangles`. Attributes a source
//! lacks are filled with neutral values (UV 0, colour white) and flagged, so consumers never
//! branch on `Option`s per vertex.

use glam::{Vec2, Vec3, Vec4};

/// A material as the renderer needs it: base colour factor and optional texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name from the source file, or a generated one.
    pub name: String,
    /// Linear RGBA base colour factor (glTF `baseColorFactor`).
    pub base_color: Vec4,
    /// Index into [`Mesh::textures`] of the base colour texture, if any.
    pub base_color_texture: Option<usize>,
    /// Whether the source asked for two-sided rendering.
    pub double_sided: bool,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".to_owned(),
            base_color: Vec4::new(0.8, 0.8, 0.8, 1.0),
            base_color_texture: None,
            double_sided: true,
        }
    }
}

/// An encoded image (PNG or JPEG bytes) kept for the renderer, which decodes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// `image/png` or `image/jpeg`.
    pub mime_type: String,
    /// The encoded bytes exactly as stored in the file.
    pub bytes: Vec<u8>,
}

/// An indexed triangle mesh with per-vertex attributes and per-triangle material and part ids.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, world space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals (computed from the faces when the source has none).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (zero when [`Mesh::has_uvs`] is false).
    pub uvs: Vec<Vec2>,
    /// Linear RGBA vertex colours (white when [`Mesh::has_colors`] is false).
    pub colors: Vec<Vec4>,
    /// Counter-clockwise triangles, indices into the vertex arrays.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: index into [`Mesh::materials`].
    pub triangle_material: Vec<u32>,
    /// Per triangle: the source part (one per mesh node of the scene; 0 for generated meshes).
    /// The fracture can use these as ready-made fragments.
    pub triangle_part: Vec<u32>,
    /// Materials referenced by `triangle_material` (at least one when there are triangles).
    pub materials: Vec<Material>,
    /// Images referenced by materials.
    pub textures: Vec<Texture>,
    /// Whether any source primitive carried TEXCOORD_0.
    pub has_uvs: bool,
    /// Whether any source primitive carried COLOR_0.
    pub has_colors: bool,
    /// Number of parts (distinct values in `triangle_part`).
    pub part_count: u32,
}

/// Axis-aligned bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// Bounds of `points`, `None` when there are none.
    pub fn of_points(points: &[Vec3]) -> Option<Self> {
        let first = *points.first()?;
        let (min, max) = points
            .iter()
            .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Some(Self { min, max })
    }

    /// Centre of the box.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Half the diagonal: the radius of the sphere around the box.
    pub fn radius(&self) -> f32 {
        0.5 * (self.max - self.min).length()
    }
}

impl Mesh {
    /// Bounds of the vertex positions, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<Aabb> {
        Aabb::of_points(&self.positions)
    }

    /// Total surface area of the triangles.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| f64::from(self.triangle_area(t)))
            .sum()
    }

    /// Area of one triangle of this mesh.
    pub fn triangle_area(&self, t: &[u32; 3]) -> f32 {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Recomputes area-weighted vertex normals from the faces (vertices not used by any face
    /// get +Y).
    pub fn compute_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            // Unnormalised cross product = 2 × area × unit normal: area weighting for free.
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
            .collect();
    }

    /// Checks the structural invariants; a violation is a bug in the producer.
    ///
    /// # Panics
    /// When array lengths disagree or an index is out of range.
    pub fn assert_valid(&self) {
        let n = self.positions.len();
        assert_eq!(self.normals.len(), n, "normals length");
        assert_eq!(self.uvs.len(), n, "uvs length");
        assert_eq!(self.colors.len(), n, "colors length");
        assert_eq!(
            self.triangle_material.len(),
            self.triangles.len(),
            "triangle_material length"
        );
        assert_eq!(
            self.triangle_part.len(),
            self.triangles.len(),
            "triangle_part length"
        );
        for t in &self.triangles {
            assert!(
                t.iter().all(|&i| (i as usize) < n),
                "triangle index out of range: {t:?}"
            );
        }
        for &m in &self.triangle_material {
            assert!(
                (m as usize) < self.materials.len(),
                "material index out of range: {m}"
            );
        }
        for &p in &self.triangle_part {
            assert!(p < self.part_count.max(1), "part index out of range: {p}");
        }
    }
}
