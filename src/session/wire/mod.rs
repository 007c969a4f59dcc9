//! A model and its cut as flat arrays, for handing them between two instances of the library
//! (the browser's loading worker and the page): a small `meta` byte stream (counts, names,
//! scalars) and `sections`, one `Vec<u32>` per large array. The large arrays move in and out
//! without a copy (`bytemuck::allocation`), so packing a million-triangle cut costs nothing
//! and unpacking costs one check per element.
//!
//! The reader trusts nothing: a truncated or inconsistent input gives [`WireError`], never a
//! panic, and what it returns passes the same invariants the fracture guarantees (array
//! lengths agree, every index is in range).

mod checkpoint;
mod fractured;

use std::fmt;

use bytemuck::Pod;
use glam::{Vec2, Vec3, Vec4};

use crate::fracture::FractureParams;
use crate::model::{Material, Mesh, Texture};
use crate::scene::Settings;
use crate::sim::{BlastParams, ScaleMode, Units};

pub use checkpoint::{get_bodies, get_checkpoint, put_bodies, put_checkpoint};
pub use fractured::{
    get_fractured, get_fractured_parts, put_fractured, put_fractured_ref, FracturedParts,
};

/// A malformed packed model (the message says which part).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WireError(pub &'static str);

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the prepared model is malformed ({})", self.0)
    }
}

impl std::error::Error for WireError {}

/// Packed data: scalars and names in `meta`, large arrays in `sections`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packed {
    /// Counts, scalars and strings, in write order.
    pub meta: Vec<u8>,
    /// The large arrays, in write order, as 32-bit words.
    pub sections: Vec<Vec<u32>>,
}

/// Largest number of items a packed list (materials, fragments, warnings) may claim.
const MAX_ITEMS: u32 = 1 << 24;

/// Writes a [`Packed`].
#[derive(Default)]
pub struct Writer(Packed);

impl Writer {
    /// The packed result.
    pub fn finish(self) -> Packed {
        self.0
    }

    fn raw(&mut self, b: &[u8]) {
        self.0.meta.extend_from_slice(b);
    }

    /// A `u32` in `meta`.
    pub fn u32(&mut self, v: u32) {
        self.raw(&v.to_le_bytes());
    }

    /// A `u64` in `meta`.
    pub fn u64(&mut self, v: u64) {
        self.raw(&v.to_le_bytes());
    }

    /// An `f32` in `meta`.
    pub fn f32(&mut self, v: f32) {
        self.raw(&v.to_le_bytes());
    }

    /// An `f64` in `meta`.
    pub fn f64(&mut self, v: f64) {
        self.raw(&v.to_le_bytes());
    }

    /// A `bool` in `meta`.
    pub fn bool(&mut self, v: bool) {
        self.raw(&[u8::from(v)]);
    }

    /// Several `f32`s in `meta`.
    pub fn floats(&mut self, v: &[f32]) {
        v.iter().for_each(|&x| self.f32(x));
    }

    /// A length in `meta` (saturates: the reader refuses it then).
    pub fn len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }

    /// A UTF-8 string in `meta`.
    pub fn str(&mut self, s: &str) {
        self.len(s.len());
        self.raw(s.as_bytes());
    }

    /// A large array of plain values as a section, moved without a copy where the types'
    /// alignments agree.
    pub fn array<T: Pod>(&mut self, v: Vec<T>) {
        self.len(v.len());
        let words =
            bytemuck::allocation::try_cast_vec::<T, u32>(v).unwrap_or_else(|(_, v)| words_of(&v));
        self.0.sections.push(words);
    }

    /// [`Writer::array`] from a borrow: the one copy is the section's.
    pub fn array_ref<T: Pod>(&mut self, v: &[T]) {
        self.len(v.len());
        self.0.sections.push(words_of(v));
    }
}

/// `v`'s bytes as 32-bit words (the last one padded with zeros).
fn words_of<T: Pod>(v: &[T]) -> Vec<u32> {
    if let Ok(words) = bytemuck::try_cast_slice::<T, u32>(v) {
        return words.to_vec();
    }
    let bytes: &[u8] = bytemuck::cast_slice(v);
    let mut words = vec![0u32; bytes.len().div_ceil(4)];
    bytemuck::cast_slice_mut::<u32, u8>(&mut words)[..bytes.len()].copy_from_slice(bytes);
    words
}

/// Reads a [`Packed`] in the order it was written.
pub struct Reader {
    meta: Vec<u8>,
    at: usize,
    sections: std::vec::IntoIter<Vec<u32>>,
}

impl Reader {
    /// A reader of `packed`.
    pub fn new(packed: Packed) -> Self {
        Self {
            meta: packed.meta,
            at: 0,
            sections: packed.sections.into_iter(),
        }
    }

    /// Whether everything was read.
    pub fn is_done(&self) -> bool {
        self.at == self.meta.len() && self.sections.as_slice().is_empty()
    }

    fn take<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], WireError> {
        let b = self
            .meta
            .get(self.at..self.at + N)
            .ok_or(WireError(what))?
            .try_into()
            .map_err(|_| WireError(what))?;
        self.at += N;
        Ok(b)
    }

    /// A `u32`.
    pub fn u32(&mut self, what: &'static str) -> Result<u32, WireError> {
        self.take(what).map(u32::from_le_bytes)
    }

    /// A `u64`.
    pub fn u64(&mut self, what: &'static str) -> Result<u64, WireError> {
        self.take(what).map(u64::from_le_bytes)
    }

    /// An `f32`.
    pub fn f32(&mut self, what: &'static str) -> Result<f32, WireError> {
        self.take(what).map(f32::from_le_bytes)
    }

    /// An `f64`.
    pub fn f64(&mut self, what: &'static str) -> Result<f64, WireError> {
        self.take(what).map(f64::from_le_bytes)
    }

    /// A `bool`.
    pub fn bool(&mut self, what: &'static str) -> Result<bool, WireError> {
        match self.take::<1>(what)? {
            [0] => Ok(false),
            [1] => Ok(true),
            _ => Err(WireError(what)),
        }
    }

    /// A count of list items (at most [`MAX_ITEMS`]).
    pub fn count(&mut self, what: &'static str) -> Result<usize, WireError> {
        let n = self.u32(what)?;
        if n > MAX_ITEMS {
            return Err(WireError(what));
        }
        Ok(n as usize)
    }

    /// A string.
    pub fn str(&mut self, what: &'static str) -> Result<String, WireError> {
        let n = self.u32(what)? as usize;
        let b = self.meta.get(self.at..self.at + n).ok_or(WireError(what))?;
        let s = std::str::from_utf8(b)
            .map_err(|_| WireError(what))?
            .to_owned();
        self.at += n;
        Ok(s)
    }

    /// A large array written by [`Writer::array`].
    pub fn array<T: Pod>(&mut self, what: &'static str) -> Result<Vec<T>, WireError> {
        let n = self.u32(what)? as usize;
        let mut words = self.sections.next().ok_or(WireError(what))?;
        let bytes = n
            .checked_mul(std::mem::size_of::<T>())
            .ok_or(WireError(what))?;
        if bytes.div_ceil(4) != words.len() {
            return Err(WireError(what));
        }
        if bytes == words.len() * 4 {
            match bytemuck::allocation::try_cast_vec::<u32, T>(words) {
                Ok(v) => return Ok(v),
                Err((_, back)) => words = back,
            }
        }
        Ok(bytemuck::pod_collect_to_vec(
            &bytemuck::cast_slice::<u32, u8>(&words)[..bytes],
        ))
    }
}

fn check(ok: bool, what: &'static str) -> Result<(), WireError> {
    if ok {
        Ok(())
    } else {
        Err(WireError(what))
    }
}

fn in_range(indices: &[u32], len: usize) -> bool {
    indices.iter().all(|&i| (i as usize) < len)
}

// ---- settings and cut -------------------------------------------------------------------

/// Writes the settings: every parameter by the table's order, the mode and the units.
pub fn put_settings(w: &mut Writer, s: &Settings) {
    w.floats(&s.params.values());
    w.str(s.mode.name());
    w.str(s.units.symbol());
}

/// Reads what [`put_settings`] wrote.
///
/// # Errors
/// A malformed input.
pub fn get_settings(r: &mut Reader) -> Result<Settings, WireError> {
    let values = (0..BlastParams::default().values().len())
        .map(|_| r.f32("parameters"))
        .collect::<Result<Vec<_>, _>>()?;
    let params = BlastParams::from_values(&values).ok_or(WireError("parameters"))?;
    let mode = ScaleMode::parse(&r.str("mode")?).ok_or(WireError("mode"))?;
    let units = Units::parse(&r.str("units")?).ok_or(WireError("units"))?;
    Ok(Settings {
        params,
        mode,
        units,
    })
}

/// Writes the cut's parameters.
pub fn put_cut(w: &mut Writer, c: &FractureParams) {
    w.u32(c.pieces);
    w.u64(c.seed);
    w.f32(c.thickness);
    w.bool(c.focus.is_some());
    let (p, s) = c.focus.unwrap_or((Vec3::ZERO, 0.0));
    w.floats(&[p.x, p.y, p.z, s]);
    w.bool(c.use_parts);
    w.f32(c.min_island);
}

/// Reads what [`put_cut`] wrote.
///
/// # Errors
/// A malformed input.
pub fn get_cut(r: &mut Reader) -> Result<FractureParams, WireError> {
    let pieces = r.u32("pieces")?;
    let seed = r.u64("seed")?;
    let thickness = r.f32("thickness")?;
    let focused = r.bool("focus")?;
    let f = [
        r.f32("focus")?,
        r.f32("focus")?,
        r.f32("focus")?,
        r.f32("focus")?,
    ];
    Ok(FractureParams {
        pieces,
        seed,
        thickness,
        focus: focused.then_some((Vec3::new(f[0], f[1], f[2]), f[3])),
        use_parts: r.bool("parts")?,
        min_island: r.f32("islands")?,
    })
}

// ---- meshes -------------------------------------------------------------------------------

fn put_materials(w: &mut Writer, materials: &[Material]) {
    w.len(materials.len());
    for m in materials {
        w.str(&m.name);
        w.floats(&m.base_color.to_array());
        w.u32(m.base_color_texture.map_or(u32::MAX, |t| t as u32));
        w.bool(m.double_sided);
    }
}

fn get_materials(r: &mut Reader) -> Result<Vec<Material>, WireError> {
    let n = r.count("materials")?;
    (0..n)
        .map(|_| {
            let name = r.str("material name")?;
            let c = [
                r.f32("colour")?,
                r.f32("colour")?,
                r.f32("colour")?,
                r.f32("colour")?,
            ];
            let t = r.u32("material texture")?;
            Ok(Material {
                name,
                base_color: Vec4::from_array(c),
                base_color_texture: (t != u32::MAX).then_some(t as usize),
                double_sided: r.bool("double sided")?,
            })
        })
        .collect()
}

/// Writes a source mesh, moving its arrays.
pub fn put_mesh(w: &mut Writer, m: Mesh) {
    put_materials(w, &m.materials);
    w.len(m.textures.len());
    for t in m.textures {
        w.str(&t.mime_type);
        w.array(t.bytes);
    }
    w.bool(m.has_uvs);
    w.bool(m.has_colors);
    w.u32(m.part_count);
    w.array(m.positions);
    w.array(m.normals);
    w.array(m.uvs);
    w.array(m.colors);
    w.array(m.triangles);
    w.array(m.triangle_material);
    w.array(m.triangle_part);
}

/// Reads what [`put_mesh`] wrote, checked as the loader's output is.
///
/// # Errors
/// A malformed input.
pub fn get_mesh(r: &mut Reader) -> Result<Mesh, WireError> {
    let materials = get_materials(r)?;
    let textures = (0..r.count("textures")?)
        .map(|_| {
            Ok(Texture {
                mime_type: r.str("texture type")?,
                bytes: r.array("texture")?,
            })
        })
        .collect::<Result<Vec<_>, WireError>>()?;
    let mesh = Mesh {
        has_uvs: r.bool("uvs")?,
        has_colors: r.bool("colours")?,
        part_count: r.u32("parts")?,
        positions: r.array::<Vec3>("positions")?,
        normals: r.array::<Vec3>("normals")?,
        uvs: r.array::<Vec2>("uvs")?,
        colors: r.array::<Vec4>("colours")?,
        triangles: r.array::<[u32; 3]>("triangles")?,
        triangle_material: r.array("triangle materials")?,
        triangle_part: r.array("triangle parts")?,
        materials,
        textures,
    };
    let n = mesh.positions.len();
    let t = mesh.triangles.len();
    check(
        [mesh.normals.len(), mesh.uvs.len(), mesh.colors.len()] == [n; 3],
        "vertex arrays",
    )?;
    check(
        [mesh.triangle_material.len(), mesh.triangle_part.len()] == [t; 2],
        "triangle arrays",
    )?;
    check(
        in_range(bytemuck::cast_slice(&mesh.triangles), n),
        "triangles",
    )?;
    check(
        in_range(&mesh.triangle_material, mesh.materials.len().max(1)),
        "triangle materials",
    )?;
    check(
        mesh.materials
            .iter()
            .filter_map(|m| m.base_color_texture)
            .all(|i| i < mesh.textures.len()),
        "material textures",
    )?;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars_round_trip_and_truncation_is_an_error() {
        let mut w = Writer::default();
        w.u32(7);
        w.str("naïve");
        w.array(vec![Vec3::new(1.0, 2.0, 3.0)]);
        w.array(vec![1u8, 2, 3]);
        let packed = w.finish();
        let mut r = Reader::new(packed.clone());
        assert_eq!(r.u32("a"), Ok(7));
        assert_eq!(r.str("b").as_deref(), Ok("naïve"));
        assert_eq!(r.array::<Vec3>("c"), Ok(vec![Vec3::new(1.0, 2.0, 3.0)]));
        assert_eq!(r.array::<u8>("d"), Ok(vec![1, 2, 3]));
        assert!(r.is_done());
        let mut short = packed;
        short.meta.truncate(6);
        let mut r = Reader::new(short);
        assert_eq!(r.u32("a"), Ok(7));
        assert_eq!(r.str("b"), Err(WireError("b")));
    }
}
